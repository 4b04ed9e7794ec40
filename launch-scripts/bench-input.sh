#!/usr/bin/env bash
# The input PC's side of the latency (a benchmark: it prints, docs/results/input.md keeps the figures):
#   bench-input.sh [--build DIR] [--senders LIST] [--rates HZ,HZ] [--duration S] [--domain N] [--port P]
#                  [--exe FILE]
# For each sender of LIST (default: native,wine,gamepad,wine-gamepad,spacemouse) and each rate of --rates (default 80,250)
# runs `vpsc-bench-latency --bridge-port P -- SENDER...`: the graph and vpsc-input-bridge on 127.0.0.1:P on a
# private DDS domain, then the sender, which drives the hand for S seconds (default 30) at that rate. Printed
# per run: sender stamp -> bridge receive -> joint command (median/p99), and the packet interval jitter
# (std-dev, p99 of |interval - 1/rate|) of the sender's stamps and the bridge's.
#   native      build/components/vpsc-input-send --scenario: the hand circling with the clutch held (the
#               scenario's rate_hz = the rate)
#   wine        the same program for Windows, --exe FILE (default build/windows/vpsc-input-send.exe), under
#               wine64 (WINEPREFIX: build/wine-prefix, made on first use); skipped with a message when the
#               .exe or wine64 is missing
#   gamepad     vpsc-input-device --device gamepad --virtual-gamepad: RB held, the left stick circling
#               (params/input-devices/gamepad.yaml with rate_hz = the rate); its --stats line: the device
#               event read -> packet sent
#   wine-gamepad  the same with build/windows/vpsc-input-device.exe under wine (SDL's virtual pad there too)
#   spacemouse  vpsc-input-device --device spacemouse against tests' fake_spacenavd (SPNAV_SOCKET): the cap
#               pushed in a circle (a motion event every 10 ms), button 0 (the clutch) pressed and released
#               every 100 ms; each clutch event joined with the first packet that carries it: the daemon's
#               event send -> packet sent -> joint command, per event; and its --stats line
# Domain default 215, port 18930.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build" senders="native,wine,gamepad,wine-gamepad,spacemouse" rates="80,250" duration=30 domain=215 port=18930 exe=""
usage() { sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; }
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
  case "$s" in native|wine|gamepad|wine-gamepad|spacemouse) ;; *) die "--senders: unknown sender '$s' (valid: native, wine, gamepad, wine-gamepad, spacemouse)" ;; esac
done
for r in "${rate_list[@]}"; do
  [[ "$r" =~ ^[0-9]+$ ]] && [ "$r" -ge 1 ] && [ "$r" -le 1000 ] || die "--rates: expected whole Hz 1-1000, got '$r'"
done
[ -n "$exe" ] || exe="$build/windows/vpsc-input-send.exe"

tmp="$(mktemp -d)"
# The wine server of this script's prefix (if a wine run started one) ends with it.
trap '[ -z "${WINEPREFIX:-}" ] || wineserver -k 2> /dev/null || true; rm -rf "$tmp"' EXIT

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

# The virtual pad: RB (the clutch) pressed at 0.3 s and held, the left stick circling at 0.25 Hz (rows every
# 50 ms), for the run's duration.
make_gamepad_script() {  # $1 output
  awk -v dur="$duration" 'BEGIN {
    print "t_s,connected,leftx,lefty,rightx,righty,lefttrigger,righttrigger,buttons"
    print "0.0,1,0,0,0,0,0,0,"
    for (i = 6; 0.05 * i <= dur; ++i) {
      t = 0.05 * i; a = 2 * 3.14159265358979 * 0.25 * t
      printf "%.2f,1,%.3f,%.3f,0,0,0,0,rightshoulder\n", t, 0.6 * cos(a), 0.6 * sin(a)
    }
  }' > "$1"
}

# The fake daemon's script: once the device reader has connected, the cap pushed in a circle (x and -z, a
# motion event every 10 ms, as spacenavd sends while the cap moves) and button 0 pressed and released in turn
# every 100 ms (each a clutch event the packets show), for the run's duration.
make_spacenavd_script() {  # $1 output
  awk -v dur="$duration" 'BEGIN {
    print "+0 wait-client"
    pressed = 0
    for (i = 1; 0.01 * i <= dur; ++i) {
      t = 0.01 * i; a = 2 * 3.14159265358979 * 0.25 * t
      printf "+0.01 motion %d 0 %d 0 0 0\n", 200 * cos(a), 200 * sin(a)
      if (i % 10 == 0) { print "+0 " (pressed ? "release" : "press") " 0"; pressed = !pressed }
    }
    print "+0.5 exit"
  }' > "$1"
}

# The clutch events of the daemon's log joined with the packets (vpsc-bench-latency --packets-csv): each packet
# whose clutch bit differs from the packet before it carries the latest event before its send of that state.
join_clutch_events() {  # $1 daemon log, $2 packets csv
  python3 - "$1" "$2" <<'PY'
import csv, sys
events = []  # (wall ns, clutch state after it)
for line in open(sys.argv[1]):
    parts = line.split()
    if len(parts) >= 4 and parts[1] == "sent" and parts[2] in ("press", "release") and parts[3] == "0":
        events.append((int(parts[0]), parts[2] == "press"))
rows = list(csv.DictReader(open(sys.argv[2])))
def q(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(p * (len(v) - 1) + 0.5))] if v else float("nan")
sent, cmd, safe = [], [], []
for prev, row in zip(rows, rows[1:]):
    if int(row["sequence"]) != int(prev["sequence"]) + 1 or row["timed"] != "1":
        continue
    state = int(row["right_buttons"]) & 1
    if state == int(prev["right_buttons"]) & 1:
        continue
    send = int(row["sender_ns"])
    before = [t for t, s in events if t <= send and s == bool(state)]
    if not before:
        continue
    t = before[-1]
    sent.append((send - t) / 1e6)
    if row["command_ns"]:
        cmd.append((int(row["command_ns"]) - t) / 1e6)
    if row["safe_command_ns"]:
        safe.append((int(row["safe_command_ns"]) - t) / 1e6)
print(f"  clutch events joined: {len(sent)} of {len(events)} sent by the daemon (the warm-up's and a lost packet's left out)")
for name, v in (("daemon event -> packet sent", sent), ("daemon event -> joint command", cmd),
                ("daemon event -> safe command to the arms", safe)):
    print(f"  {name:44s} {len(v):8d} {q(v, 0.5):9.3f} {q(v, 0.99):9.3f} {max(v) if v else float('nan'):9.3f}")
PY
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
      wine|wine-gamepad)
        wine="$(command -v wine || true)"
        program="$exe"
        [ "$s" = wine ] || program="$build/windows/vpsc-input-device.exe"
        if [ -z "$wine" ] || [ ! -f "$program" ]; then
          echo "== $s at $r Hz: skipped: $( [ -z "$wine" ] && echo "no wine (apt-get install wine wine64)" || echo "no $program (the Windows build: docs/deployment.md)")"
          continue
        fi
        # A prefix of the build's own (never the user's ~/.wine), made once: wineboot takes ~10-30 s; without
        # Mono and Gecko (a console program needs neither, and their installers would ask).
        export WINEPREFIX="$build/bench-input-wine" WINEDEBUG=-all WINEDLLOVERRIDES="mscoree=;mshtml="
        if [ ! -f "$WINEPREFIX/system.reg" ]; then
          echo "(making the wine prefix $WINEPREFIX)"
          "$wine" wineboot --init > "$tmp/wineboot.log" 2>&1 || { cat "$tmp/wineboot.log" >&2; die "wineboot failed"; }
          wineserver -w
        fi
        # The Windows program reads its files through wine's Z: drive (the Unix root).
        winpath() { "$wine" winepath -w "$1" 2> /dev/null | tr -d '\r'; }
        if [ "$s" = wine ]; then
          sender=("$wine" "$program" --to "127.0.0.1:$port" --scenario "$(winpath "$scenario")")
        else
          sed -e "s|^rate_hz:.*|rate_hz: $r|" "$root/params/input-devices/gamepad.yaml" > "$tmp/wine-gamepad-$r.yaml"
          make_gamepad_script "$tmp/gamepad.csv"
          sender=("$wine" "$program" --device gamepad --to "127.0.0.1:$port" --params "$(winpath "$tmp/wine-gamepad-$r.yaml")"
                  --duration "$duration" --stats --virtual-gamepad "$(winpath "$tmp/gamepad.csv")")
        fi ;;
      gamepad|spacemouse)
        device_params="$tmp/$s-$r.yaml"
        sed -e "s|^rate_hz:.*|rate_hz: $r|" "$root/params/input-devices/$s.yaml" > "$device_params"
        sender=("$bin/vpsc-input-device" --device "$s" --to "127.0.0.1:$port" --params "$device_params"
                --duration "$duration" --stats)
        if [ "$s" = gamepad ]; then
          make_gamepad_script "$tmp/gamepad.csv"
          sender+=(--virtual-gamepad "$tmp/gamepad.csv")
        else
          daemon="$build/tests/fake_spacenavd"
          [ -x "$daemon" ] || { echo "== spacemouse at $r Hz: skipped: no $daemon (built with libspnav-dev)"; continue; }
          make_spacenavd_script "$tmp/spacenavd.txt"
          export SPNAV_SOCKET="$tmp/spnav-$r.sock"
          "$daemon" --socket "$SPNAV_SOCKET" --script "$tmp/spacenavd.txt" > "$tmp/spacenavd-$r.log" 2>&1 &
          daemon_pid=$!
        fi ;;
    esac
    case "$s" in native|wine) what="vpsc-input-send" ;; wine-gamepad) what="vpsc-input-device --device gamepad" ;;
      *) what="vpsc-input-device --device $s" ;; esac
    echo "== $s: $what at $r Hz"
    logs="$tmp/logs-$s-$r"
    "$bench" --domain "$domain" --rate "$r" --bridge-port "$port" --duration $((duration + 60)) \
      --log-dir "$logs" --packets-csv "$tmp/packets-$s-$r.csv" -- "${sender[@]}" ||
      { status=1; echo "(failed: the last lines of each log follow)"; tail -n 5 "$logs"/*.log; }
    echo "  the sender's log, last lines:"
    tail -3 "$logs/sender.log" 2>/dev/null | sed 's/^/    /'
    if [ "$s" = spacemouse ]; then
      kill "$daemon_pid" 2>/dev/null || true
      wait "$daemon_pid" 2>/dev/null || true
      join_clutch_events "$tmp/spacenavd-$r.log" "$tmp/packets-$s-$r.csv"
    fi
  done
done
exit $status
