#!/usr/bin/env bash
# The input PC's side of the two-machine deployment
# (docs/deployment.md#two-machines-paramsddstwo-hostsxml-solver-hostsh-input-hostsh): starts vpsc-input-bridge
# with the two-host Cyclone config (it receives the controller packets on UDP port 7870 -- from the VR reader
# on this machine, or from vpsc-input-send -- and publishes them over DDS to the solver laptop), optionally
# plays a scripted operator or reads a SpaceMouse / gamepad into it, then waits until Ctrl-C / SIGTERM and
# stops everything (also, exit 1, when the operator's program fails: a bridge with nobody behind it is no use).
# (On Windows, run the same two programs by hand: docs/deployment.md#the-input-pc-on-windows.)
#   launch-scripts/input-host.sh --self ADDR --peer ADDR [--advertise ADDR] [--domain N] [--run-dir DIR]
#                                [--scenario FILE | --csv FILE | --device spacemouse|gamepad [--device-params FILE]
#                                 [--virtual-gamepad FILE]] [--until-done] [--security DIR]
#   --advertise ADDR  announce this address to the peer instead of --self (a NAT's, a relay's)
#   --scenario/--csv  play this scripted operator with vpsc-input-send into the local bridge
#   --device KIND     read a SpaceMouse (spacenavd; SPNAV_SOCKET picks its socket) or a gamepad with
#                     vpsc-input-device into the local bridge (docs/components/input-device.md)
#   --device-params FILE  its mapping (default params/input-devices/KIND.yaml); checked before anything starts
#   --virtual-gamepad FILE  --device gamepad: an SDL virtual pad played from this CSV instead of a real pad
#   --until-done      stop when the scripted operator has finished (default: wait for Ctrl-C; not with --device)
#   --security DIR    DDS Security: the bridge as identity vpsc-input-bridge
#     (docs/deployment.md#security-dds-security-for-the-two-machine-deployment-launch-scriptssecuritysh)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
self="" peer="" advertise="" domain="${VPSC_DOMAIN_ID:-0}" run_dir="$root/runs/input-host-$(date +%Y%m%d-%H%M%S)"
script=() until_done=0 security_dir="" device="" device_params="" virtual_gamepad=""
die() { echo "input-host.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --self) self="$2"; shift 2 ;; --peer) peer="$2"; shift 2 ;; --domain) domain="$2"; shift 2 ;;
    --advertise) advertise="$2"; shift 2 ;;
    --run-dir) run_dir="$2"; shift 2 ;;
    --scenario|--csv) [ -f "$2" ] || die "$1: no such file '$2'"; script=("$1" "$2"); shift 2 ;;
    --device)
      case "${2-}" in spacemouse|gamepad) device="$2" ;; *) die "--device: '${2-}' is not a device (valid: spacemouse, gamepad)" ;; esac
      shift 2 ;;
    --device-params) [ -f "${2-}" ] || die "--device-params: no such file '${2-}'"; device_params="$2"; shift 2 ;;
    --virtual-gamepad) [ -f "${2-}" ] || die "--virtual-gamepad: no such file '${2-}'"; virtual_gamepad="$2"; shift 2 ;;
    --until-done) until_done=1; shift ;;
    --security) [ -d "${2-}" ] || die "--security: no such folder '${2-}'"; security_dir="$2"; shift 2 ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
if [ -n "$device" ]; then
  [ ${#script[@]} -eq 0 ] || die "--device and ${script[0]} are two operators: give one"
  [ "$until_done" = 0 ] || die "--until-done goes with --scenario/--csv: a device has no end (Ctrl-C stops it)"
fi
[ -z "$device_params" ] || [ -n "$device" ] || die "--device-params goes with --device"
[ -z "$virtual_gamepad" ] || [ "$device" = gamepad ] || die "--virtual-gamepad goes with --device gamepad"
if [ -n "$device" ]; then
  # The device's params and script checked before anything starts: refused only once the bridge was up, it
  # would leave a bridge running with no operator.
  device_args=(--device "$device")
  [ -z "$device_params" ] || device_args+=(--params "$device_params")
  [ -z "$virtual_gamepad" ] || device_args+=(--virtual-gamepad "$virtual_gamepad")
  device_check=$("$root/build/components/vpsc-input-device" "${device_args[@]}" --to 127.0.0.1:9 --check 2>&1) ||
    die "the device's params or script are refused: $(printf '%s\n' "$device_check" | tail -1)"
fi
source "$here/two-hosts.sh"
check_addresses "$self" "$peer" "$advertise"
port=$(awk '/^port:/ {print $2}' "$root/params/nodes/input-bridge.yaml")
if [ ${#script[@]} -gt 0 ]; then
  sender=("$root/build/components/vpsc-input-send" --to "127.0.0.1:$port" "${script[@]}")
elif [ -n "$device" ]; then
  sender=("$root/build/components/vpsc-input-device" "${device_args[@]}" --to "127.0.0.1:$port")
  sender_name="input-device"  # its log: RUN_DIR/input-device.log
fi
security_args=()
[ -z "$security_dir" ] || security_args=(--security "$security_dir")
run_host "input-host" "input-bridge" 0 "${security_args[@]}"
