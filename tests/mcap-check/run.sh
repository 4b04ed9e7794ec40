#!/usr/bin/env bash
# Runs check.mjs with the npm packages launch-scripts/test.sh installed (npm ci); exit 77 (ctest: skipped)
# with the reason when node or the packages are missing.
#   run.sh FILE.mcap VPSC_BAG_BINARY [PROJECT_IDL]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
command -v node >/dev/null || { echo "mcap-check: skipped: node is not installed"; exit 77; }
[ -d "$here/node_modules/@mcap/core" ] || {
  echo "mcap-check: skipped: run 'npm ci' in $here (launch-scripts/test.sh does)"; exit 77; }
exec node "$here/check.mjs" "$@"
