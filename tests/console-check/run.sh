#!/usr/bin/env bash
# Runs one of the console checks of this folder with the npm packages launch-scripts/test.sh installed
# (npm ci: playwright-core, ws) and Debian's Chromium; exit 77 (ctest: skipped) with the reason when node,
# the packages or /usr/bin/chromium are missing (launch-scripts/setup.sh installs chromium).
#   run.sh CHECK.mjs ARGS...     (page_check.mjs, devices_check.mjs, gate_check.mjs, hostile_check.mjs,
#                                bench.mjs; see each file)
#   run.sh --available           exit 0 when the checks can run, 77 with the reason when not (the
#                                integration scripts ask before they start a graph)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
command -v node >/dev/null || { echo "console-check: skipped: node is not installed"; exit 77; }
for p in playwright-core ws; do
  [ -d "$here/node_modules/$p" ] || {
    echo "console-check: skipped: npm package $p missing: run 'npm ci' in $here (launch-scripts/test.sh does)"; exit 77; }
done
[ -x /usr/bin/chromium ] || {
  echo "console-check: skipped: /usr/bin/chromium is not installed (Debian package chromium; launch-scripts/setup.sh installs it)"; exit 77; }
[ $# -ge 1 ] || { echo "usage: run.sh CHECK.mjs ARGS... | run.sh --available" >&2; exit 2; }
[ "$1" != --available ] || exit 0
check="$1"; shift
case "$check" in */*|"") ;; *) check="$here/$check" ;; esac
[ -f "$check" ] || { echo "console-check: no such check '$check'" >&2; exit 2; }
exec node "$check" "$@"
