#!/usr/bin/env bash
# The README's test command: sets up and builds (launch-scripts/setup.sh), then runs every test with ctest.
#   launch-scripts/test.sh [extra ctest arguments, e.g. -R Solver]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/setup.sh"
# Test-side tool: the reference MCAP reader (npm registry) for the recording check; skipped without npm.
if command -v npm >/dev/null; then
  (cd "$here/../tests/mcap-check" && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "test.sh: npm ci failed: the MCAP reference-reader test will be skipped" >&2
else
  echo "test.sh: npm not found: the MCAP reference-reader test will be skipped" >&2
fi
cd "$here/../build"
ctest --output-on-failure --parallel "$(nproc)" --timeout 600 "$@"
