#!/usr/bin/env bash
# Benchmark (needs root; prints figures, never fails on a timing): the two-machine deployment on one Linux
# machine -- two network namespaces joined by a veth pair (launch-scripts/netns-pair.sh), the input side
# (input-host.sh: vpsc-input-bridge + vpsc-input-send playing params/scenarios/two_hosts_circle.yaml: 6 s
# idle, then ~28 s of circling with the clutch held) in one, the solver side (solver-host.sh, recording) in
# the other. From the solver side's recording: operator sample (stamped by the bridge on the input host) ->
# joint command received on the solver host, median/p99; and the stream's health: gaps in the operator
# input, the mapper's holds (engaged -> disengaged while the operator holds the clutch) and recoveries.
#   launch-scripts/bench-two-hosts.sh [--loss PERCENT] [--delay-ms MS]
# --loss/--delay-ms add packet loss / delay to both directions of the link: with tc netem where the kernel
# has it, else through a relay namespace between the two (tests/tools/udp_impair_relay.py; each host then
# advertises the relay's address, so every DDS datagram crosses it).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
loss=0 delay=0
while [ $# -gt 0 ]; do
  case "$1" in
    --loss) loss="$2"; shift 2 ;; --delay-ms) delay="$2"; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench-two-hosts.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" = 0 ] || { echo "bench-two-hosts.sh: needs root (network namespaces)" >&2; exit 2; }
source "$here/netns-pair.sh"
tmp="$(mktemp -d)" domain=$(( 200 + $$ % 30 )) pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  if [ -n "${ns_rt:-}" ]; then netns_relay_down; else netns_pair_down; fi
  [ ! -s "$tmp/relay.log" ] || cat "$tmp/relay.log" >&2
  rm -rf "$tmp"
}
trap cleanup EXIT
impaired="none" peer_in="" peer_sv="" advertise_in=() advertise_sv=()
if [ "$loss" = 0 ] && [ "$delay" = 0 ]; then
  netns_pair_up
  peer_in="$a_sv" peer_sv="$a_in"
else
  # Prefer the kernel's netem on a direct link; without it, a relay namespace that delays and drops.
  netns_pair_up
  netem=1
  for pair in "$ns_in:$if_in" "$ns_sv:$if_sv"; do
    ip netns exec "${pair%%:*}" tc qdisc add dev "${pair##*:}" root netem delay "${delay}ms" loss "${loss}%" 2> "$tmp/tc.err" || { netem=0; break; }
  done
  if [ $netem = 1 ]; then
    impaired="netem: ${loss}% loss, ${delay} ms delay each way"
    peer_in="$a_sv" peer_sv="$a_in"
  else
    echo "bench-two-hosts.sh: no tc netem in this kernel ($(cat "$tmp/tc.err")): using a userspace relay" >&2
    netns_pair_down
    netns_relay_up
    ports="$(( 7400 + 250 * domain + 10 ))-$(( 7400 + 250 * domain + 51 ))"
    ip netns exec "$ns_rt" /usr/bin/python3 "$root/tests/tools/udp_impair_relay.py" --ports "$ports" \
      --delay-ms "$delay" --loss "$loss" --seed 7 \
      --forward "$relay_for_sv=$a_in" --forward "$relay_for_in=$a_sv" 2> "$tmp/relay.log" &
    pids+=($!)
    impaired="userspace relay: ${loss}% loss, ${delay} ms delay each way"
    peer_in="$relay_for_in" peer_sv="$relay_for_sv"
    advertise_in=(--advertise "$relay_for_sv") advertise_sv=(--advertise "$relay_for_in")
  fi
fi
ip netns exec "$ns_sv" "$here/solver-host.sh" --self "$a_sv" --peer "$peer_sv" "${advertise_sv[@]}" \
  --domain "$domain" --run-dir "$tmp/solver" --record > "$tmp/solver-host.log" 2>&1 &
pids+=($!)
sleep 4
echo "bench-two-hosts.sh: playing ~46 s of operator input across the link (impairment: $impaired)..." >&2
ip netns exec "$ns_in" "$here/input-host.sh" --self "$a_in" --peer "$peer_in" "${advertise_in[@]}" --domain "$domain" \
  --run-dir "$tmp/input" --scenario "$root/params/scenarios/two_hosts_circle.yaml" --until-done > "$tmp/input-host.log" 2>&1
sleep 1
solver_pid=${pids[-1]}
kill -TERM "$solver_pid"; wait "$solver_pid" || true
for t in operator_input ee_goal joint_commands; do
  "$root/build/components/vpsc-bag" export "$tmp/solver/session.mcap" --topic "vpsc/$t" --csv -o "$tmp/$t.csv" 2>/dev/null
done
/usr/bin/python3 - "$tmp" "$impaired" <<'PY'
import csv, sys
tmp, impaired = sys.argv[1], sys.argv[2]
rows = lambda n: list(csv.DictReader(open(f"{tmp}/{n}.csv")))
ops, goals, cmds = rows("operator_input"), rows("ee_goal"), rows("joint_commands")
ns = lambda r, k: int(r[k + ".sec"]) * 10**9 + int(r[k + ".nanosec"])
sent = {ns(r, "header.stamp") for r in ops}
lat = sorted((int(c["log_time_ns"]) - ns(c, "source_stamp")) * 1e-6 for c in cmds
             if c["arm"] == "manipulator" and ns(c, "source_stamp") in sent)
pct = lambda v, p: v[min(len(v) - 1, int(p * len(v)))] if v else float("nan")
t = [int(r["log_time_ns"]) * 1e-9 for r in ops]
gaps = [b - a for a, b in zip(t, t[1:])]
clutched = [r for r in ops if int(r["controllers[0].buttons"]) & 1]
engaged = [g["engaged"] == "1" for g in goals]
# A disengagement while the operator still holds the clutch (as of the latest sample that arrived) is a hold
# of the dead-man logic; one after a release is the operator's own.
import bisect
clutch_at = lambda ns_: (lambda i: i >= 0 and int(ops[i]["controllers[0].buttons"]) & 1)(bisect.bisect_right([int(r["log_time_ns"]) for r in ops], ns_) - 1)
drops = [int(b["log_time_ns"]) for a, b in zip(goals, goals[1:]) if a["engaged"] == "1" and b["engaged"] == "0"]
holds = sum(1 for d in drops if clutch_at(d))
releases = len(drops) - holds
recoveries = sum(1 for a, b in zip(engaged, engaged[1:]) if not a and b)
print(f"two hosts (network namespaces, veth), impairment: {impaired}")
print(f"  operator samples received on the solver side: {len(ops)}, with the clutch held: {len(clutched)}")
print(f"  operator sample -> joint command: {len(lat)} samples, median {pct(lat, .5):.2f} ms, p99 {pct(lat, .99):.2f} ms, max {lat[-1] if lat else float('nan'):.2f} ms")
print(f"  operator input gaps: max {max(gaps) * 1000:.1f} ms; > 50 ms: {sum(g > 0.05 for g in gaps)}; > 250 ms (the mapper's timeout): {sum(g > 0.25 for g in gaps)}")
print(f"  mapper holds with the clutch held: {holds}; operator releases: {releases}; engagements: {recoveries}; engaged {sum(engaged) / max(1, len(engaged)) * 100:.0f} % of {len(goals)} goals")
PY
