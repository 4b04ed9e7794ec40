#!/usr/bin/env bash
# The operator console in a real browser (a ctest; tests/integration/CMakeLists.txt):
#   console_check.sh BUILD_DIR DOMAIN PORT CHECK.mjs [ARGS...]
# Starts the box graph with the rendered camera on DOMAIN and vpsc-console on https://127.0.0.1:PORT
# (console_graph.sh), then runs tests/console-check/CHECK.mjs against it: page_check.mjs (token, frames,
# keyboard, holds, a second operator), devices_check.mjs (stubbed gamepad and WebXR), gate_check.mjs (the
# latched gate and its reset), hostile_check.mjs (bad input over the socket, from Node). Each check's header
# lists what it checks. Exit 77 (skipped) without node, the npm packages or /usr/bin/chromium.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$1/components"
domain="$2"
port="$3"
check_name="$4"
shift 4
name="console_check ${check_name%.mjs}"
check="$root/tests/console-check/run.sh"
"$check" --available || exit 77
tmp="$(mktemp -d)"
source "$root/tests/integration/console_graph.sh"
console_start_graph
console_wait_ready
# The checks that judge the mapper's holds read its bound from the parameters the graph runs with.
extra=()
case "$check_name" in
  page_check.mjs|devices_check.mjs) extra=(--mapper-params "$graph_params_dir/nodes/input-mapper.yaml") ;;
esac
if ! "$check" "$check_name" --url "https://127.0.0.1:$port" --token "$token" --cert "$cert" --ca "$ca" \
    --bag "$bin/vpsc-bag" --run-dir "$tmp/graph" --console-pid "$console_pid" --out "$tmp" "${extra[@]}" "$@"; then
  console_report_failure
  exit 1
fi
kill -0 "$console_pid" 2>/dev/null || { echo "$name: FAILED: the console is gone after the checks"; exit 1; }
echo "$name: every check passed and the console still runs"
