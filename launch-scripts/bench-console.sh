#!/usr/bin/env bash
# The operator console's figures (a benchmark: it prints, docs/results/console.md keeps them):
#   bench-console.sh [--build DIR] [--duration S] [--domain N] [--port P] [--sizes WxH,WxH]
# For each camera size (default 640x360,1280x720: vpsc-camera-sim's image_size) starts the box graph with the
# rendered camera and vpsc-console on https://127.0.0.1:PORT (tests/integration/console_graph.sh, a TLS
# certificate made in a temp dir), and runs tests/console-check/bench.mjs: one page in Debian's Chromium
# (headless) holds control and drives the arm with the keyboard for S seconds (default 20). Prints browser
# input -> safe joint command latency (median/p99, from the recorded stamps, and the console's own status
# figure), camera capture -> frame displayed in the page (median/p99), the bytes per second the page received
# and the frames it showed. Needs node, the npm packages of tests/console-check (npm ci there) and
# /usr/bin/chromium. Domain default 176, port 18878.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build" duration=20 domain=176 port=18878 sizes="640x360,1280x720"
usage() { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "bench-console.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --sizes) sizes="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[[ "$duration" =~ ^[0-9]+$ ]] && [ "$duration" -ge 5 ] && [ "$duration" -le 600 ] || die "--duration: expected whole seconds 5-600, got '$duration'"
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || die "--domain: expected a DDS domain 0-232, got '$domain'"
[[ "$port" =~ ^[0-9]+$ ]] && [ "$port" -ge 1 ] && [ "$port" -le 65535 ] || die "--port: expected 1-65535, got '$port'"
bin="$(cd "$build" 2>/dev/null && pwd)/components" || die "--build: no such directory '$build'"
check="$root/tests/console-check/run.sh"
"$check" --available || die "the console checks cannot run (above: what is missing)"

echo "bench-console: $(date -u +%Y-%m-%dT%H:%M:%SZ), commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)," \
  "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(uname -r)"
IFS=',' read -r -a size_list <<< "$sizes"
for size in "${size_list[@]}"; do
  [[ "$size" =~ ^([0-9]+)x([0-9]+)$ ]] || die "--sizes: expected WxH, got '$size'"
  width="${BASH_REMATCH[1]}" height="${BASH_REMATCH[2]}"
  (
    name="bench-console $size"
    tmp="$(mktemp -d)"
    # The shipped params with the camera's size changed (their relative paths still resolve: a copy of params/).
    cp -r "$root/params" "$tmp/params"
    sed -i -e "s|^image_size:.*|image_size: [$width, $height]|" "$tmp/params/nodes/camera-sim.yaml"
    graph_params_dir="$tmp/params"
    source "$root/tests/integration/console_graph.sh"
    console_start_graph
    console_wait_ready
    "$check" bench.mjs --url "https://127.0.0.1:$port" --token "$token" --cert "$cert" --ca "$ca" \
      --bag "$bin/vpsc-bag" --out "$tmp/bench" --duration "$duration" --label "$size" || { console_report_failure; exit 1; }
  )
done
