#!/usr/bin/env bash
# A client that stops reading for 10 s costs the bridge at most its queue cap and costs the graph and the
# other clients nothing (a ctest; tests/integration/CMakeLists.txt):
#   foxglove_slow_client.sh BUILD_DIR DOMAIN PORT
# Starts the box graph with the camera and a scripted operator on DOMAIN (foxglove_graph.sh) and
# vpsc-foxglove-bridge on 127.0.0.1:PORT with a small client queue (client_queue_mib: 4, so that the memory
# bound is tight: an unbounded queue would exceed it several times over within the stall), then runs
# tests/foxglove-check/slow_client_check.mjs (its header says what is checked and the memory bound).
# Exit 77 (skipped) without node or the npm packages.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$1/components"
domain="$2"
port="$3"
name=foxglove_slow_client
queue_mib=4
check="$root/tests/foxglove-check/run.sh"
"$check" --available || exit 77
tmp="$(mktemp -d)"
# The shipped params with the small queue; its relative paths made absolute (the file moves to $tmp).
nodes="$root/params/nodes"
bridge_params="$tmp/foxglove-bridge.yaml"
sed -e "s|^client_queue_mib:[^#]*|client_queue_mib: $queue_mib   |" -e "s|^pair: \.\./|pair: $nodes/../|" \
    -e "s|^scene: \.\./|scene: $nodes/../|" "$nodes/foxglove-bridge.yaml" > "$bridge_params"
grep -q "^client_queue_mib: $queue_mib " "$bridge_params" ||
  { echo "$name: FAILED: params/nodes/foxglove-bridge.yaml has no 'client_queue_mib:' line to set"; exit 1; }
source "$root/tests/integration/foxglove_graph.sh"
foxglove_start_graph
foxglove_wait_bridge
if ! "$check" slow_client_check.mjs --url "ws://127.0.0.1:$port" --bridge-pid "$bridge_pid" --queue-mib "$queue_mib" \
    --pause-s 10; then
  foxglove_report_failure
  exit 1
fi
kill -0 "$bridge_pid" 2>/dev/null || { echo "$name: FAILED: the bridge is gone after the check"; exit 1; }
"$root/launch-scripts/graph.sh" status --run-dir "$tmp/graph" > "$tmp/status.txt" ||
  { echo "$name: FAILED: a graph component stopped during the stall:"; cat "$tmp/status.txt"; exit 1; }
echo "$name: the bridge and every graph component still run"
