#!/usr/bin/env bash
# Soak run: the whole graph (robot-sim, safety-gate, solver, arbiter, visibility, input-mapper) with the
# operator scenario on loop for a fixed time; samples every component's resident memory, and at the end
# reports memory growth, solver deadline misses, collisions, the gate's refusals and latches, lost components
# and the EE error against stated bounds. Exit 0 if every bound holds, 1 if one does not, 2 for bad arguments.
#   launch-scripts/soak.sh [--duration S] [--run-dir DIR] [--scenario FILE] [--domain N]
#                          [--max-rss-growth-mb MB] [--max-deadline-miss-fraction F] [--deadline-ms D]
#                          [--max-ee-error-mm-p95 MM]
#   --duration        seconds of scripted operation (default 600: the full soak; CI runs 60)
#   --scenario        played on loop (default params/scenarios/box_loop.yaml: a closed loop, each play ends
#                     with the operator's hands where it started)
#   --max-rss-growth-mb   per component, how far its resident memory rose after the warm-up (the first 20 s
#                     or 20 %, whichever is less) above its level at the end of it (default 0.5: twice the
#                     ~0.26 MB that Cyclone's two receive buffers per process, 256 KiB each, can leave resident)
#   --max-deadline-miss-fraction  of solves longer than --deadline-ms (default 0.001; deadline 8 ms)
#   --max-ee-error-mm-p95  the solver's EE position error, 95th percentile over the run (default 20)
# The report is printed and written to RUN_DIR/soak-report.yaml; logs and the monitor's summary.yaml are in
# RUN_DIR (default runs/soak-YYYYmmdd-HHMMSS).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
bin="${VPSC_BIN_DIR:-$root/build/components}"
duration=600 run_dir="$root/runs/soak-$(date +%Y%m%d-%H%M%S)" scenario="$root/params/scenarios/box_loop.yaml"
domain=$((100 + $$ % 100)) max_growth_mb=0.5 max_miss=0.001 deadline_ms=8 max_ee_p95_mm=20
die() { echo "soak.sh: $*" >&2; exit 2; }
source "$here/dds-domain.sh"
number() { [[ "$2" =~ ^[0-9]+([.][0-9]+)?$ ]] || die "$1: expected a non-negative number, got '$2'"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) number "$1" "${2-}"; duration="$2"; shift 2 ;;
    --run-dir) run_dir="${2:?--run-dir needs a folder}"; shift 2 ;;
    --scenario) scenario="${2:?--scenario needs a file}"; shift 2 ;;
    --domain) check_domain --domain "${2-}"; domain="$2"; shift 2 ;;
    --max-rss-growth-mb) number "$1" "${2-}"; max_growth_mb="$2"; shift 2 ;;
    --max-deadline-miss-fraction) number "$1" "${2-}"; max_miss="$2"; shift 2 ;;
    --deadline-ms) number "$1" "${2-}"; deadline_ms="$2"; shift 2 ;;
    --max-ee-error-mm-p95) number "$1" "${2-}"; max_ee_p95_mm="$2"; shift 2 ;;
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[ -f "$scenario" ] || die "--scenario: no such file '$scenario'"
awk -v d="$duration" 'BEGIN { exit !(d >= 10) }' || die "--duration: at least 10 s, got $duration"
[ -x "$bin/vpsc-solver" ] || die "no build in $bin (run launch-scripts/setup.sh)"

mkdir -p "$run_dir"
export VPSC_DOMAIN_ID="$domain" CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"
graph() { "$here/graph.sh" "$@" --run-dir "$run_dir"; }
operator=""
cleanup() {
  trap - EXIT INT TERM
  [ -z "$operator" ] || { kill -TERM "$operator" 2>/dev/null || true; wait "$operator" 2>/dev/null || true; }
  graph stop > /dev/null 2>&1 || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM

components=(robot-sim safety-gate solver arbiter visibility input-mapper)
graph start --components "$(IFS=,; echo "${components[*]}")" --domain "$domain" > /dev/null
"$bin/vpsc-operator-sim" --params "$scenario" --loop > "$run_dir/operator-sim.log" 2>&1 < /dev/null &
operator=$!
echo "soak.sh: ${duration} s of $(basename "$scenario") on loop, DDS domain $domain, logs in $run_dir"

# Resident memory of every component (kB), every 5 s, while the monitor watches.
rss_file="$run_dir/rss.tsv"
echo -e "t_s\tcomponent\trss_kb" > "$rss_file"
sample_rss() {
  local t="$1" c pid kb
  for c in "${components[@]}" operator-sim; do
    if [ "$c" = operator-sim ]; then pid="$operator"; else pid="$(cat "$run_dir/$c.pid" 2>/dev/null || true)"; fi
    kb="$(awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status" 2>/dev/null || true)"
    [ -z "$kb" ] || echo -e "$t\t$c\t$kb" >> "$rss_file"
  done
}
"$bin/vpsc-monitor" --params "$root/params/nodes/monitor.yaml" --quiet --duration "$duration" \
  --deadline-ms "$deadline_ms" --summary "$run_dir/summary.yaml" > "$run_dir/monitor-summary.txt" 2> "$run_dir/monitor.log" &
monitor=$!
start_s=$(date +%s.%N)
while kill -0 "$monitor" 2>/dev/null; do
  sample_rss "$(awk -v a="$start_s" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')"
  for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$monitor" 2>/dev/null && sleep 0.5; done
done
wait "$monitor" || true
alive_at_end=1
graph status > "$run_dir/status.txt" 2>&1 || alive_at_end=0
kill -0 "$operator" 2>/dev/null || alive_at_end=0
cleanup

value() { awk -v k="$1" -F': ' '$1 == k { print $2 }' "$run_dir/summary.yaml"; }
warmup=$(awk -v d="$duration" 'BEGIN { w = d * 0.2; if (w > 20) w = 20; print w }')
# Per component: RSS at the first sample after the warm-up, and how far above it the highest later sample
# was (RSS saws up and down by ~0.13 MB as Cyclone's receive buffers fill and are replaced: the last sample
# can be at the bottom of a tooth, the highest cannot hide a rise).
growth_report="$(awk -F'\t' -v w="$warmup" 'NR > 1 && $1 >= w { if (!($2 in first)) first[$2] = $3
    if (!($2 in peak) || $3 > peak[$2]) peak[$2] = $3 }
  END { for (c in first) printf "%s %.2f %.2f\n", c, first[c] / 1024, (peak[c] - first[c]) / 1024 }' "$rss_file" | sort)"
max_growth=$(echo "$growth_report" | awk 'BEGIN { m = -1e9 } { if ($3 > m) m = $3 } END { print m }')
solves=$(value solver_cycles); misses=$(value solves_over_deadline); collisions=$(value collisions)
lost=$(value components_lost)
miss_fraction=$(awk -v m="$misses" -v n="$solves" 'BEGIN { printf "%.6f", (n > 0 ? m / n : 1) }')
refused=$(grep -ho "refused [0-9]* commands" "$run_dir"/safety-gate.log | awk '{ s += $2 } END { print s + 0 }')
# The monitor's safety_gate section: a latch froze the arms (a soak that latched did not soak).
gate_latched=$(awk -F': ' '$1 == "  ever_latched" { print ($2 == "true") ? 1 : 0 }' "$run_dir/summary.yaml")
gate_latched=${gate_latched:-1}  # no gate section: not seen, count it as failed
ee_p95=$(value ee_error_mm_p95)
ee_p95_checked=$ee_p95  # "nan" (no solver status seen) or no summary: not measured, count it as failed
[[ "$ee_p95" =~ ^[0-9]+([.][0-9]+)?(e[-+]?[0-9]+)?$ ]] || ee_p95_checked=1e9

check() { if awk "BEGIN { exit !($1) }"; then echo "ok"; else echo "FAILED"; fi; }
{
  echo "duration_s: $duration"
  echo "scenario: $(basename "$scenario")"
  echo "warmup_s: $warmup"
  echo "rss_mb:  # per component: at the end of the warm-up, and the most it rose above that later"
  echo "$growth_report" | awk '{ printf "  %s: {start: %s, growth: %s}\n", $1, $2, $3 }'
  echo "max_rss_growth_mb: $max_growth  # bound $max_growth_mb: $(check "$max_growth <= $max_growth_mb")"
  echo "solves: $solves"
  echo "solves_over_deadline: $misses  # deadline $deadline_ms ms"
  echo "deadline_miss_fraction: $miss_fraction  # bound $max_miss: $(check "$miss_fraction <= $max_miss")"
  echo "solve_ms_p99: $(value solve_ms_p99)"
  echo "solve_ms_max: $(value solve_ms_max)"
  echo "collisions: $collisions  # bound 0: $(check "$collisions == 0")"
  echo "components_lost: $lost  # bound 0: $(check "$lost == 0")"
  echo "all_running_at_end: $alive_at_end  # $(check "$alive_at_end == 1")"
  echo "safety_gate_refused: $refused"
  echo "safety_gate_latched: $gate_latched  # bound 0: $(check "$gate_latched == 0")"
  echo "visible_fraction_outside_exploration: $(value visible_fraction_outside_exploration)"
  echo "ee_error_mm_p95: $ee_p95  # bound $max_ee_p95_mm: $(check "$ee_p95_checked <= $max_ee_p95_mm")"
} > "$run_dir/soak-report.yaml.tmp"
verdict=0
awk "BEGIN { exit !($max_growth <= $max_growth_mb && $miss_fraction <= $max_miss && $collisions == 0 && $lost == 0 && $alive_at_end == 1 && $gate_latched == 0 && $ee_p95_checked <= $max_ee_p95_mm) }" || verdict=1
echo "verdict: $([ $verdict = 0 ] && echo pass || echo FAIL)" >> "$run_dir/soak-report.yaml.tmp"
mv "$run_dir/soak-report.yaml.tmp" "$run_dir/soak-report.yaml"
echo "soak report ($run_dir/soak-report.yaml):"
sed 's/^/  /' "$run_dir/soak-report.yaml"
exit $verdict
