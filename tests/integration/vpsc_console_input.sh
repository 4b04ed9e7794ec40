#!/usr/bin/env bash
# vpsc-console on a private DDS domain publishes vpsc/operator_input for the packets a WebSocket client sends
# once it holds control -- one sample per packet, as the input bridge publishes them -- and nothing for a
# packet from a client without control (vpsc_console_input.mjs is the client). Exit 77 (skipped) without
# node or the npm package ws (tests/foxglove-check: npm ci).
#   tests/integration/vpsc_console_input.sh BUILD_DIR DOMAIN PORT
set -euo pipefail
build="${1:?usage: vpsc_console_input.sh BUILD_DIR DOMAIN PORT}"
domain="${2:?usage: vpsc_console_input.sh BUILD_DIR DOMAIN PORT}"
port="${3:?usage: vpsc_console_input.sh BUILD_DIR DOMAIN PORT}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$build/components"
modules="$root/tests/foxglove-check/node_modules"
command -v node > /dev/null || { echo "console-input: skipped: node is not installed"; exit 77; }
[ -d "$modules/ws" ] || { echo "console-input: skipped: npm package ws missing: run 'npm ci' in tests/foxglove-check"; exit 77; }
tmp="$(mktemp -d)"
console="" recorder=""
fail() { echo "console-input test FAILED: $*" >&2; keep=1; exit 1; }
stop() {  # $1 pid: SIGTERM and wait (its exit status into $stopped_rc)
  stopped_rc=0
  kill -TERM "$1" 2> /dev/null || true
  wait "$1" 2> /dev/null || stopped_rc=$?
}
cleanup() {
  [ -z "$console" ] || stop "$console"
  [ -z "$recorder" ] || stop "$recorder"
  if [ "${keep:-0}" = 1 ]; then echo "files kept in $tmp" >&2; else rm -rf "$tmp"; fi
}
trap 'keep=1; cleanup' ERR
trap cleanup EXIT
export VPSC_DOMAIN_ID="$domain" CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"
count=20

"$root/launch-scripts/security.sh" tls --dir "$tmp/tls" --hosts 127.0.0.1,localhost > /dev/null
"$bin/vpsc-bag" record -o "$tmp/input.mcap" --topics vpsc/operator_input > "$tmp/bag.log" 2>&1 &
recorder=$!
"$bin/vpsc-console" --params "$root/params/nodes/console.yaml" --port "$port" \
  --tls-cert "$tmp/tls/tls/console.pem" --tls-key "$tmp/tls/tls/console.key.pem" > "$tmp/console.out" 2> "$tmp/console.log" &
console=$!
# Ready = its own "vpsc-console: open URL" stdout line (printed once it listens) with the process alive,
# never "the port accepts" (a foreign server on the port would pass that); an exited console (the port in
# use) fails at once with its log.
url=""
for _ in $(seq 600); do
  kill -0 "$console" 2> /dev/null || { tail -n 20 "$tmp/console.log"; fail "vpsc-console ended at start"; }
  url="$(sed -n 's/^vpsc-console: open //p' "$tmp/console.out" | head -n 1)"
  [ -z "$url" ] || break
  sleep 0.1
done
[ -n "$url" ] || { tail -n 20 "$tmp/console.log"; fail "vpsc-console printed no URL within 60 s"; }
case "$url" in
  "https://127.0.0.1:$port/?token="*) ;;
  *) tail -n 20 "$tmp/console.log"; fail "vpsc-console opened '$url', expected https://127.0.0.1:$port/?token=..." ;;
esac
kill -0 "$console" 2> /dev/null || { tail -n 20 "$tmp/console.log"; fail "vpsc-console exited right after it opened"; }
# The recorder must read the console's operator input before the first packet (the topic is best effort:
# a sample before the match is nobody's): the console logs its readers once a second.
for _ in $(seq 600); do
  grep -q 'vpsc/operator_input: [1-9][0-9]* reader' "$tmp/console.log" && break
  kill -0 "$console" 2> /dev/null || break
  sleep 0.1
done
grep -q 'vpsc/operator_input: [1-9][0-9]* reader' "$tmp/console.log" || { cat "$tmp/console.log"; fail "the recorder never matched the console's operator input writer"; }

node "$root/tests/integration/vpsc_console_input.mjs" --url "$url" --ca "$tmp/tls/tls/ca.pem" \
  --ws-module "$modules" --count "$count" | tee "$tmp/client.log"
grep -q 'console-input: OK' "$tmp/client.log" || fail "the client did not finish"

stop "$console"; console=""
[ "$stopped_rc" = 0 ] || fail "vpsc-console exited with status $stopped_rc"
stop "$recorder"; recorder=""
"$bin/vpsc-bag" export "$tmp/input.mcap" --topic vpsc/operator_input --csv > "$tmp/input.csv"
samples=$(($(wc -l < "$tmp/input.csv") - 1))
echo "vpsc/operator_input samples: $samples"
# Exactly the packets sent with control: sample numbers 1..count, the clutch held, the right hand's x as sent.
numbers="$(python3 - "$tmp/input.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
col = lambda name: next(k for k in rows[0] if k.endswith(name))
print(" ".join(r[col("sample_number")] for r in rows))
print("buttons", sorted({r[col("controllers[0].buttons")] for r in rows}))
print("x", " ".join("%.3f" % float(r[col("controllers[0].pose.position.x")]) for r in rows[:3]))
print("frame", sorted({r[col("header.frame_id")] for r in rows}))
# sender_stamp is the packet's sender time (the client's Date.now(), whole ms) on this host's clock: within a
# minute of the console's receive stamp, never the receive stamp itself.
ok = all(int(r[col("sender_stamp.nanosec")]) % 1000000 == 0 and
         abs(int(r[col("sender_stamp.sec")]) - int(r[col("header.stamp.sec")])) <= 60 for r in rows)
print("sender_stamp", "as sent" if ok else "not the packets' sender times: " +
      " ".join(r[col("sender_stamp.sec")] + "." + r[col("sender_stamp.nanosec")] for r in rows[:3]))
PY
)"
echo "$numbers"
[ "$(echo "$numbers" | head -1)" = "$(seq -s ' ' 1 $count)" ] ||
  fail "published sample numbers $(echo "$numbers" | head -1), expected 1..$count (none of the refused packets 1000, 5000)"
[ "$(echo "$numbers" | sed -n 2p)" = "buttons ['1']" ] || fail "buttons published: $(echo "$numbers" | sed -n 2p), expected the clutch (1) only"
[ "$(echo "$numbers" | sed -n 3p)" = "x 0.101 0.102 0.103" ] || fail "the right hand's x published: $(echo "$numbers" | sed -n 3p), expected 0.101 0.102 0.103 as sent"
[ "$(echo "$numbers" | sed -n 4p)" = "frame ['tracking']" ] || fail "frame_id published: $(echo "$numbers" | sed -n 4p)"
[ "$(echo "$numbers" | sed -n 5p)" = "sender_stamp as sent" ] || fail "$(echo "$numbers" | sed -n 5p)"
echo "console-input: every check passed"
