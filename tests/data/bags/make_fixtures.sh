#!/usr/bin/env bash
# Re-creates the recorded-session fixtures of tests/data/bags with the project's own tools:
#   box_session.mcap  3 s of the box demo graph (robot-sim, solver, arbiter, visibility, input-mapper,
#                     operator-sim playing params/scenarios/box_demo.yaml), the recorder started before
#                     the graph so the session is complete from its first sample; the topics the lockstep
#                     replay of vpsc-solver and vpsc-arbiter needs, plus their outputs.
#   small.mcap        0.2 s of two latched topics and the joint states: the base of the corrupted files.
#   corrupt/*.mcap    made from small.mcap by make_corrupt.py.
# A change to the IDL, the solver or the arbiter that changes their outputs needs new fixtures:
#   tests/data/bags/make_fixtures.sh [BUILD_DIR] [all|session|small]
# The box_session.mcap in the repository was recorded before the IDL's `component` members were renamed
# `component_name` (an IDL 4 keyword; 2026-12-17): its schemas still say `component`, and the lockstep and
# reference-reader tests replay it, so recordings made before the rename are known to play. small.mcap and
# corrupt/ were made after it. Re-create the session only when its contents must change (it then loses that role).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
bin="${1:-$root/build}/components"
which="${2:-all}"
case "$which" in all|session|small) ;; *) echo "make_fixtures.sh: expected all, session or small, got '$which'" >&2; exit 2 ;; esac
export CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"
export VPSC_DOMAIN_ID=$((150 + $$ % 50))
run="$(mktemp -d)"
trap 'rm -rf "$run"' EXIT

if [ "$which" != small ]; then
"$bin/vpsc-bag" record -o "$here/box_session.mcap" --quiet \
  --topics vpsc/steps,vpsc/joint_states,vpsc/ee_goal,vpsc/viewpoint_goal,vpsc/joint_commands,vpsc/visibility,vpsc/camera_nudge,vpsc/exploration &
rec=$!
sleep 1
"$root/launch-scripts/graph.sh" start --run-dir "$run/graph" --domain "$VPSC_DOMAIN_ID" \
  --components robot-sim,safety-gate,solver,arbiter,visibility,input-mapper,operator-sim >/dev/null
sleep 3
"$root/launch-scripts/graph.sh" stop --run-dir "$run/graph" >/dev/null
kill -INT "$rec"
wait "$rec"
fi
[ "$which" != session ] || { "$bin/vpsc-bag" info "$here/box_session.mcap"; exit 0; }

"$root/launch-scripts/graph.sh" start --run-dir "$run/graph2" --domain "$VPSC_DOMAIN_ID" \
  --components robot-sim,safety-gate,solver,arbiter >/dev/null
sleep 1
"$bin/vpsc-bag" record -o "$here/small.mcap" --quiet --duration 0.2 \
  --topics vpsc/mode,vpsc/component_status,vpsc/joint_states
"$root/launch-scripts/graph.sh" stop --run-dir "$run/graph2" >/dev/null
/usr/bin/python3 "$here/make_corrupt.py" "$here/small.mcap" "$here/corrupt"
"$bin/vpsc-bag" info "$here/small.mcap"
