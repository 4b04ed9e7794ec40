#!/usr/bin/env bash
# The live view as Foxglove's clients see it (a ctest; tests/integration/CMakeLists.txt):
#   foxglove_live.sh BUILD_DIR DOMAIN PORT [--save-image FILE.jpg]
# Starts the box graph with the camera and a scripted operator on DOMAIN (foxglove_graph.sh) and
# vpsc-foxglove-bridge on 127.0.0.1:PORT, then runs tests/foxglove-check/live_check.mjs against it: both
# subprotocols and a refused one, serverInfo and every channel, every message decoded with its advertised
# schema, the transforms against `vpsc-kin links`, the scene, the camera JPEG, the URDF parameter, bad
# requests, 8 clients (the file's header lists each check). --save-image keeps a decoded camera frame
# (docs/images/foxglove-camera.jpg is made this way). Exit 77 (skipped) without node or the npm packages.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$1/components"
domain="$2"
port="$3"
shift 3
name=foxglove_live
check="$root/tests/foxglove-check/run.sh"
"$check" --available || exit 77
tmp="$(mktemp -d)"
source "$root/tests/integration/foxglove_graph.sh"
foxglove_start_graph
foxglove_wait_bridge
if ! "$check" live_check.mjs --url "ws://127.0.0.1:$port" --pair "$pair" --scene "$scene" --kin "$bin/vpsc-kin" \
    --topics-hpp "$root/components/runtime/topics.hpp" --bridge-params "$bridge_params" "$@"; then
  foxglove_report_failure
  exit 1
fi
kill -0 "$bridge_pid" 2>/dev/null || { echo "$name: FAILED: the bridge is gone after the checks"; exit 1; }
echo "$name: the bridge served every check and still runs"
