#!/usr/bin/env bash
# Replays a recorded session into one component started with --lockstep and compares its outputs with the
# recorded ones (a ctest; tests/CMakeLists.txt).
#   lockstep_replay.sh --build DIR --component vpsc-solver|vpsc-arbiter --fixture FILE --topic T --match F
#                      --domain N [--tolerance X] [--ignore P1,P2] [--weight NAME=VALUE] [--expect same|different]
# --weight changes one objective's weight in a copy of params/solver.yaml given to the component; with
# --expect different the test passes only if the replay ran (outputs matched by F) and the outputs differ.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tolerance=1e-9 weight="" expect=same ignore=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2" ;; --component) component="$2" ;; --fixture) fixture="$2" ;; --topic) topic="$2" ;;
    --match) match="$2" ;; --domain) domain="$2" ;; --tolerance) tolerance="$2" ;; --weight) weight="$2" ;;
    --expect) expect="$2" ;; --ignore) ignore="$2" ;;
    *) echo "lockstep_replay.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift 2
done
bin="$build/components"
tmp="$(mktemp -d)"
pids=()
# SIGTERM, then SIGKILL after 10 s (said, so a hang shows in the log instead of a test timeout).
stop_pid() {
  kill -TERM "$1" 2>/dev/null || return 0
  for _ in $(seq 100); do kill -0 "$1" 2>/dev/null || { wait "$1" 2>/dev/null || true; return 0; }; sleep 0.1; done
  echo "lockstep_replay.sh: pid $1 ($2) ignored SIGTERM for 10 s: killed" >&2
  kill -KILL "$1" 2>/dev/null || true
  wait "$1" 2>/dev/null || true
}
cleanup() { for p in "${pids[@]}"; do stop_pid "$p" component; done; rm -rf "$tmp"; }
trap cleanup EXIT
export CYCLONEDDS_URI="file://$root/params/dds/loopback.xml" VPSC_DOMAIN_ID="$domain"

name="${component#vpsc-}"
params="$tmp/$name.yaml"
sed "s|\.\./|$root/params/|g" "$root/params/nodes/$name.yaml" > "$params"
if [ -n "$weight" ]; then
  objective="${weight%%=*}" value="${weight#*=}"
  sed -E "s|^(  $objective: +\{weight: )[0-9.eE+-]+|\1$value|" "$root/params/solver.yaml" > "$tmp/objectives.yaml"
  cmp -s "$root/params/solver.yaml" "$tmp/objectives.yaml" && { echo "no objective '$objective' in params/solver.yaml" >&2; exit 2; }
  sed -i "s|^solver: .*|solver: $tmp/objectives.yaml|" "$params"
fi

"$bin/$component" --params "$params" --lockstep 2> "$tmp/component.log" & pids+=($!)
"$bin/vpsc-bag" record -o "$tmp/replay.mcap" --quiet --topics "$topic,vpsc/steps" 2> "$tmp/record.log" &
recorder=$!
pids+=("$recorder")  # stopped by cleanup too if play fails (set -e): no recorder left running
if ! timeout 60 "$bin/vpsc-bag" play "$fixture" --lockstep "$component" 2>&1 | tee "$tmp/play.log"; then
  echo "--- the replay failed; $component log:" && tail -20 "$tmp/component.log"
  exit 1
fi
sleep 0.3  # the last outputs reach the recorder
stop_pid "$recorder" recorder
set +e
"$bin/vpsc-bag" compare "$fixture" "$tmp/replay.mcap" --topic "$topic" --match "$match" --tolerance "$tolerance" \
  ${ignore:+--ignore "$ignore"} > "$tmp/compare.txt" 2>&1
rc=$?
set -e
cat "$tmp/compare.txt"
if [ "$expect" = same ]; then
  [ $rc -eq 0 ] && echo "lockstep replay reproduces $topic" && exit 0
  echo "--- $component log" && tail -20 "$tmp/component.log"
  exit 1
fi
# different: the replay must have run (samples matched) and produced other values.
grep -qE " [1-9][0-9]* matched by" "$tmp/compare.txt" || { echo "the replay produced no matching samples"; exit 1; }
grep -qE "^  [1-9][0-9]* matched samples differ" "$tmp/compare.txt" || { echo "the changed weight did not change $topic"; exit 1; }
echo "changing $weight changes $topic: the replay test can fail"
