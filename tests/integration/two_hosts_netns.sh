#!/usr/bin/env bash
# Two hosts on one Linux machine (a ctest; needs root, else skipped with exit 77): two network namespaces
# joined by a veth pair with private test addresses, made and removed here. The input side
# (launch-scripts/input-host.sh: vpsc-input-bridge + vpsc-input-send playing tests/data/scenarios/link_cut.yaml)
# in one, the solver side (launch-scripts/solver-host.sh: robot-sim, solver, arbiter, visibility, mapper,
# recording every topic) in the other, DDS across the link with multicast off (params/dds/two-hosts.xml).
# The test cuts the link for 2 s mid-motion (timed on the scenario's own clock), then restores it. From the solver side's recording it checks:
#   - the manipulator followed the operator across the link (the EE goal moved >= 8 cm, the commands moved);
#   - within the mapper's timeout (0.25 s, + 0.15 s margin) of the last sample before the cut the EE goal is
#     disengaged and frozen, and stays so for the rest of the cut (the hand's 5 cm then never arrive);
#   - after the link is back and the operator re-clutches, the goal moves on from where it froze (no jump:
#     the first engaged goal within 2 mm of the frozen one) and the joint commands never jump (every step
#     below 0.02 rad);
#   two_hosts_netns.sh BUILD_DIR
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "$1" && pwd)"
bin="$build/components"
[ "$(id -u)" = 0 ] || { echo "two_hosts_netns: skipped: needs root (network namespaces)"; exit 77; }
command -v ip >/dev/null || { echo "two_hosts_netns: skipped: no 'ip' command (iproute2)"; exit 77; }
domain=$(( 200 + $$ % 30 ))
source "$root/launch-scripts/netns-pair.sh"
tmp="$(mktemp -d)"
pids=()
cleanup() {
  netns_stop_processes
  netns_pair_down
  rm -rf "$tmp"
}
trap cleanup EXIT
netns_pair_up || { echo "two_hosts_netns: skipped: cannot create network namespaces and a veth pair"; exit 77; }

ip netns exec "$ns_sv" "$root/launch-scripts/solver-host.sh" --self "$a_sv" --peer "$a_in" --domain "$domain" \
  --run-dir "$tmp/solver" --record > "$tmp/solver-host.log" 2>&1 &
pids+=($!)
sleep 4  # the solver side is up and the camera has a view before the operator starts
ip netns exec "$ns_in" "$root/launch-scripts/input-host.sh" --self "$a_in" --peer "$a_sv" --domain "$domain" \
  --run-dir "$tmp/input" --scenario "$root/tests/data/scenarios/link_cut.yaml" --until-done > "$tmp/input-host.log" 2>&1 &
input=$!
pids+=($input)
# The scenario's clock: vpsc-input-send's "sending" line, stamped when it starts sending (on a busy machine
# this script may notice it late; the stamp is exact).
for _ in $(seq 600); do
  line=$(grep -m1 " INFO  sending " "$tmp/input/input-send.log" 2>/dev/null || true)
  [ -n "$line" ] && break
  sleep 0.1
done
[ -n "$line" ] || { echo "vpsc-input-send did not start within 60 s:"; cat "$tmp/input-host.log"; exit 1; }
t0=$(date -d "${line%% *}" +%s%N)
elapsed() { awk -v a="$t0" -v b="$(date +%s%N)" 'BEGIN { printf "%.2f", (b - a) / 1e9 }'; }
sleep_until() { local d; d=$(awk -v a="$t0" -v b="$(date +%s%N)" -v s="$1" 'BEGIN { printf "%.3f", s - (b - a) / 1e9 }'); [ "${d:0:1}" = "-" ] || sleep "$d"; }
# Cut at scenario time 10.5 s for 2 s (the cut's length from the cut itself, whenever it came). The checks
# below hold for a cut starting anywhere from 9.5 s (the first 10 cm done) to 14.5 s (it ends before the
# operator releases the clutch at 16.5 s); a cut outside that is this script's lateness and says so.
sleep_until 10.5
ip -n "$ns_in" link set "$if_in" down
cut_at=$(elapsed)
echo "link cut at scenario time $cut_at s"
sleep 2
ip -n "$ns_in" link set "$if_in" up
echo "link restored at scenario time $(elapsed) s"
awk -v c="$cut_at" 'BEGIN { exit !(c >= 9.5 && c <= 14.5) }' ||
  { echo "the cut came at $cut_at s, outside 9.5-14.5 s of the scenario: this machine was too busy for the test"; exit 1; }
wait "$input" || { echo "input host failed:"; cat "$tmp/input-host.log"; for f in "$tmp"/input/*.log; do tail -n 5 "$f"; done; exit 1; }
sleep 1.5
kill -TERM "${pids[0]}"
wait "${pids[0]}" || true
pids=()
[ -s "$tmp/solver/session.mcap" ] || { echo "no recording on the solver side"; cat "$tmp/solver-host.log"; exit 1; }
"$bin/vpsc-bag" info "$tmp/solver/session.mcap" | sed -n '1,5p'
for t in operator_input ee_goal joint_commands; do
  "$bin/vpsc-bag" export "$tmp/solver/session.mcap" --topic "vpsc/$t" --csv -o "$tmp/$t.csv" 2>/dev/null
done
/usr/bin/python3 - "$tmp" <<'PY'
import csv, sys
tmp = sys.argv[1]
def rows(name):
    with open(f"{tmp}/{name}.csv") as f:
        return list(csv.DictReader(f))
ops, goals, cmds = rows("operator_input"), rows("ee_goal"), rows("joint_commands")
t = lambda r: int(r["log_time_ns"]) * 1e-9
failures = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: failures.append(what)
check(len(ops) > 500, f"operator input crossed the link: {len(ops)} samples on the solver side")
gaps = [(t(a), t(b)) for a, b in zip(ops, ops[1:]) if t(b) - t(a) > 0.5]
check(len(gaps) == 1, f"one gap in the operator stream (the cut): {[(round(b - a, 2)) for a, b in gaps]}")
if failures: sys.exit(1)
cut_start, cut_end = gaps[0]
pos = lambda r: [float(r[f"pose.position.{k}"]) for k in "xyz"]
dist = lambda a, b: sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5
before = [g for g in goals if t(g) <= cut_start]
first_engaged = next(g for g in goals if g["engaged"] == "1")
moved = dist(pos(before[-1]), pos(first_engaged))
check(moved >= 0.08, f"the EE goal followed the operator before the cut: moved {moved * 100:.1f} cm")
held_from = cut_start + 0.4
during = [g for g in goals if held_from <= t(g) <= cut_end]
check(len(during) > 50, f"the mapper kept publishing the held goal during the cut ({len(during)} goals)")
frozen = pos(during[0])
check(all(g["engaged"] == "0" for g in during), "disengaged within 0.4 s of the last sample before the cut, and stayed so")
spread = max(dist(pos(g), frozen) for g in during)
check(spread < 1e-4, f"the goal stayed frozen during the cut (spread {spread * 1000:.3f} mm)")
after = [g for g in goals if t(g) > cut_end]
re = next((g for g in after if g["engaged"] == "1"), None)
check(re is not None, "the operator re-engaged after the link came back")
if re is not None:
    jump = dist(pos(re), frozen)
    check(jump < 0.002, f"no jump on re-engaging: first engaged goal {jump * 1000:.2f} mm from the frozen one")
    final = dist(pos(after[-1]), frozen)
    check(final >= 0.04, f"the goal moved on after re-clutching: {final * 100:.1f} cm")
    # The operator re-clutches at 17 s of the scenario: 2.5-7.5 s after the link came back (where the cut
    # fell in its window), and the goal follows at once.
    check(t(re) - cut_end < 9.0, f"resumed {t(re) - cut_end:.2f} s after the link came back (at the re-clutch)")
manip = [c for c in cmds if c["arm"] == "manipulator"]
cols = [k for k in manip[0] if k.startswith("position[") and manip[0][k] != ""]
q = lambda r: [float(r[k]) for k in cols]
step = max(max(abs(x - y) for x, y in zip(q(a), q(b))) for a, b in zip(manip, manip[1:]))
check(step < 0.02, f"joint commands never jump: largest step {step:.4f} rad")
travel = max(abs(x - y) for x, y in zip(q(manip[0]), q(manip[-1])))
check(travel > 0.05, f"the manipulator's commands followed the goal: up to {travel:.3f} rad per joint")
sys.exit(1 if failures else 0)
PY
echo "two hosts: the manipulator followed across the link, held on the cut and resumed without a jump"
