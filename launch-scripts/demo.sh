#!/usr/bin/env bash
# The README's main-job command. Sets up and builds if needed, then runs the dual-arm solver benchmark on the
# default robot pairs and prints its table (until the DDS component graph lands, this is the main job).
#   launch-scripts/demo.sh [vpsc-bench-solver options, e.g. --pair params/pairs/jaco7_pair.yaml --out run.csv]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bench="$here/../build/solver/vpsc-bench-solver"
if [ ! -x "$bench" ] || [ -n "$(find "$here/../solver" "$here/../params" "$here/../CMakeLists.txt" -newer "$bench" -print -quit)" ]; then
  "$here/setup.sh"
fi
exec "$bench" "$@"
