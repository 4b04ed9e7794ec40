#!/usr/bin/env bash
# Recordings with the derived Foxglove channels, read as Foxglove reads them (a ctest;
# tests/integration/CMakeLists.txt):
#   foxglove_recording.sh BUILD_DIR DOMAIN
# 1. `vpsc-bag export --foxglove` of the committed session (tests/data/bags/box_session.mcap), checked by
#    tests/foxglove-check/recording_check.mjs with the session as --source-mcap (its messages unchanged).
# 2. `vpsc-bag record --foxglove` of the live box graph with the camera and a scripted operator on DOMAIN,
#    from before the graph starts until camera-sim has rendered for 5 s (its second snapshot), checked the
#    same way with --expect-camera (the JPEG channel and the calibration).
# Exit 77 (skipped) without node or the npm packages.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$1/components"
domain="$2"
name=foxglove_recording
check="$root/tests/foxglove-check/run.sh"
"$check" --available || exit 77
tmp="$(mktemp -d)"
recorder=""
cleanup() {
  [ -z "$recorder" ] || kill -INT "$recorder" 2>/dev/null || true
  "$root/launch-scripts/graph.sh" stop --run-dir "$tmp/graph" >/dev/null 2>&1 || true
  [ -z "$recorder" ] || wait "$recorder" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
export CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"
export VPSC_DOMAIN_ID="$domain"
pair="$root/params/pairs/ur5_sawyer.yaml"
scene="$root/params/scenes/box.yaml"
common=(--pair "$pair" --scene "$scene" --kin "$bin/vpsc-kin")

# 1. The committed session, exported.
session="$root/tests/data/bags/box_session.mcap"
"$bin/vpsc-bag" export --foxglove "$session" "$tmp/session_foxglove.mcap" --pair "$pair" --scene "$scene"
"$check" recording_check.mjs --mcap "$tmp/session_foxglove.mcap" --source-mcap "$session" "${common[@]}"

# 2. The live graph, recorded with --foxglove from before it starts.
"$bin/vpsc-bag" record --foxglove --pair "$pair" --scene "$scene" -o "$tmp/live.mcap" --quiet \
  > "$tmp/record.log" 2>&1 &
recorder=$!
"$root/launch-scripts/graph.sh" start --run-dir "$tmp/graph" --domain "$domain" \
  --components robot-sim,safety-gate,solver,arbiter,visibility,input-mapper,camera-sim,operator-sim \
  --scenario "$root/params/scenarios/box_loop.yaml" > /dev/null
# camera-sim writes a snapshot every 5 s of rendering: the second one means 5 s of images went out.
for _ in $(seq 1200); do
  n=$(find "$tmp/graph/views" -name '*.png' 2>/dev/null | wc -l)
  [ "$n" -ge 2 ] && break
  kill -0 "$recorder" 2>/dev/null || { echo "$name: FAILED: the recorder exited:"; tail -n 20 "$tmp/record.log"; exit 1; }
  sleep 0.1
done
[ "$n" -ge 2 ] || { echo "$name: FAILED: camera-sim rendered no 5 s of images within 120 s"; tail -n 20 "$tmp/graph/camera-sim.log"; exit 1; }
kill -INT "$recorder"
rc=0; wait "$recorder" || rc=$?
recorder=""
[ "$rc" = 0 ] || { echo "$name: FAILED: vpsc-bag record --foxglove exited with $rc:"; tail -n 20 "$tmp/record.log"; exit 1; }
"$root/launch-scripts/graph.sh" stop --run-dir "$tmp/graph" >/dev/null
"$check" recording_check.mjs --mcap "$tmp/live.mcap" --expect-camera "${common[@]}"
echo "$name: the exported session and a live recording made with --foxglove read and check as Foxglove reads them"
