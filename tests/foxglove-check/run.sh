#!/usr/bin/env bash
# Runs one of the Foxglove checks of this folder with the npm packages launch-scripts/test.sh installed
# (npm ci); exit 77 (ctest: skipped) with the reason when node or the packages are missing.
#   run.sh CHECK.mjs ARGS...     (live_check.mjs, slow_client_check.mjs, recording_check.mjs; see each file)
#   run.sh --available           exit 0 when the checks can run, 77 with the reason when not (the
#                                integration scripts ask before they start a graph)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
command -v node >/dev/null || { echo "foxglove-check: skipped: node is not installed"; exit 77; }
for p in ws @foxglove/ws-protocol @foxglove/omgidl-parser @foxglove/omgidl-serialization @mcap/core jpeg-js yaml; do
  [ -d "$here/node_modules/$p" ] || {
    echo "foxglove-check: skipped: npm package $p missing: run 'npm ci' in $here (launch-scripts/test.sh does)"; exit 77; }
done
[ $# -ge 1 ] || { echo "usage: run.sh CHECK.mjs ARGS... | run.sh --available" >&2; exit 2; }
[ "$1" != --available ] || exit 0
check="$1"; shift
case "$check" in */*|"") ;; *) check="$here/$check" ;; esac
[ -f "$check" ] || { echo "foxglove-check: no such check '$check'" >&2; exit 2; }
exec node "$check" "$@"
