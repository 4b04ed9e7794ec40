#!/usr/bin/env bash
# A SpaceMouse or a gamepad drives the simulated arms, end to end (a ctest; needs root for the network namespaces, else
# skipped with exit 77): the solver side (launch-scripts/solver-host.sh --record: robot-sim, solver, arbiter,
# visibility, mapper) in one namespace, the input side (launch-scripts/input-host.sh --device spacemouse:
# vpsc-input-bridge + vpsc-input-device) in another, joined by a veth pair (launch-scripts/netns-pair.sh),
# DDS across it as between two machines. The SpaceMouse (CASE spacemouse) is tests/tools/fake_spacenavd on a
# private UNIX socket (SPNAV_SOCKET; a path socket is reachable from both namespaces), playing: button 0
# pressed (the clutch), the cap pushed right at half deflection for 3 s, released. The gamepad (CASE gamepad)
# is an SDL virtual pad (input-host.sh --virtual-gamepad tests/data/input-device/gamepad_e2e.csv): RB held,
# the left stick right at 0.6 for 3 s, released. From the solver side's recording it checks:
#   - the operator input crossed over: vpsc/operator_input from the bridge, the clutch on in the middle;
#   - the EE goal was engaged and moved >= 5 cm, to the right *in the camera's view* (vpsc/camera_pose's
#     optical x, as docs/components/input-mapper.md says: the hand right moves the tool right on the screen):
#     at least 0.8 of the motion along the camera's x, little along its y (image down) and z (forward);
#   - the manipulator's joint commands followed (some joint moved > 0.02 rad) without a step over 0.02 rad.
#   device_drives_arms.sh BUILD_DIR DOMAIN spacemouse|gamepad
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "$1" && pwd)"
domain="$2" kind="${3-}"
case "$kind" in spacemouse|gamepad) ;; *) echo "usage: device_drives_arms.sh BUILD_DIR DOMAIN spacemouse|gamepad"; exit 2 ;; esac
bin="$build/components"
[ "$(id -u)" = 0 ] || { echo "device_drives_arms: skipped: needs root (network namespaces)"; exit 77; }
command -v ip >/dev/null || { echo "device_drives_arms: skipped: no 'ip' command (iproute2)"; exit 77; }
source "$root/launch-scripts/netns-pair.sh"
tmp="$(mktemp -d)"
pids=()
cleanup() {
  netns_stop_processes
  netns_pair_down
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM  # (ctest's timeout: the namespaces are removed all the same)
netns_pair_up || { echo "device_drives_arms: skipped: cannot create network namespaces and a veth pair"; exit 77; }
fail() { echo "device_drives_arms: FAILED: $*"; for f in "$tmp"/*.log "$tmp"/input/*.log; do echo "== $f"; tail -n 8 "$f"; done; exit 1; }

ip netns exec "$ns_sv" "$root/launch-scripts/solver-host.sh" --self "$a_sv" --peer "$a_in" --domain "$domain" \
  --run-dir "$tmp/solver" --record > "$tmp/solver-host.log" 2>&1 &
solver=$!
pids+=($solver)
# The input side once the solver side is up (its "DDS domain" line: graph.sh started every component), and
# the device's motion a few seconds later, while the camera finds its view.
for _ in $(seq 1200); do
  grep -q "solver-host: DDS domain" "$tmp/solver-host.log" 2>/dev/null && break
  kill -0 "$solver" 2>/dev/null || fail "solver-host.sh stopped"
  sleep 0.1
done
if [ "$kind" = spacemouse ]; then
  # The SpaceMouse's script starts when vpsc-input-device has connected (wait-client).
  cat > "$tmp/spacemouse.txt" <<'EOF'
+0 wait-client
+3 press 0
+0.5 motion 175 0 0 0 0 0
+3 motion 0 0 0 0 0 0
+0.5 release 0
EOF
  "$build/tests/fake_spacenavd" --socket "$tmp/spnav.sock" --script "$tmp/spacemouse.txt" > "$tmp/spacenavd.log" 2>&1 &
  spacenavd=$!
  pids+=($spacenavd)
  device_args=(--device spacemouse)
  done_line="sent release 0" done_log="$tmp/spacenavd.log"
else
  spacenavd=""
  device_args=(--device gamepad --virtual-gamepad "$root/tests/data/input-device/gamepad_e2e.csv")
  done_line="device found" done_log="$tmp/input/input-device.log"
fi
SPNAV_SOCKET="$tmp/spnav.sock" ip netns exec "$ns_in" "$root/launch-scripts/input-host.sh" --self "$a_in" \
  --peer "$a_sv" --domain "$domain" --run-dir "$tmp/input" "${device_args[@]}" > "$tmp/input-host.log" 2>&1 &
input=$!
pids+=($input)
# Each wait is for what the step before caused; the patience (120 s) only bounds a failure.
for _ in $(seq 1200); do
  grep -q "$done_line" "$done_log" 2>/dev/null && break
  kill -0 "$input" 2>/dev/null || fail "input-host.sh stopped"
  kill -0 "$solver" 2>/dev/null || fail "solver-host.sh stopped"
  sleep 0.1
done
grep -q "$done_line" "$done_log" 2>/dev/null || fail "no '$done_line' within 120 s"
# The virtual pad plays its 7 s from when it was found (its own timeline).
[ "$kind" = spacemouse ] || sleep 7.5
sleep 1.5  # the last samples and goals reach the recording
grep -q "device found" "$tmp/input/input-device.log" || fail "vpsc-input-device never found the $kind"
kill -TERM "$input"; wait "$input" || true
kill -TERM "$solver"; wait "$solver" || true
pids=($spacenavd)  # (the fake daemon serves until told to stop: cleanup does)
[ -s "$tmp/solver/session.mcap" ] || fail "no recording on the solver side"
for t in operator_input ee_goal joint_commands camera_pose; do
  "$bin/vpsc-bag" export "$tmp/solver/session.mcap" --topic "vpsc/$t" --csv -o "$tmp/$t.csv" 2>/dev/null ||
    fail "no vpsc/$t in the recording"
done
/usr/bin/python3 - "$tmp" <<'PY' || fail "the checks above"
import csv, math, sys
tmp = sys.argv[1]
def rows(name):
    with open(f"{tmp}/{name}.csv") as f:
        return list(csv.DictReader(f))
ops, goals, cmds, cams = rows("operator_input"), rows("ee_goal"), rows("joint_commands"), rows("camera_pose")
t = lambda r: int(r["log_time_ns"]) * 1e-9
failures = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: failures.append(what)
check(len(ops) > 300, f"the device's packets crossed over: {len(ops)} operator-input samples")
engaged = [g for g in goals if g["engaged"] == "1"]
check(len(engaged) > 100, f"the EE goal was engaged while the clutch was held ({len(engaged)} goals)")
if failures: sys.exit(1)
pos = lambda r: [float(r[f"pose.position.{k}"]) for k in "xyz"]
d = [b - a for a, b in zip(pos(engaged[0]), pos(engaged[-1]))]
n = math.sqrt(sum(v * v for v in d))
check(n >= 0.05, f"the EE goal moved {n * 100:.1f} cm while clutched")
# The camera's optical axes in the world when the motion started (x right, y down, z forward).
cam = min(cams, key=lambda c: abs(t(c) - t(engaged[0])))
qx, qy, qz, qw = (float(cam[f"pose.orientation.{k}"]) for k in "xyzw")
ax = [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qz * qw), 2 * (qx * qz - qy * qw)]
ay = [2 * (qx * qy - qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + qx * qw)]
az = [2 * (qx * qz + qy * qw), 2 * (qy * qz - qx * qw), 1 - 2 * (qx * qx + qy * qy)]
dot = lambda a, b: sum(x * y for x, y in zip(a, b))
if n > 0:
    right, down, fwd = dot(d, ax) / n, dot(d, ay) / n, dot(d, az) / n
    check(right >= 0.8, f"to the right in the camera's view: {right:.2f} of the motion along the optical x "
          f"(down {down:.2f}, forward {fwd:.2f})")
manip = [c for c in cmds if c["arm"] == "manipulator"]
cols = [k for k in manip[0] if k.startswith("position[") and manip[0][k] != ""]
q = lambda r: [float(r[k]) for k in cols]
step = max(max(abs(x - y) for x, y in zip(q(a), q(b))) for a, b in zip(manip, manip[1:]))
travel = max(abs(x - y) for x, y in zip(q(manip[0]), q(manip[-1])))
check(travel > 0.02, f"the manipulator's commands followed: up to {travel:.3f} rad per joint")
check(step < 0.02, f"joint commands never jump: largest step {step:.4f} rad")
sys.exit(1 if failures else 0)
PY
echo "device drives arms: the $kind moved the manipulator to the right in the camera's view"
