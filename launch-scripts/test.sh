#!/usr/bin/env bash
# The README's test command: sets up and builds (launch-scripts/setup.sh), then runs every test with ctest, then
# lists the tests that were skipped with their reasons -- and fails when one was skipped that should have run.
#   launch-scripts/test.sh [extra ctest arguments, e.g. -R Solver]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
for a in "$@"; do
  case "$a" in
    --output-junit|--output-junit=*)  # ctest keeps only the last one: the skip check would read nothing
      echo "test.sh: --output-junit is test.sh's own (build/Testing/vpsc-ctest-junit.xml); copy that file instead" >&2
      exit 2 ;;
  esac
done
"$here/setup.sh"
# Test-side tool: the reference MCAP reader (npm registry, pinned by its package-lock.json) for the recording
# check. setup.sh installs npm; when the registry cannot be reached the test is skipped, which fails the run.
(cd "$here/../tests/mcap-check" && npm ci --no-audit --no-fund --loglevel=error) ||
  echo "test.sh: npm ci failed: the MCAP reference-reader test will be skipped" >&2
(cd "$here/../tests/foxglove-check" && npm ci --no-audit --no-fund --loglevel=error) ||
  echo "test.sh: npm ci failed: the Foxglove checks (tests/foxglove-check) will be skipped" >&2
(cd "$here/../tests/console-check" && npm ci --no-audit --no-fund --loglevel=error) ||
  echo "test.sh: npm ci failed: the console's browser tests (tests/console-check) will be skipped" >&2
cd "$here/../build"
junit="Testing/vpsc-ctest-junit.xml"
mkdir -p Testing
rm -f "$junit"
status=0
ctest --output-on-failure --parallel "$(nproc)" --timeout 600 --output-junit "$junit" "$@" || status=$?
# The skips a machine set up by setup.sh may show are in tests/allowed-skips.txt (where the machine forbids a test).
if [ -f "$junit" ]; then  # (not written when the arguments ran no test, e.g. -N)
  python3 "$here/../tests/tools/ctest_skips.py" "$junit" --allow-file "$here/../tests/allowed-skips.txt" ||
    status=$((status ? status : 1))
fi
exit "$status"
