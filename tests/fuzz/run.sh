#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each: first every kept regression input
# (tests/fuzz/regressions/TARGET/), then a bounded fuzzing run from seeds made of the project's own files.
#   tests/fuzz/run.sh [--build-dir DIR] [--seconds S] [--targets params,urdf,operator_packet,mcap,foxglove_protocol,console_input]
# Exit 0: nothing found; 1: a crash, a leak, a sanitizer report or a timeout (the input is saved as
# DIR/artifacts/TARGET-crash-*; copy it into tests/fuzz/regressions/TARGET/ once fixed); 77: no clang or
# libFuzzer here (skipped). Longer runs: --seconds 3600, or run build/fuzz/fuzz_TARGET by hand (libFuzzer's
# own flags, e.g. -jobs=2 -workers=2) on build/fuzz/corpus/TARGET, which keeps growing between runs.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build_dir="$root/build/fuzz" seconds=30 targets="params,urdf,operator_packet,mcap,foxglove_protocol,console_input"
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --targets) targets="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ ]] && [ "$seconds" -ge 1 ] || { echo "run.sh: --seconds: a whole number >= 1, got '$seconds'" >&2; exit 2; }
for t in ${targets//,/ }; do
  case "$t" in params|urdf|operator_packet|mcap|foxglove_protocol|console_input) ;;
    *) echo "run.sh: --targets: unknown '$t' (valid: params, urdf, operator_packet, mcap, foxglove_protocol, console_input)" >&2; exit 2 ;;
  esac
done
clang="$(command -v clang++ || true)"
if [ -z "$clang" ] || ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
    "$clang" -x c++ -fsanitize=fuzzer -o /dev/null - 2>/dev/null; then
  echo "run.sh: skipped: no clang++ with libFuzzer (Debian: clang libclang-rt-14-dev; launch-scripts/setup.sh installs them)"
  exit 77
fi

mkdir -p "$build_dir"
CXX="$clang" cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$build_dir/configure.log" 2>&1 ||
  { cat "$build_dir/configure.log" >&2; exit 1; }
cmake --build "$build_dir" --parallel "$(nproc)" > "$build_dir/build.log" 2>&1 || { tail -n 40 "$build_dir/build.log" >&2; exit 1; }

# Seeds from the project's own inputs; libFuzzer mutates from them.
seeds="$build_dir/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{params,urdf,operator_packet,mcap,foxglove_protocol,console_input} "$build_dir/artifacts"
prefixed() {  # prefixed BYTE FILE OUT: the params target's first byte picks the loader
  { printf "\\x$1"; cat "$2"; } > "$3"
}
for f in "$root"/params/scenes/*.yaml; do prefixed 00 "$f" "$seeds/params/scene-$(basename "$f")"; done
for f in "$root"/params/pairs/*.yaml; do prefixed 01 "$f" "$seeds/params/pair-$(basename "$f")"; done
# adc.yaml extends solver.yaml, which a seed in the seeds folder cannot find: its full form is the seed.
for f in "$root"/params/solver.yaml "$root"/tests/data/params/adc_before_extends.yaml; do
  prefixed 02 "$f" "$seeds/params/solver-$(basename "$f")"
done
prefixed 03 "$root/params/viewpoint.yaml" "$seeds/params/viewpoint.yaml"
cp "$root"/params/robots/*.urdf "$seeds/urdf/"
cp "$root"/tests/data/bags/small.mcap "$root"/tests/data/bags/corrupt/*.mcap "$seeds/mcap/"
VPSC_FUZZ_WRITE_SEEDS="$seeds/operator_packet" "$build_dir/fuzz_operator_packet" -runs=0 "$seeds/operator_packet" > /dev/null 2>&1
# A client's session: subscribing, asking for parameters, misbehaving (the target's own record format).
VPSC_FUZZ_WRITE_SEEDS="$seeds/foxglove_protocol" "$build_dir/fuzz_foxglove_protocol" -runs=0 \
  "$seeds/foxglove_protocol" > /dev/null 2>&1
# The console's clients: one driving, viewers, misbehaving ones, HTTP requests (the target's record format).
VPSC_FUZZ_WRITE_SEEDS="$seeds/console_input" "$build_dir/fuzz_console_input" -runs=0 \
  "$seeds/console_input" > /dev/null 2>&1

# Scratch files of the targets (their inputs as files) in the build folder, removed at the end.
export TMPDIR="$build_dir/tmp"
rm -rf "$TMPDIR"
mkdir -p "$TMPDIR"
trap 'rm -rf "$TMPDIR"' EXIT
# urdfdom (Debian's liburdfdom-model 3.0) leaks what it allocated when a parse fails part-way; that is not
# ours to fix, so its allocations alone are exempt from the leak check. Every other leak is a finding.
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"

status=0
for t in ${targets//,/ }; do
  bin="$build_dir/fuzz_$t"
  corpus="$build_dir/corpus/$t"
  mkdir -p "$corpus"
  regressions="$here/regressions/$t"
  if [ -d "$regressions" ] && [ -n "$(ls -A "$regressions" 2>/dev/null | grep -v '^README' || true)" ]; then
    if ! "$bin" -runs=1 $(ls -d "$regressions"/* | grep -v '/README') > "$build_dir/$t-regressions.log" 2>&1; then
      echo "fuzz_$t: a kept regression input fails again:" >&2
      tail -n 30 "$build_dir/$t-regressions.log" >&2
      status=1
      continue
    fi
  fi
  log="$build_dir/$t.log"
  if "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$build_dir/artifacts/$t-" "$corpus" "$seeds/$t" > "$log" 2>&1; then
    runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
    cov="$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | grep -o '[0-9]*' || echo '?')"
    echo "fuzz_$t: ${seconds} s, $runs inputs, coverage $cov edges, corpus $(ls "$corpus" | wc -l) files: nothing found"
  else
    echo "fuzz_$t: FOUND a problem (log: $log):" >&2
    grep -E "ERROR|SUMMARY|Test unit written|terminate|what\(\)" "$log" | head -n 12 >&2 || tail -n 30 "$log" >&2
    status=1
  fi
done
exit $status
