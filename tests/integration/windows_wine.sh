#!/usr/bin/env bash
# The input PC's Windows programs, run (a ctest): build/windows/vpsc-input-send.exe -- cross-built with MinGW-w64,
# statically linked (components/windows) -- runs under Wine and sends tests/data/scenarios/every_field.yaml over
# UDP on the loopback to the Linux vpsc-input-bridge on a private DDS domain; the vpsc/operator_input samples
# recorded with vpsc-bag must be those of the Linux vpsc-input-send playing the same scenario, sample for sample:
# the same count and sequence numbers, and buttons, tracking flags and poses bit for bit -- everything but the
# times, which are checked in each run alone: header.stamp - sender_stamp in [0, 1 s), one host's clock
# (compare_operator_input.py). Exit 77 (skipped) only without wine or the MinGW-w64 compiler;
# with both, a missing .exe is a failure (launch-scripts/windows-deps.sh, then cmake, builds it).
#   tests/integration/windows_wine.sh BUILD_DIR DOMAIN PORT
set -euo pipefail
usage="usage: windows_wine.sh BUILD_DIR DOMAIN PORT"
build="$(cd "${1:?$usage}" && pwd)"
domain="${2:?$usage}"
port="${3:?$usage}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$build/components"
win="$build/windows"
command -v wine > /dev/null || { echo "windows-wine: skipped: wine is not installed (apt-get install wine wine64)"; exit 77; }
command -v x86_64-w64-mingw32-g++-posix > /dev/null ||
  { echo "windows-wine: skipped: no MinGW-w64 (apt-get install g++-mingw-w64-x86-64-posix)"; exit 77; }
fail() { echo "windows-wine test FAILED: $*" >&2; keep=1; exit 1; }
[ -f "$win/vpsc-input-send.exe" ] ||
  fail "$win/vpsc-input-send.exe was not built: run launch-scripts/windows-deps.sh --build-dir $build, then cmake and build again (setup.sh does)"

tmp="$(mktemp -d)"
bridge="" recorder="" sender=""
stop() {  # $1 pid: SIGTERM and wait (its exit status into $stopped_rc)
  stopped_rc=0
  kill -TERM "$1" 2> /dev/null || true
  wait "$1" 2> /dev/null || stopped_rc=$?
}
cleanup() {
  for p in $sender $bridge $recorder; do stop "$p"; done
  # The Wine server this test's prefix started (it lingers a few seconds after the last program).
  [ -z "${WINEPREFIX:-}" ] || wineserver -k 2> /dev/null || true
  if [ "${keep:-0}" = 1 ]; then echo "files kept in $tmp" >&2; else rm -rf "$tmp"; fi
}
trap 'keep=1; cleanup' ERR
trap cleanup EXIT
export VPSC_DOMAIN_ID="$domain" CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"

# This test's own Wine prefix (a prefix being created must not be shared), made once and kept in the build
# tree: creating one takes seconds. No Mono or Gecko (their installers would wait for a click).
export WINEPREFIX="$build/tests/wine-windows_wine" WINEDEBUG=-all WINEDLLOVERRIDES="mscoree=;mshtml="
if [ ! -f "$WINEPREFIX/vpsc-prefix-ready" ]; then
  rm -rf "$WINEPREFIX"
  mkdir -p "$(dirname "$WINEPREFIX")"
  wine wineboot --init > "$tmp/wineboot.log" 2>&1 || { cat "$tmp/wineboot.log"; fail "wineboot could not make $WINEPREFIX"; }
  wineserver -w
  touch "$WINEPREFIX/vpsc-prefix-ready"
fi
winpath() { wine winepath -w "$1" 2> /dev/null | tr -d '\r'; }

# A bridge that listens on the loopback only.
sed 's/^listen_address: .*/listen_address: 127.0.0.1/' "$root/params/nodes/input-bridge.yaml" > "$tmp/bridge.yaml"
wait_for_line() {  # $1 file, $2 regex, $3 pid that must stay alive, $4 what: up to 60 s
  for _ in $(seq 600); do
    grep -q -- "$2" "$1" && return 0
    kill -0 "$3" 2> /dev/null || { tail -n 20 "$1"; fail "$4: the process ended"; }
    sleep 0.1
  done
  tail -n 20 "$1"
  fail "$4: no '$2' in $1 within 60 s"
}

# session NAME COMMAND...: a fresh bridge and recorder, COMMAND run to its end once the recorder reads the
# bridge, then both stopped once the bridge has drained its socket; the samples into $tmp/NAME.csv.
session() {
  local name="$1"
  shift
  "$bin/vpsc-bag" record -o "$tmp/$name.mcap" --topics vpsc/operator_input > "$tmp/$name-bag.log" 2>&1 &
  recorder=$!
  "$bin/vpsc-input-bridge" --params "$tmp/bridge.yaml" --port "$port" > "$tmp/$name-bridge.log" 2>&1 &
  bridge=$!
  wait_for_line "$tmp/$name-bridge.log" "listening on UDP 127.0.0.1:$port" "$bridge" "$name: the bridge's start"
  wait_for_line "$tmp/$name-bridge.log" "vpsc/operator_input: 1 reader" "$bridge" "$name: the recorder's match"
  # The sender to its end, however long Wine takes to start (no fixed wait).
  "$@" > "$tmp/$name-sender.log" 2>&1 &
  sender=$!
  local rc=0
  wait "$sender" || rc=$?
  sender=""
  [ "$rc" = 0 ] || { cat "$tmp/$name-sender.log"; fail "$name: the sender exited with status $rc"; }
  # Drained: the bridge's status is "no valid packet ... for" once a wait for a packet found none and the last
  # one is silence_warning_s old -- a packet still in its socket would have been read first. (An earlier such
  # line, from a stall of the sender, is followed by "receiving from" when the packets come again.)
  local status=""
  for _ in $(seq 600); do
    status="$(grep -E "receiving from|no valid packet from" "$tmp/$name-bridge.log" | tail -n 1)"
    case "$status" in *"no valid packet from"*) break ;; esac
    kill -0 "$bridge" 2> /dev/null || break
    sleep 0.1
  done
  case "$status" in
    *"no valid packet from"*) ;;
    *) tail -n 20 "$tmp/$name-bridge.log"; fail "$name: the bridge did not fall silent after the sender ended" ;;
  esac
  stop "$bridge"
  bridge=""
  [ "$stopped_rc" = 0 ] || { tail -n 20 "$tmp/$name-bridge.log"; fail "$name: the bridge exited with status $stopped_rc"; }
  stop "$recorder"
  recorder=""
  [ "$stopped_rc" = 0 ] || { tail -n 20 "$tmp/$name-bag.log"; fail "$name: the recorder exited with status $stopped_rc"; }
  "$bin/vpsc-bag" export "$tmp/$name.mcap" --topic vpsc/operator_input --csv > "$tmp/$name.csv"
  echo "$name: $(sed -n 's/.*\(sent [0-9]* packets.*\)/\1/p' "$tmp/$name-sender.log" | tr -d '\r');" \
    "bridge: $(sed -n 's/.*\(stopped: accepted [0-9]* packets\)/\1/p' "$tmp/$name-bridge.log");" \
    "recorded $(($(wc -l < "$tmp/$name.csv") - 1)) samples"
}

# A bad flag: the Windows program's own error and exit status (runMain's 2), through Wine.
rc=0
wine "$win/vpsc-input-send.exe" --to 127.0.0.1 --scenario x.yaml > "$tmp/usage.log" 2>&1 || rc=$?
[ "$rc" = 2 ] && grep -q "port must be 1-65535\|expected HOST:PORT" "$tmp/usage.log" ||
  { cat "$tmp/usage.log"; fail "vpsc-input-send.exe --to 127.0.0.1: exit status $rc, expected 2 with the --to error"; }

scenario="$root/tests/data/scenarios/every_field.yaml"
first=4000  # both senders start here: the sample numbers must match
session linux "$bin/vpsc-input-send" --to "127.0.0.1:$port" --scenario "$scenario" --start-sequence "$first"
session wine wine "$win/vpsc-input-send.exe" --to "127.0.0.1:$port" --scenario "$(winpath "$scenario")" \
  --start-sequence "$first"
python3 "$root/tests/integration/compare_operator_input.py" exact "$tmp/linux.csv" "$tmp/wine.csv" \
  --first-sequence "$first" --samples "$(sed -n 's/.*sending \([0-9]*\) samples.*/\1/p' "$tmp/linux-sender.log")" ||
  fail "the Windows vpsc-input-send's samples differ from the Linux one's"

# vpsc-input-device --device gamepad with an SDL virtual pad (SDL2 built for Windows from Debian's source, its
# Windows joystick code under Wine): one script, gamepad_every_action.csv, played by both builds. Its rows, each
# one change at least 0.2 s after the last: RB (clutch) at 0.5 s; the left stick fully right 0.8-1.8 s (the
# right hand +x at 0.25 m/s: 0.25 m); RB released; LB (nudge) 2.4-3.1 s with the stick up 2.6-2.9 s (the camera
# hand pushed away, then springing back); Y (one exploration press) at 3.5 s; RB at 4.0 s; the pad unplugged at
# 4.3 s and back at 4.6 s with RB still held (no clutch: it needs a fresh press), released, pressed again at
# 5.1 s (clutch), released at 5.4 s. The hands step by each tick's real time, so the two runs' packets differ
# in count and in the poses between ticks; what must be the same: numbers without a gap, the same sequence of
# button and tracking states, and where the hands are at the end of each state (and the camera hand's nudge
# peak) -- within what one late tick at each of the two edges of the stick's motion can make, 2 x 0.25 m/s x
# max_step_s (0.1 s) = 5 cm (out of the 25 cm travelled), and for orientations 2 x 1.5 rad/s x 0.1 s = 0.3 rad;
# in each run alone, no step beyond the params' speed limits, and every sender_stamp the send time.
if [ -f "$win/vpsc-input-device.exe" ]; then
  pad="$root/tests/data/input-device/gamepad_every_action.csv"
  gamepad_params="$root/params/input-devices/gamepad.yaml"
  session device-linux "$bin/vpsc-input-device" --device gamepad --params "$gamepad_params" --virtual-gamepad "$pad" \
    --to "127.0.0.1:$port" --start-sequence "$first" --duration 6
  session device-wine wine "$win/vpsc-input-device.exe" --device gamepad --params "$(winpath "$gamepad_params")" \
    --virtual-gamepad "$(winpath "$pad")" --to "127.0.0.1:$port" --start-sequence "$first" --duration 6
  # The params' own limits bound each packet's step (a scalar key: "key: value  # comment").
  param() { sed -n "s/^$1: *\([0-9.eE+-]*\).*/\1/p" "$gamepad_params"; }
  python3 "$root/tests/integration/compare_operator_input.py" device "$tmp/device-linux.csv" "$tmp/device-wine.csv" \
    --first-sequence "$first" --position-tolerance-m 0.05 --orientation-tolerance-rad 0.3 --min-travel-m 0.2 \
    --max-hand-speed-m-s "$(param max_hand_speed_m_s)" --max-turn-rate-rad-s "$(param max_turn_rate_rad_s)" \
    --max-step-s "$(param max_step_s)" ||
    fail "the Windows vpsc-input-device's samples differ from the Linux one's"
else
  fail "$win/vpsc-input-device.exe was not built (the Windows build of vpsc-input-device, with SDL2)"
fi
echo "windows-wine: every check passed"
