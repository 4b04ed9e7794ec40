#!/usr/bin/env bash
# Runs schemas_check.mjs with the npm packages launch-scripts/test.sh installed (npm ci); exit 77 (ctest:
# skipped) with the reason when node or the packages are missing.
#   schemas_check.sh FOXGLOVE_SCHEMAS_IDL
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
command -v node >/dev/null || { echo "schemas-check: skipped: node is not installed"; exit 77; }
for package in @foxglove/omgidl-parser @foxglove/omgidl-serialization @foxglove/schemas; do
  [ -d "$here/node_modules/$package" ] || {
    echo "schemas-check: skipped: $package is missing: run 'npm ci' in $here (launch-scripts/test.sh does)"
    exit 77; }
done
exec node "$here/schemas_check.mjs" "$@"
