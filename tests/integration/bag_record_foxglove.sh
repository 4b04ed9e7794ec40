#!/usr/bin/env bash
# vpsc-bag record --foxglove on a live graph (a ctest; tests/integration/CMakeLists.txt):
#   bag_record_foxglove.sh BUILD_DIR DOMAIN
# A short graph (robot-sim, visibility, camera-sim: joint states, visibility reports, rendered images) is
# recorded with --foxglove until the recording -- read while it is written, as an interrupted recording --
# holds JPEG images, transforms and logs; then the recorder is stopped and the file must have:
# - the derived channels with their messages: transforms and the JPEG camera channel (each image a JPEG:
#   format "jpeg", data beginning with the JPEG start-of-image marker FF D8), its calibration, the scene
#   and /robot_description, logs from the components' status;
# - the latched messages (scene, frustum, calibration, /robot_description) first: no message has an earlier
#   log time;
# - no raw camera images (not asked for with --all), every message decoding against its schema;
# - the "vpsc" metadata (pair, scene), with which `export --foxglove` of the recording needs neither flag;
# - every joint state and status that a plain recorder, started after it and stopped before it, received
#   (the derivation runs on the recorder's thread: it must not make it lose graph messages; best-effort joint
#   states may be lost by either process on a busy machine, so up to 1 % of them may be missing -- a
#   recorder that falls behind loses far more).
# Every wait is on a condition with a generous timeout (a busy machine only makes it slower).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$1/components"
domain="$2"
tmp="$(mktemp -d)"
recorder=""
cleanup() {
  "$root/launch-scripts/graph.sh" stop --run-dir "$tmp/graph" >/dev/null 2>&1 || true
  [ -z "$recorder" ] || kill -TERM "$recorder" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "record --foxglove: $*"; exit 1; }
export CYCLONEDDS_URI="file://$root/params/dds/loopback.xml" VPSC_DOMAIN_ID="$domain"
pair="$root/params/pairs/ur5_sawyer.yaml" scene="$root/params/scenes/box.yaml"

"$bin/vpsc-bag" record --foxglove --pair "$pair" --scene "$scene" -o "$tmp/fox.mcap" --flush-interval 0.2 \
  > "$tmp/recorder.log" 2>&1 &
recorder=$!
"$root/launch-scripts/graph.sh" start --run-dir "$tmp/graph" --domain "$domain" --pair "$pair" --scene "$scene" \
  --components robot-sim,visibility,camera-sim >/dev/null
# A plain recorder of the joint states and the status beside it, inside its recording time.
"$bin/vpsc-bag" record --topics vpsc/joint_states,vpsc/component_status -o "$tmp/plain.mcap" --duration 4 --quiet

# The count of a topic in `vpsc-bag info` output (0 when absent).
count() { awk -v t="$2" '$1 == t {print $2; found=1} END {if (!found) print 0}' "$1"; }
deadline=$((SECONDS + 60))
while :; do
  kill -0 "$recorder" 2>/dev/null || { cat "$tmp/recorder.log"; fail "the recorder exited early"; }
  if "$bin/vpsc-bag" info "$tmp/fox.mcap" > "$tmp/partial.txt" 2>/dev/null &&
     [ "$(count "$tmp/partial.txt" vpsc/foxglove/camera/image)" -ge 1 ] &&
     [ "$(count "$tmp/partial.txt" vpsc/foxglove/transforms)" -ge 10 ] &&
     [ "$(count "$tmp/partial.txt" vpsc/foxglove/log)" -ge 1 ]; then
    break
  fi
  [ $SECONDS -lt $deadline ] || { cat "$tmp/partial.txt" "$tmp/recorder.log" 2>/dev/null; fail "no JPEG image, transforms and logs within 60 s"; }
  sleep 0.5
done
kill -TERM "$recorder"
rc=0; wait "$recorder" || rc=$?
recorder=""
[ $rc -eq 0 ] || { cat "$tmp/recorder.log"; fail "the recorder exited with status $rc on SIGTERM"; }
"$root/launch-scripts/graph.sh" stop --run-dir "$tmp/graph" >/dev/null

"$bin/vpsc-bag" info "$tmp/fox.mcap" > "$tmp/info.txt"
cat "$tmp/info.txt"
grep -q "^summary: *yes" "$tmp/info.txt" || fail "no summary after a clean stop"
grep -q "^decoding: *all [0-9]* messages decode against their schemas$" "$tmp/info.txt" ||
  fail "not every message decodes against its schema"
for t in vpsc/foxglove/transforms vpsc/foxglove/camera/image vpsc/foxglove/camera/calibration \
         vpsc/foxglove/scene vpsc/foxglove/camera_frustum /robot_description vpsc/foxglove/log vpsc/joint_states; do
  [ "$(count "$tmp/info.txt" "$t")" -ge 1 ] || fail "no messages on $t"
done
! grep -q "^  vpsc/camera/image " "$tmp/info.txt" || fail "the raw camera images were recorded without --all"
grep -q "^metadata: *vpsc: pair=$pair, pair_name=ur5_sawyer, scene=$scene, scene_name=box$" "$tmp/info.txt" ||
  fail "no 'vpsc' metadata naming the pair and the scene"
# What it cost (the recorder's own report: CPU per input message of the derivation).
grep "foxglove: cost of" "$tmp/recorder.log" || fail "the recorder did not report the derivation's cost"

# Every image a JPEG: the CSV has format and data[0..1] (the start-of-image marker FF D8 = 255 216).
"$bin/vpsc-bag" export "$tmp/fox.mcap" --topic vpsc/foxglove/camera/image --csv > "$tmp/image.csv"
awk -F, 'NR == 1 {for (i = 1; i <= NF; i++) col[$i] = i; next}
         {n++; if ($col["format"] != "jpeg" || $col["data[0]"] != 255 || $col["data[1]"] != 216) bad++}
         END {if (n == 0 || bad > 0 || !("data[0]" in col)) {print "images: " n ", not JPEG: " bad; exit 1}
              print "record --foxglove: " n " JPEG images"}' "$tmp/image.csv" || fail "an image is not a JPEG"

# The latched messages come first: none of the file's messages has an earlier log time.
first_of() {
  "$bin/vpsc-bag" export "$tmp/fox.mcap" --topic "$1" --csv | awk -F, 'NR == 2 {print $1}'
}
latched="$(first_of /robot_description)"
for t in vpsc/foxglove/scene vpsc/foxglove/camera_frustum vpsc/foxglove/camera/calibration; do
  [ "$(first_of "$t")" = "$latched" ] || fail "$t's first message is not at the start ($latched)"
done
for t in vpsc/joint_states vpsc/foxglove/camera/image; do
  [ "$(first_of "$t")" -ge "$latched" ] || fail "$t has a message before the latched ones"
done

# Nothing the plain recorder received is missing from the --foxglove recording.
plain_states="$(count <("$bin/vpsc-bag" info "$tmp/plain.mcap") vpsc/joint_states)"
[ "$plain_states" -ge 100 ] || fail "the plain recorder has only $plain_states joint states"
"$bin/vpsc-bag" compare "$tmp/plain.mcap" "$tmp/fox.mcap" --topic vpsc/joint_states \
  --match header.stamp.sec,header.stamp.nanosec,arm --allow-unmatched $((plain_states / 100)) > "$tmp/states.txt" ||
  { cat "$tmp/states.txt"; fail "joint states the plain recorder has are missing from the --foxglove recording"; }
"$bin/vpsc-bag" compare "$tmp/plain.mcap" "$tmp/fox.mcap" --topic vpsc/component_status \
  --match header.stamp.sec,header.stamp.nanosec,component_name > "$tmp/status.txt" ||
  { cat "$tmp/status.txt"; fail "status messages the plain recorder has are missing from the --foxglove recording"; }
echo "record --foxglove: of the plain recorder's messages it has all but $(awk '/expected unmatched/ {print $(NF-2)}' "$tmp/states.txt") of $plain_states joint states and every status"

# The recording names its pair and scene: export --foxglove needs neither flag, and makes the derived
# channels again (replacing the recorded ones, not adding a second set).
"$bin/vpsc-bag" export --foxglove "$tmp/fox.mcap" "$tmp/again.mcap" 2> "$tmp/export.log" ||
  { cat "$tmp/export.log"; fail "export --foxglove of the recording failed"; }
"$bin/vpsc-bag" info "$tmp/again.mcap" > "$tmp/again.txt"
[ "$(grep -c "^  /robot_description " "$tmp/again.txt")" = 1 ] || fail "the export has the derived channels twice"
[ "$(count "$tmp/again.txt" vpsc/joint_states)" = "$(count "$tmp/info.txt" vpsc/joint_states)" ] ||
  fail "the export does not hold every joint state of the recording"
[ "$(count "$tmp/again.txt" vpsc/foxglove/transforms)" -ge 1 ] || fail "the export has no transforms"
echo "record --foxglove: the recording has the JPEG camera channel, transforms, the latched channels first and its pair and scene"
