#!/usr/bin/env bash
# The README's main-job command. Sets up and builds if needed, starts the whole graph in simulation on a
# private DDS domain with a loopback-only Cyclone config, plays a scripted operator (~30 s: the tool lifted
# out of the box scene, moved along the rim and back in past the wall, a camera nudge, an exploration
# excursion and its return), shows a live status line, prints a summary, keeps the logs, a recording of
# every topic (session.mcap, MCAP) and the operator's view (operator-view.mp4, the simulated camera with a
# status overlay, and a PNG every 5 s in views/) in a run folder and stops every process it started -- also
# on Ctrl-C. Exits 1 if a component died or the safety gate latched (the arms were frozen), 0 otherwise.
#   launch-scripts/demo.sh [--scene NAME|FILE] [--pair NAME|FILE] [--scenario FILE] [--without LIST]
#                          [--visibility ray_cast|marker] [--run-dir DIR] [--domain N] [--no-build]
#                          [--no-record] [--foxglove [[ADDRESS:]PORT]] [--console [[ADDRESS:]PORT]]
#   --scene       box (default), refrigerator, light_bulb, tabletop_occluder, or a scene file
#   --pair        ur5_sawyer (default), jaco7_pair, or a pair file
#   --scenario    operator scenario (default params/scenarios/box_demo.yaml)
#   --without     components not to start because real ones (or your own) provide their topics, e.g.
#                 robot-sim (real arm drivers), operator-sim (the input PC) or camera-sim (a real camera,
#                 vpsc-camera-capture); without operator-sim the demo runs until Ctrl-C
#   --visibility  ray_cast (default: geometry) or marker (ArUco detection on the camera images)
#   --run-dir     logs and summary (default runs/demo-YYYYmmdd-HHMMSS)
#   --domain      DDS domain id (default: a private one, 100 + pid % 100)
#   --no-record   do not record the session (default: vpsc-bag record into RUN_DIR/session.mcap)
#   --foxglove    also serve the live view to Foxglove / Lichtblick: starts vpsc-foxglove-bridge with the
#                 demo's pair and scene on ADDRESS:PORT (default 127.0.0.1:8765; PORT alone keeps 127.0.0.1;
#                 0.0.0.0 serves the LAN -- docs/foxglove.md), prints the URL to open and stops it with the
#                 rest; the recording then also holds the derived Foxglove channels (vpsc-bag record --foxglove)
#   --console     the operator console in a browser instead of the scripted operator: you drive the arms
#                 from the page (keyboard and mouse, a gamepad or a VR controller) until Ctrl-C. Serves
#                 https://ADDRESS:PORT (default 127.0.0.1:8443; 0.0.0.0 serves the LAN, e.g. the Windows input
#                 PC) with a certificate from a CA of its own in ~/.config/vpsc/console-tls (made once, for
#                 local names only; trust its tls/ca.pem in the browser: docs/operator.md); prints the URL
#                 with the token. ADDRESS: dotted IPv4, each number 0-255
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
scene="box" pair="ur5_sawyer" scenario="$root/params/scenarios/box_demo.yaml" without="" build=1 record=1
visibility=ray_cast foxglove="" foxglove_recorded=0 console=""
run_dir="$root/runs/demo-$(date +%Y%m%d-%H%M%S)" domain=$((100 + $$ % 100))
die() { echo "demo.sh: $*" >&2; exit 2; }
source "$here/dds-domain.sh"
while [ $# -gt 0 ]; do
  case "$1" in
    --scene) scene="$2"; shift 2 ;;
    --pair) pair="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --without) without="$2"; shift 2 ;;
    --visibility) visibility="$2"; shift 2 ;;
    --run-dir) run_dir="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    --no-record) record=0; shift ;;
    --foxglove)  # its value is optional: the default address when the next word is another option or none
      if [ $# -ge 2 ] && [[ "$2" != -* ]]; then foxglove="$2"; shift 2; else foxglove="127.0.0.1:8765"; shift; fi ;;
    --console)  # its value is optional, as --foxglove's
      if [ $# -ge 2 ] && [[ "$2" != -* ]]; then console="$2"; shift 2; else console="127.0.0.1:8443"; shift; fi ;;
    -h|--help) sed -n '2,30p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
check_domain --domain "$domain"
resolve() {  # NAME or FILE -> file: $1 kind dir, $2 value
  if [ -f "$2" ]; then echo "$(cd "$(dirname "$2")" && pwd)/$(basename "$2")";
  elif [ -f "$root/params/$1/$2.yaml" ]; then echo "$root/params/$1/$2.yaml";
  else die "--${1%s}: no file or shipped name '$2' (shipped: $(cd "$root/params/$1" && ls *.yaml | sed 's/\.yaml$//' | tr '\n' ' '))"; fi
}
scene_file="$(resolve scenes "$scene")"
pair_file="$(resolve pairs "$pair")"
case "$visibility" in ray_cast|marker) ;; *) die "--visibility: expected ray_cast or marker, got '$visibility'" ;; esac
[ -f "$scenario" ] || die "--scenario: no such file '$scenario'"
foxglove_address="" foxglove_port=""
if [ -n "$foxglove" ]; then
  # [ADDRESS:]PORT; the bridge itself checks the address (and says so when the port is in use).
  if [[ "$foxglove" == *:* ]]; then foxglove_address="${foxglove%:*}" foxglove_port="${foxglove##*:}";
  else foxglove_address="127.0.0.1" foxglove_port="$foxglove"; fi
  if ! [[ "$foxglove_port" =~ ^[0-9]{1,5}$ ]] || [ "$((10#$foxglove_port))" -lt 1 ] || [ "$((10#$foxglove_port))" -gt 65535 ]; then
    die "--foxglove: expected [ADDRESS:]PORT with PORT in [1, 65535] (e.g. 8765 or 0.0.0.0:8765), got '$foxglove'"
  fi
  [ -n "$foxglove_address" ] || die "--foxglove: empty ADDRESS in '$foxglove' (e.g. 127.0.0.1:8765 or 0.0.0.0:8765)"
  foxglove_port=$((10#$foxglove_port))
fi

if [ -n "$console" ]; then
  source "$here/console-tls.sh"
  console_parse --console "$console"
  command -v openssl > /dev/null || die "--console: openssl is not installed (launch-scripts/setup.sh installs it)"
  # The person at the page is the operator: no scripted one beside them.
  without="${without:+$without,}operator-sim"
fi

components=()
for c in robot-sim safety-gate solver arbiter visibility input-mapper camera-sim operator-sim; do
  [[ ",$without," == *",$c,"* ]] || components+=("$c")
done
for c in ${without//,/ }; do
  case "$c" in robot-sim|safety-gate|solver|arbiter|visibility|input-mapper|camera-sim|operator-sim) ;; *) die "--without: unknown component '$c'" ;; esac
done

if [ $build = 1 ]; then
  stamp="$root/build/components/vpsc-monitor"
  if [ ! -x "$stamp" ] || [ -n "$(find "$root/components" "$root/solver" "$root/idl" "$root/CMakeLists.txt" -newer "$stamp" -print -quit)" ]; then
    "$here/setup.sh"
  fi
fi

mkdir -p "$run_dir"
graph() { "$here/graph.sh" "$@" --run-dir "$run_dir"; }
recorder=""
stop_recorder() {  # last, so the recording holds the graph's whole run; SIGTERM lets it write its summary
  [ -n "$recorder" ] || return 0
  kill -TERM "$recorder" 2>/dev/null || true
  wait "$recorder" 2>/dev/null || true
  recorder=""
}
cleanup() { trap - EXIT INT TERM; graph stop > /dev/null || true; stop_recorder; }
trap cleanup EXIT
trap 'exit 130' INT TERM

# The recorder first: it subscribes to every topic of the graph before the components start. With
# --foxglove it also writes the derived Foxglove channels, so the recording opens like the live view.
if [ $record = 1 ]; then
  record_args=(--quiet -o "$run_dir/session.mcap")
  if [ -n "$foxglove" ]; then
    if "$root/build/components/vpsc-bag" record --help 2>&1 | grep -q -e '--foxglove'; then
      record_args+=(--foxglove --pair "$pair_file" --scene "$scene_file")
      foxglove_recorded=1
    else
      echo "demo.sh: this vpsc-bag has no record --foxglove: the recording holds the graph's topics only" >&2
    fi
  fi
  VPSC_DOMAIN_ID="$domain" CYCLONEDDS_URI="file://$root/params/dds/loopback.xml" \
    "$root/build/components/vpsc-bag" record "${record_args[@]}" > "$run_dir/bag.log" 2>&1 < /dev/null &
  recorder=$!
fi
# The Foxglove bridge next, before the graph: a port in use or a bad address fails the demo before it runs.
# Its pid file in the run folder makes it one of the graph's processes for `graph.sh status` and `stop`.
if [ -n "$foxglove" ]; then
  bridge="$root/build/components/vpsc-foxglove-bridge"
  [ -x "$bridge" ] || die "--foxglove: no executable $bridge (build first: launch-scripts/setup.sh)"
  VPSC_DOMAIN_ID="$domain" CYCLONEDDS_URI="file://$root/params/dds/loopback.xml" \
    "$bridge" --params "$root/params/nodes/foxglove-bridge.yaml" --pair "$pair_file" --scene "$scene_file" \
    --address "$foxglove_address" --port "$foxglove_port" > "$run_dir/foxglove-bridge.log" 2>&1 < /dev/null &
  bridge_pid=$!
  echo $bridge_pid > "$run_dir/foxglove-bridge.pid.tmp" && mv "$run_dir/foxglove-bridge.pid.tmp" "$run_dir/foxglove-bridge.pid"
  # Up when its port listens (ss, from iproute2); it exits at once on a bad flag or a port in use.
  for _ in $(seq 300); do
    kill -0 "$bridge_pid" 2>/dev/null || break
    [ -n "$(ss -Hltn "sport = :$foxglove_port" 2>/dev/null)" ] && break
    sleep 0.1
  done
  if ! kill -0 "$bridge_pid" 2>/dev/null; then
    rc=0; wait "$bridge_pid" || rc=$?
    rm -f "$run_dir/foxglove-bridge.pid"
    echo "demo.sh: vpsc-foxglove-bridge exited at start with status $rc:" >&2
    tail -n 5 "$run_dir/foxglove-bridge.log" >&2
    exit $(( rc == 2 ? 2 : 1 ))
  fi
  [ -n "$(ss -Hltn "sport = :$foxglove_port" 2>/dev/null)" ] ||
    echo "demo.sh: vpsc-foxglove-bridge runs but port $foxglove_port does not listen after 30 s (log: $run_dir/foxglove-bridge.log)" >&2
  url_host="$foxglove_address"
  case "$url_host" in 0.0.0.0) url_host=127.0.0.1 ;; esac
  ws="ws://$url_host:$foxglove_port"
  echo "demo.sh: Foxglove live view on $ws (layout: params/foxglove/vpsc.json; docs/foxglove.md)"
  echo "demo.sh:   Foxglove:   https://app.foxglove.dev/?ds=foxglove-websocket&ds.url=$ws"
  echo "demo.sh:   Lichtblick: Open connection > Foxglove WebSocket > $ws (a self-hosted web build: http://HOST:8080/?ds=foxglove-websocket&ds.url=$ws)"
  if [ "$foxglove_address" = 0.0.0.0 ]; then
    lan="$(hostname -I 2>/dev/null | awk '{print $1}')"
    [ -z "$lan" ] || echo "demo.sh:   from another machine: ws://$lan:$foxglove_port (open TCP $foxglove_port in the firewall: docs/foxglove.md)"
  fi
fi
# The console next, before the graph, for the same reason (and its port in use fails the demo before it
# runs): started by graph.sh, so `graph.sh status` and `stop` cover it.
if [ -n "$console" ]; then
  console_prepare
  graph start --components console --pair "$pair_file" --domain "$domain" > /dev/null
  console_page="$(console_url "$run_dir")"
  echo "demo.sh: operator console: $console_page"
  echo "demo.sh:   the browser trusts it once it trusts the console's CA $console_ca (local names only; docs/operator.md);"
  echo "demo.sh:   Take control, then hold Space and move with W/A/S/D/E/Q (help on the page)"
  if [ "$console_address" = 0.0.0.0 ]; then
    for lan in $(hostname -I 2>/dev/null); do
      # Only the private addresses: the console's certificate (its CA) covers no public one.
      [[ "$lan" =~ ^(10\.|192\.168\.|169\.254\.|172\.(1[6-9]|2[0-9]|3[01])\.) ]] || continue
      echo "demo.sh:   from another machine: https://$lan:$console_port/?token=${console_page##*token=} (open TCP $console_port in the firewall: docs/deployment.md)"
    done
  fi
fi
# Everything except the operator first, so that the operator's script starts on a running graph (it also
# waits for the input mapper itself).
graph_components=() ; operator=0
for c in "${components[@]}"; do if [ "$c" = operator-sim ]; then operator=1; else graph_components+=("$c"); fi; done
if [ ${#graph_components[@]} -gt 0 ]; then
  graph start --components "$(IFS=,; echo "${graph_components[*]}")" --pair "$pair_file" --scene "$scene_file" --domain "$domain" \
    --visibility "$visibility"
fi
monitor_args=(--params "$root/params/nodes/monitor.yaml" --pair "$pair_file" --scene "$scene_file" --summary "$run_dir/summary.yaml")
if [ $operator = 1 ]; then
  # A separate run folder entry for the operator: it ends by itself when its script is done. With the
  # simulated camera it starts once the view is there (the camera's renderer can take seconds to start on a
  # busy machine), so the operator's video holds the whole scenario.
  operator_args=()
  [[ " ${components[*]} " == *" camera-sim "* ]] && operator_args+=(--wait-for-camera)
  VPSC_DOMAIN_ID="$domain" CYCLONEDDS_URI="file://$root/params/dds/loopback.xml" \
    "$root/build/components/vpsc-operator-sim" --params "$scenario" "${operator_args[@]}" > "$run_dir/operator-sim.log" 2>&1 < /dev/null &
  operator_pid=$!
  echo $operator_pid > "$run_dir/operator-sim.pid.tmp" && mv "$run_dir/operator-sim.pid.tmp" "$run_dir/operator-sim.pid"
  monitor_args+=(--until-done vpsc-operator-sim --duration 600)
  echo "demo.sh: playing $(basename "$scenario") with $(basename "$pair_file" .yaml) in scene $(basename "$scene_file" .yaml); Ctrl-C stops"
else
  echo "demo.sh: graph running on DDS domain $domain without a scripted operator; Ctrl-C stops"
fi
# The monitor's summary to the terminal; its latency line says "no operator input" when nothing was driven
# (a console nobody took control of: the monitor would print "median nan ms" of 0 samples). Both filters
# outlive Ctrl-C (the monitor prints its summary on it); the summary's filter is waited for.
no_input='s/^\(  end-to-end latency  *\)median .*, 0 samples)$/\1no operator input (nothing was driven)/'
VPSC_DOMAIN_ID="$domain" CYCLONEDDS_URI="file://$root/params/dds/loopback.xml" \
  "$root/build/components/vpsc-monitor" "${monitor_args[@]}" 2> >(trap '' INT; exec tee "$run_dir/monitor.log" >&2) \
  > >(trap '' INT; exec sed -u -e "$no_input") || true
wait $! 2> /dev/null || true

# Report components that died during the run (the operator ends by design -- with 0: one that gave up,
# e.g. no camera image within its start timeout, failed the run, and the monitor ended on its error).
rm -f "$run_dir/operator-sim.pid"
status=0
if [ $operator = 1 ]; then
  operator_rc=0
  # It ends right after its 'done' or error (given 5 s); one still running is stopped with the graph.
  for _ in $(seq 50); do kill -0 "$operator_pid" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$operator_pid" 2>/dev/null || wait "$operator_pid" 2>/dev/null || operator_rc=$?
  if [ $operator_rc -ne 0 ]; then
    echo "demo.sh: the scripted operator failed (exit $operator_rc): $(tail -1 "$run_dir/operator-sim.log")" >&2
    status=1
  fi
fi
if ! graph status > "$run_dir/status.txt" 2>&1; then
  echo "demo.sh: components stopped during the run:" >&2
  grep "not running" "$run_dir/status.txt" >&2 || true
  status=1
fi
# A latched safety gate froze the arms: the run did not do what it shows, whatever its other figures say.
if [[ " ${components[*]} " == *" safety-gate "* ]] && [ -f "$run_dir/summary.yaml" ]; then
  if grep -q '^  ever_latched: true' "$run_dir/summary.yaml"; then
    echo "demo.sh: the safety gate LATCHED during the run and held the arms from then on:" \
      "$(sed -n 's/^  latched_reason: //p' "$run_dir/summary.yaml")" >&2
    status=1
  elif grep -q '^  seen: false' "$run_dir/summary.yaml"; then
    echo "demo.sh: the safety gate never reported its state (vpsc/safety_status)" >&2
    status=1
  fi
fi
graph stop > /dev/null || true
stop_recorder
if [ $record = 1 ]; then
  echo "demo.sh: recorded every topic into $run_dir/session.mcap (build/components/vpsc-bag info, play, export)"
fi
if [ $foxglove_recorded = 1 ]; then
  echo "demo.sh: open $run_dir/session.mcap in Foxglove or Lichtblick with the layout params/foxglove/vpsc.json"
fi
if [ -s "$run_dir/operator-view.mp4" ]; then
  echo "demo.sh: the operator's view is in $run_dir/operator-view.mp4 (snapshots in $run_dir/views/)"
fi
echo "demo.sh: logs and summary.yaml in $run_dir"
exit $status
