#!/usr/bin/env bash
# The solver laptop's side of the two-machine deployment
# (docs/deployment.md#two-machines-paramsddstwo-hostsxml-solver-hostsh-input-hostsh): starts robot-sim (or,
# with --without robot-sim, your arm drivers provide the joint topics and follow vpsc/safe_joint_commands),
# the safety gate, solver, arbiter, visibility and input-mapper with the two-host Cyclone config, then waits until Ctrl-C / SIGTERM (or until a component
# dies) and stops them all.
#   launch-scripts/solver-host.sh --self ADDR --peer ADDR [--advertise ADDR] [--domain N] [--run-dir DIR] [--pair FILE]
#                                 [--scene FILE] [--without LIST] [--with-bridge] [--record] [--security DIR]
#                                 [--console [[ADDRESS:]PORT]]
#   --self ADDR     this host's IPv4 address on the link to the input PC (the interface DDS uses)
#   --peer ADDR     the input PC's address
#   --advertise ADDR  announce this address to the peer instead of --self (a NAT's outside address; the
#                   impairment relay of bench-two-hosts.sh)
#   --domain N      DDS domain id, the same on both hosts (default $VPSC_DOMAIN_ID or 0)
#   --with-bridge   also run vpsc-input-bridge here (the input PC then sends its UDP packets to ADDR:7870
#                   instead of running the bridge itself)
#   --record        record every topic into RUN_DIR/session.mcap
#   --security DIR  DDS Security: each component as its own identity from DIR
#     (docs/deployment.md#security-dds-security-for-the-two-machine-deployment-launch-scriptssecuritysh)
#   --console [[ADDRESS:]PORT]  also run the operator console (vpsc-console, identity vpsc-console with
#                   --security) on https://ADDRESS:PORT (default 127.0.0.1:8443: a browser on this laptop;
#                   0.0.0.0 or --self's address: a browser on the input PC, which then needs nothing else);
#                   the certificate from a CA of its own in ~/.config/vpsc/console-tls; prints the URL
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
self="" peer="" advertise="" domain="${VPSC_DOMAIN_ID:-0}" run_dir="$root/runs/solver-host-$(date +%Y%m%d-%H%M%S)"
pair="" scene="" without="" bridge=0 record=0 security_dir="" console=""
die() { echo "solver-host.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --self) self="$2"; shift 2 ;; --peer) peer="$2"; shift 2 ;; --domain) domain="$2"; shift 2 ;;
    --advertise) advertise="$2"; shift 2 ;;
    --run-dir) run_dir="$2"; shift 2 ;; --pair) pair="$2"; shift 2 ;; --scene) scene="$2"; shift 2 ;;
    --without) without="$2"; shift 2 ;; --with-bridge) bridge=1; shift ;; --record) record=1; shift ;;
    --console)  # its value is optional: the default address when the next word is another option or none
      if [ $# -ge 2 ] && [[ "$2" != -* ]]; then console="$2"; shift 2; else console="127.0.0.1:8443"; shift; fi ;;
    --security) [ -d "${2-}" ] || die "--security: no such folder '${2-}'"; security_dir="$2"; shift 2 ;;
    -h|--help) sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
source "$here/two-hosts.sh"
check_addresses "$self" "$peer" "$advertise"
components=()
for c in robot-sim safety-gate solver arbiter visibility input-mapper; do
  [[ ",$without," == *",$c,"* ]] || components+=("$c")
done
[ $bridge = 0 ] || components+=(input-bridge)
if [ -n "$console" ]; then
  source "$here/console-tls.sh"
  console_parse --console "$console"
  console_prepare
  components+=(console)
  # run_host waits for the graph; the URL goes to the terminal once vpsc-console prints it.
  console_announce() {
    local page
    page="$(console_url "$run_dir")" || return 0
    echo "solver-host: operator console: $page"
    echo "solver-host:   the browser trusts it once it trusts the console's CA $console_ca (local names only; docs/operator.md)"
  }
  after_start=console_announce
fi
extra=()
[ -z "$pair" ] || extra+=(--pair "$pair")
[ -z "$scene" ] || extra+=(--scene "$scene")
[ -z "$security_dir" ] || extra+=(--security "$security_dir")
run_host "solver-host" "$(IFS=,; echo "${components[*]}")" "$record" "${extra[@]}"
