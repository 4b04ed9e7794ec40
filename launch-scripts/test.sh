#!/usr/bin/env bash
# The README's test command: sets up and builds (launch-scripts/setup.sh), then runs every test with ctest.
#   launch-scripts/test.sh [extra ctest arguments, e.g. -R Solver]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/setup.sh"
cd "$here/../build"
ctest --output-on-failure --parallel "$(nproc)" --timeout 600 "$@"
