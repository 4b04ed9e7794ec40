#!/usr/bin/env bash
# The input PC's side of the latency (a benchmark: it prints, docs/results/input.md keeps the figures):
#   bench-input.sh [--build DIR] [--senders LIST] [--rates HZ,HZ] [--duration S] [--domain N] [--port P]
#                  [--exe FILE]
# For each sender of LIST (default: native,wine) and each rate of --rates (default 80,250) runs
# `vpsc-bench-latency --bridge-port P -- SENDER...`: the graph and vpsc-input-bridge on 127.0.0.1:P on a
# private DDS domain, then the sender, which plays S seconds (default 30) of the hand circling with the clutch
# held at that rate. Printed per run: sender stamp -> bridge receive -> joint command (median/p99), and the
# packet interval jitter (std-dev, p99 of |interval - 1/rate|) of the sender's stamps and the bridge's.
#   native   build/components/vpsc-input-send --scenario (the scenario's rate_hz)
#   wine     the same program for Windows, --exe FILE (default build/windows/vpsc-input-send.exe), under
#            wine64 (WINEPREFIX: build/wine-prefix, made on first use); skipped with a message when the
#            .exe or wine64 is missing
# Domain default 215, port 18930.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build" senders="native,wine" rates="80,250" duration=30 domain=215 port=18930 exe=""
usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "bench-input.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --build|--senders|--rates|--duration|--domain|--port|--exe)
      [ $# -ge 2 ] || die "$1 needs a value (see --help)" ;;&
    --build) build="$2"; shift 2 ;;
    --senders) senders="$2"; shift 2 ;;
    --rates) rates="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --exe) exe="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[[ "$duration" =~ ^[0-9]+$ ]] && [ "$duration" -ge 10 ] && [ "$duration" -le 600 ] || die "--duration: expected whole seconds 10-600, got '$duration'"
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || die "--domain: expected a DDS domain 0-232, got '$domain'"
[[ "$port" =~ ^[0-9]+$ ]] && [ "$port" -ge 1 ] && [ "$port" -le 65535 ] || die "--port: expected 1-65535, got '$port'"
build="$(cd "$build" 2>/dev/null && pwd)" || die "--build: no such directory '$build'"
bin="$build/components"
bench="$bin/vpsc-bench-latency"
[ -x "$bench" ] || die "no $bench (build the benchmarks: cmake --build $build)"
IFS=',' read -r -a sender_list <<< "$senders"
IFS=',' read -r -a rate_list <<< "$rates"
for s in "${sender_list[@]}"; do
  case "$s" in native|wine) ;; *) die "--senders: unknown sender '$s' (valid: native, wine)" ;; esac
done
for r in "${rate_list[@]}"; do
  [[ "$r" =~ ^[0-9]+$ ]] && [ "$r" -ge 1 ] && [ "$r" -le 1000 ] || die "--rates: expected whole Hz 1-1000, got '$r'"
done
[ -n "$exe" ] || exe="$build/windows/vpsc-input-send.exe"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# The hand circles 4 cm in the screen plane at 0.25 Hz with the clutch held (every packet a real solve), for
# the run's duration, sampled at $1 Hz; key frames every 0.25 s.
make_scenario() {  # $1 rate, $2 output
  awk -v rate="$1" -v dur="$duration" 'BEGIN {
    print "# bench-input.sh: the hand circling with the clutch held (made per run)"
    print "name: bench_input"
    print "rate_hz: " rate
    print "keyframes:"
    print "  - {t: 0.0, right: {position: [0.20, 1.00, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}"
    print "  - {t: 0.3, clutch: true}"
    for (i = 2; 0.25 * i <= dur; ++i) {
      t = 0.25 * i; a = 2 * 3.14159265358979 * 0.25 * (t - 0.5)
      printf "  - {t: %.2f, right: {position: [%.4f, %.4f, -0.3]}}\n", t, 0.20 + 0.04 * sin(a), 1.04 - 0.04 * cos(a)
    }
  }' > "$2"
}

echo "bench-input: $(date -u +%Y-%m-%dT%H:%M:%SZ), commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)," \
  "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(uname -r)," \
  "load average $(cut -d' ' -f1-3 /proc/loadavg)"
status=0
for s in "${sender_list[@]}"; do
  for r in "${rate_list[@]}"; do
    scenario="$tmp/bench_input_$r.yaml"
    make_scenario "$r" "$scenario"
    case "$s" in
      native)
        sender=("$bin/vpsc-input-send" --to "127.0.0.1:$port" --scenario "$scenario") ;;
      wine)
        wine="$(command -v wine64 || true)"
        if [ -z "$wine" ] || [ ! -f "$exe" ]; then
          echo "== wine at $r Hz: skipped: $( [ -z "$wine" ] && echo "no wine64 (apt-get install wine64)" || echo "no $exe (the Windows build: docs/deployment.md)")"
          continue
        fi
        # A prefix of the build's own (never the user's ~/.wine), made once: wineboot takes ~10-30 s.
        export WINEPREFIX="$build/wine-prefix" WINEDEBUG=-all
        if [ ! -f "$WINEPREFIX/system.reg" ]; then
          echo "(making the wine prefix $WINEPREFIX)"
          "$wine" wineboot --init > "$tmp/wineboot.log" 2>&1 || { cat "$tmp/wineboot.log" >&2; die "wineboot failed"; }
        fi
        # The Windows program reads the scenario through wine's Z: drive (the Unix root).
        sender=("$wine" "$exe" --to "127.0.0.1:$port" --scenario "Z:${scenario//\//\\}") ;;
    esac
    echo "== $s vpsc-input-send at $r Hz"
    "$bench" --domain "$domain" --rate "$r" --bridge-port "$port" --duration $((duration + 60)) \
      --log-dir "$tmp/logs-$s-$r" -- "${sender[@]}" || { status=1; echo "(failed: logs in $tmp/logs-$s-$r)"; cat "$tmp/logs-$s-$r/sender.log" 2>/dev/null | tail -5; }
    echo "  sender's log, last lines:"
    tail -3 "$tmp/logs-$s-$r/sender.log" 2>/dev/null | sed 's/^/    /'
  done
done
exit $status
