#!/usr/bin/env bash
# Starts, stops and reports a set of vpsc components (each its own process, one log and pid file per
# component in a run folder). demo.sh uses it; so do the multi-host scripts.
#   graph.sh start  --run-dir DIR [--components LIST] [--pair FILE] [--scene FILE] [--params-dir DIR]
#                   [--domain N] [--dds-config FILE] [--visibility ray_cast|marker] [--security DIR]
#   graph.sh stop   --run-dir DIR      (SIGTERM, then SIGKILL after 5 s)
#   graph.sh status --run-dir DIR      (exit 0 if every component started there still runs)
# LIST: comma-separated of robot-sim, safety-gate, solver, arbiter, visibility, input-mapper, operator-sim,
# monitor, input-bridge, camera-sim (which writes the operator's view to DIR/operator-view.mp4 and a PNG
# every 5 s to DIR/views/), foxglove-bridge (the live view for Foxglove: ws://127.0.0.1:8765 unless its
# params file says otherwise; read-only), console (the operator console in a browser over HTTPS: needs its
# certificate and key from $VPSC_CONSOLE_TLS_CERT / $VPSC_CONSOLE_TLS_KEY, made by security.sh tls; also
# $VPSC_CONSOLE_ADDRESS, $VPSC_CONSOLE_PORT, $VPSC_CONSOLE_TOKEN_FILE when set; it prints its URL with the
# token into DIR/console.log: "vpsc-console: open https://...")
# (default: robot-sim,safety-gate,solver,arbiter,visibility,input-mapper; robot-sim follows the gate). Each runs build/components/vpsc-NAME with
# --params PARAMS_DIR/nodes/NAME.yaml (operator-sim: --params the scenario file, see --scenario).
# The domain defaults to $VPSC_DOMAIN_ID or 0; the DDS config to params/dds/loopback.xml. --visibility
# marker runs vpsc-visibility's ArUco backend on vpsc/camera/image (with camera-sim or a real camera).
# --security DIR (made by security.sh create) runs each component with DDS Security as its own identity
# (DIR/config/vpsc-NAME.xml after the network config).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
bin_dir="${VPSC_BIN_DIR:-$root/build/components}"
valid="robot-sim safety-gate solver arbiter visibility input-mapper operator-sim monitor input-bridge camera-sim foxglove-bridge console"

usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "graph.sh: $*" >&2; exit 2; }
source "$here/dds-domain.sh"

[ $# -ge 1 ] || { usage >&2; exit 2; }
cmd="$1"; shift
run_dir="" components="robot-sim,safety-gate,solver,arbiter,visibility,input-mapper" pair="" scene=""
params_dir="$root/params" domain="${VPSC_DOMAIN_ID:-0}" dds_config="$root/params/dds/loopback.xml" scenario=""
visibility_backend="" security_dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --run-dir) run_dir="$2"; shift 2 ;;
    --components) components="$2"; shift 2 ;;
    --pair) pair="$2"; shift 2 ;;
    --scene) scene="$2"; shift 2 ;;
    --params-dir) params_dir="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --dds-config) dds_config="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --visibility) visibility_backend="$2"; shift 2 ;;
    --security) security_dir="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[ -n "$run_dir" ] || die "--run-dir DIR is required"
case "$cmd" in start|stop|status) ;; *) die "unknown command '$cmd' (valid: start, stop, status)" ;; esac
case "$visibility_backend" in ""|ray_cast|marker) ;; *) die "--visibility: expected ray_cast or marker, got '$visibility_backend'" ;; esac

alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

if [ "$cmd" = start ]; then
  check_domain --domain "$domain" "$security_dir"
  [ -f "$dds_config" ] || die "--dds-config: no such file '$dds_config'"
  for f in "$pair" "$scene" "$scenario"; do [ -z "$f" ] || [ -f "$f" ] || die "no such file '$f'"; done
  IFS=',' read -r -a list <<< "$components"
  for c in "${list[@]}"; do
    [[ " $valid " == *" $c "* ]] || die "--components: unknown component '$c' (valid: ${valid// /, })"
    [ -x "$bin_dir/vpsc-$c" ] || die "no executable $bin_dir/vpsc-$c (build first: launch-scripts/setup.sh)"
    if [ -n "$security_dir" ] && [ ! -f "$security_dir/config/vpsc-$c.xml" ]; then
      die "--security: no identity for vpsc-$c in '$security_dir' (expected config/vpsc-$c.xml: launch-scripts/security.sh create --dir DIR, or a host's part of it: security.sh bundle --identities ...,vpsc-$c)"
    fi
  done
  [ -z "$security_dir" ] || { security_dir="$(cd "$security_dir" && pwd)"; export VPSC_SECURITY_DIR="$security_dir"; }
  mkdir -p "$run_dir"
  export VPSC_DOMAIN_ID="$domain" CYCLONEDDS_URI="file://$(cd "$(dirname "$dds_config")" && pwd)/$(basename "$dds_config")"
  printf 'VPSC_DOMAIN_ID=%s\nCYCLONEDDS_URI=%s\n' "$VPSC_DOMAIN_ID" "$CYCLONEDDS_URI" > "$run_dir/graph.env"
  started=()
  for c in "${list[@]}"; do
    if alive "$run_dir/$c.pid"; then die "$c already runs in $run_dir (pid $(cat "$run_dir/$c.pid"))"; fi
    args=(--params "$params_dir/nodes/$c.yaml")
    if [ "$c" = operator-sim ]; then args=(--params "${scenario:-$params_dir/scenarios/box_demo.yaml}"); fi
    if [ "$c" = visibility ] && [ -n "$visibility_backend" ]; then
      # The shipped params with the backend chosen here; its relative paths made absolute.
      nodes="$(cd "$params_dir/nodes" && pwd)"
      sed -e "s|^backend:.*|backend: $visibility_backend|" -e "s|^pair: \.\./|pair: $nodes/../|" \
          -e "s|^scene: \.\./|scene: $nodes/../|" "$params_dir/nodes/visibility.yaml" > "$run_dir/visibility.yaml"
      args=(--params "$run_dir/visibility.yaml")
    fi
    if [ "$c" = camera-sim ]; then
      mkdir -p "$run_dir/views"
      args+=(--video "$run_dir/operator-view.mp4" --snapshots "$run_dir/views")
    fi
    if [ "$c" = console ]; then
      [ -n "${VPSC_CONSOLE_TLS_CERT:-}" ] && [ -n "${VPSC_CONSOLE_TLS_KEY:-}" ] ||
        die "console: set VPSC_CONSOLE_TLS_CERT and VPSC_CONSOLE_TLS_KEY (made by: launch-scripts/security.sh tls --dir DIR --hosts 127.0.0.1,localhost; DIR/tls/console.pem, DIR/tls/console.key.pem)"
      args+=(--tls-cert "$VPSC_CONSOLE_TLS_CERT" --tls-key "$VPSC_CONSOLE_TLS_KEY")
      [ -z "${VPSC_CONSOLE_ADDRESS:-}" ] || args+=(--address "$VPSC_CONSOLE_ADDRESS")
      [ -z "${VPSC_CONSOLE_PORT:-}" ] || args+=(--port "$VPSC_CONSOLE_PORT")
      [ -z "${VPSC_CONSOLE_TOKEN_FILE:-}" ] || args+=(--token-file "$VPSC_CONSOLE_TOKEN_FILE")
    fi
    case "$c" in robot-sim|safety-gate|solver|arbiter|visibility|input-mapper|monitor|camera-sim|foxglove-bridge|console) [ -z "$pair" ] || args+=(--pair "$pair") ;; esac
    case "$c" in robot-sim|safety-gate|solver|arbiter|visibility|monitor|camera-sim|foxglove-bridge) [ -z "$scene" ] || args+=(--scene "$scene") ;; esac
    echo "$bin_dir/vpsc-$c ${args[*]}" > "$run_dir/$c.cmd"
    uri="$CYCLONEDDS_URI"
    [ -z "$security_dir" ] || uri="$CYCLONEDDS_URI,file://$security_dir/config/vpsc-$c.xml"
    CYCLONEDDS_URI="$uri" "$bin_dir/vpsc-$c" "${args[@]}" > "$run_dir/$c.log" 2>&1 < /dev/null &
    echo $! > "$run_dir/$c.pid.tmp" && mv "$run_dir/$c.pid.tmp" "$run_dir/$c.pid"  # never seen half-written
    started+=("$c")
  done
  # A component that cannot start (bad params, no DDS) exits at once: report it and stop the rest.
  sleep 0.5
  for c in "${started[@]}"; do
    if ! alive "$run_dir/$c.pid"; then
      rc=0; wait "$(cat "$run_dir/$c.pid")" || rc=$?
      echo "graph.sh: vpsc-$c exited at start with status $rc:" >&2
      tail -n 5 "$run_dir/$c.log" >&2
      "$0" stop --run-dir "$run_dir" >/dev/null
      exit 1
    fi
  done
  echo "graph.sh: started ${started[*]} on DDS domain $domain (logs in $run_dir)"
  exit 0
fi

shopt -s nullglob
pids=("$run_dir"/*.pid)
if [ "$cmd" = status ]; then
  rc=0
  for f in "${pids[@]}"; do
    c="$(basename "$f" .pid)"
    if alive "$f"; then echo "$c: running (pid $(cat "$f"))"; else echo "$c: not running (log: $run_dir/$c.log)"; rc=1; fi
  done
  [ ${#pids[@]} -gt 0 ] || { echo "graph.sh: nothing was started in $run_dir"; rc=1; }
  exit $rc
fi

# stop: SIGTERM (the components shut down cleanly on it; SIGINT may be ignored in background jobs), then
# SIGKILL for whatever still runs after 5 s.
for f in "${pids[@]}"; do alive "$f" && kill -TERM "$(cat "$f")" 2>/dev/null || true; done
for _ in $(seq 50); do
  any=0
  for f in "${pids[@]}"; do alive "$f" && any=1; done
  [ $any = 0 ] && break
  sleep 0.1
done
for f in "${pids[@]}"; do
  if alive "$f"; then echo "graph.sh: $(basename "$f" .pid) did not stop on SIGTERM: killed" >&2; kill -KILL "$(cat "$f")" 2>/dev/null || true; fi
  rm -f "$f"
done
echo "graph.sh: stopped ${#pids[@]} components in $run_dir"
