#!/usr/bin/env bash
# A client that stops reading for 10 s costs the bridge at most its queue cap and costs the graph and the
# other clients nothing (a ctest; tests/integration/CMakeLists.txt):
#   foxglove_slow_client.sh BUILD_DIR DOMAIN PORT
# Starts the box graph with the camera and a scripted operator on DOMAIN (foxglove_graph.sh) and
# vpsc-foxglove-bridge on 127.0.0.1:PORT with the smallest client queue (client_queue_mib: 4), the camera at
# the pair's full 1280x720 without multisampling (2.8 MB a frame: even a camera slowed to ~1 frame/s by a busy
# machine sends far more within the stall than the socket buffers and the queue hold, so the bridge must
# drop), then runs tests/foxglove-check/slow_client_check.mjs (its header says what is checked and the memory
# bound).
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
# A copy of params/ (the relative paths between its files stay valid) with the small queue and the big camera.
graph_params_dir="$tmp/params"
cp -r "$root/params" "$graph_params_dir"
bridge_params="$graph_params_dir/nodes/foxglove-bridge.yaml"
camera_params="$graph_params_dir/nodes/camera-sim.yaml"
sed -i -e "s|^client_queue_mib:[^#]*|client_queue_mib: $queue_mib   |" "$bridge_params"
sed -i -e "s|^image_size:[^#]*|image_size: [1280, 720]   |" -e "s|^samples:[^#]*|samples: 1   |" "$camera_params"
grep -q "^client_queue_mib: $queue_mib " "$bridge_params" ||
  { echo "$name: FAILED: params/nodes/foxglove-bridge.yaml has no 'client_queue_mib:' line to set"; exit 1; }
grep -q "^image_size: \[1280, 720\] " "$camera_params" && grep -q "^samples: 1 " "$camera_params" ||
  { echo "$name: FAILED: params/nodes/camera-sim.yaml has no 'image_size:' or 'samples:' line to set"; exit 1; }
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
