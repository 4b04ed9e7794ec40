#!/usr/bin/env bash
# DDS Security on the loopback (launch-scripts/security.sh): the authorised graph works; a participant
# without security can neither read nor write any protected topic; a valid identity without the permission
# to publish joint commands is refused (the monitor's, the Foxglove bridge's); the bridge runs as its own
# identity; an expired, a tampered and a foreign-CA certificate are rejected.
#   tests/integration/security.sh BUILD_DIR DOMAIN
set -euo pipefail
build="${1:?usage: security.sh BUILD_DIR DOMAIN}"
domain="${2:?usage: security.sh BUILD_DIR DOMAIN}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$build/components"
tmp="$(mktemp -d)"
run="$tmp/graph"
fail() { echo "security test FAILED: $*" >&2; keep=1; exit 1; }
bridge_pid=""
cleanup() {
  "$root/launch-scripts/graph.sh" stop --run-dir "$run" > /dev/null 2>&1 || true
  if [ -n "$bridge_pid" ]; then kill -TERM "$bridge_pid" 2> /dev/null || true; wait "$bridge_pid" 2> /dev/null || true; fi
  jobs -p | xargs -r kill -TERM 2> /dev/null || true
  if [ "${keep:-0}" = 1 ]; then echo "logs kept in $tmp" >&2; else rm -rf "$tmp"; fi
}
trap 'keep=1; cleanup' ERR
trap cleanup EXIT

export VPSC_DOMAIN_ID="$domain" VPSC_SECURITY_DIR="$tmp/security"
net="file://$root/params/dds/loopback.xml"
sec="$tmp/security"
"$root/launch-scripts/security.sh" create --dir "$sec" --days 30 > /dev/null
as() { local id="$1"; shift; CYCLONEDDS_URI="$net,file://$sec/config/$id.xml" "$@"; }
plain() { CYCLONEDDS_URI="$net" "$@"; }
messages() { "$bin/vpsc-bag" info "$1" | awk '/^messages:/ { print $2 }'; }

# 1. The authorised graph: every component as its own identity; the scripted operator moves the arm.
"$root/launch-scripts/graph.sh" start --run-dir "$run" --domain "$domain" --security "$sec" \
  --components robot-sim,safety-gate,solver,arbiter,visibility,input-mapper,operator-sim \
  --scenario "$root/tests/data/scenarios/circle.yaml" > /dev/null
sleep 8
as vpsc-recorder "$bin/vpsc-bag" record -o "$tmp/authorised.mcap" --quiet --duration 4 \
  --topics vpsc/joint_commands,vpsc/safe_joint_commands,vpsc/joint_states,vpsc/ee_goal
for topic in vpsc/joint_commands vpsc/safe_joint_commands vpsc/joint_states vpsc/ee_goal; do
  n="$("$bin/vpsc-bag" info "$tmp/authorised.mcap" | awk -v t="$topic" '$1 == t { print $2 }')"
  [ "${n:-0}" -gt 50 ] || fail "the authorised recorder got ${n:-0} samples of $topic (the graph does not run?)"
done
echo "authorised graph: commands, safe commands, joint states and goals flow ($(messages "$tmp/authorised.mcap") samples in 4 s)"

# 2. Without security: nothing to read (discovery itself is protected) ...
plain "$bin/vpsc-bag" record -o "$tmp/plain.mcap" --quiet --duration 3 --all
[ "$(messages "$tmp/plain.mcap")" = 0 ] || fail "a participant without security read $(messages "$tmp/plain.mcap") samples"
echo "unauthenticated reader: 0 samples of every topic"
# ... and nothing it writes arrives: stale joint commands from the fixture, played without security, would
# be refused by the gate (old stamps) if they arrived; played as the solver they do.
gate_log="$run/safety-gate.log"
# The replayed commands' refusals only -- the fixture's stamps are a day or more old, or they come from a second
# writer -- not the graph's own commands refused as late by a few hundred ms on a busy machine.
replayed='refused: .*(a second command writer|stamped -?([0-9]{3,}(\.[0-9]*)?|[0-9.]+e\+[0-9]+) s from the gate.s clock)'
replayed_refusals() { grep -cE "$replayed" "$gate_log" || true; }
before="$(replayed_refusals)"
plain "$bin/vpsc-bag" play "$root/tests/data/bags/box_session.mcap" --topics vpsc/joint_commands --delay 4 \
  > "$tmp/play-plain.log" 2>&1 || true
sleep 1
after="$(replayed_refusals)"
[ "$after" = "$before" ] || fail "joint commands from an unauthenticated writer reached the gate ($gate_log)"
echo "unauthenticated writer: none of its joint commands reached the gate"

# 3. A valid identity without the permission: the monitor may read everything but publish nothing.
if as vpsc-monitor "$bin/vpsc-bag" play "$root/tests/data/bags/box_session.mcap" --topics vpsc/joint_commands \
  > "$tmp/play-monitor.log" 2>&1; then
  fail "vpsc-monitor's identity could publish vpsc/joint_commands"
fi
grep -qi "joint_commands" "$tmp/play-monitor.log" || { cat "$tmp/play-monitor.log"; fail "the refusal does not name the topic"; }
after_monitor="$(replayed_refusals)"
[ "$after_monitor" = "$before" ] || fail "the monitor's joint commands reached the gate"
echo "identity without permission: refused ($(grep -i -m1 "joint_commands" "$tmp/play-monitor.log" | cut -c1-160))"

# 3b. The Foxglove bridge as its own identity (read-only: subscribe to every vpsc/ topic, publish only its
# status): it joins the secure graph -- its status reaches an authorised reader -- and its identity is refused
# as a writer of joint commands.
# (Started directly, not through `as`: a backgrounded function is a subshell, and killing it would leave the
# bridge running.)
CYCLONEDDS_URI="$net,file://$sec/config/vpsc-foxglove-bridge.xml" "$bin/vpsc-foxglove-bridge" \
  --params "$root/params/nodes/foxglove-bridge.yaml" --port $((18700 + domain)) > "$tmp/foxglove-bridge.log" 2>&1 &
bridge_pid=$!
as vpsc-recorder "$bin/vpsc-bag" record -o "$tmp/status.mcap" --quiet --duration 6 --topics vpsc/component_status
"$bin/vpsc-bag" export "$tmp/status.mcap" --topic vpsc/component_status --csv -o "$tmp/status.csv"
grep -q "vpsc-foxglove-bridge" "$tmp/status.csv" ||
  { cat "$tmp/foxglove-bridge.log"; fail "the bridge's status (its own identity) did not reach the authorised reader"; }
if as vpsc-foxglove-bridge "$bin/vpsc-bag" play "$root/tests/data/bags/box_session.mcap" --topics vpsc/joint_commands \
  > "$tmp/play-bridge.log" 2>&1; then
  fail "vpsc-foxglove-bridge's identity could publish vpsc/joint_commands"
fi
grep -qi "joint_commands" "$tmp/play-bridge.log" || { cat "$tmp/play-bridge.log"; fail "the bridge identity's refusal does not name the topic"; }
[ "$(replayed_refusals)" = "$before" ] || fail "the bridge identity's joint commands reached the gate"
kill -TERM "$bridge_pid"; wait "$bridge_pid" 2> /dev/null || true; bridge_pid=""
echo "the Foxglove bridge's identity: its status reaches the graph, its joint commands are refused"
# Positive control: the solver's identity may publish them; the gate gets them (and refuses them: stale, or
# from a second writer while the graph's own solver is followed).
# (--delay 4: the authentication handshakes take longer than the default second to match the gate's reader.)
as vpsc-solver "$bin/vpsc-bag" play "$root/tests/data/bags/box_session.mcap" --topics vpsc/joint_commands --delay 4 \
  > "$tmp/play-solver.log" 2>&1 || { cat "$tmp/play-solver.log"; fail "the solver's identity could not publish"; }
sleep 1
[ "$(replayed_refusals)" -gt "$before" ] || fail "the gate did not get the solver identity's commands"
echo "the solver's identity: its commands reach the gate (the replayed ones refused: $(grep -E "$replayed" "$gate_log" | tail -1 | grep -oE "(a second command writer|stamped .* s from the gate.s clock)"))"

# 4. Rejected certificates: expired, tampered, from another CA. Each a copy of the solver's identity.
bad="$tmp/bad"
mkdir -p "$bad/db"
touch "$bad/db/index.txt"
echo 1000 > "$bad/db/serial"
cat > "$bad/ca.cnf" <<CNF
[ ca ]
default_ca = expired_ca
[ expired_ca ]
database = $bad/db/index.txt
new_certs_dir = $bad/db
serial = $bad/db/serial
default_md = sha256
policy = anything
[ anything ]
commonName = supplied
organizationName = supplied
CNF
openssl req -new -key "$sec/identities/vpsc-solver/vpsc-solver.key.pem" -subj "/O=vpsc/CN=vpsc-solver" -out "$bad/solver.csr" 2> /dev/null
openssl ca -batch -config "$bad/ca.cnf" -cert "$sec/ca/ca.pem" -keyfile "$sec/ca/ca.key.pem" -in "$bad/solver.csr" \
  -startdate 20200101000000Z -enddate 20200201000000Z -out "$bad/expired.pem" -notext 2> /dev/null
# Tampered: one character of the signature changed (the certificate's last base64 line before the footer).
awk '/END CERTIFICATE/ { if (prev != "") { c = substr(prev, 10, 1); r = (c == "A") ? "B" : "A";
       prev = substr(prev, 1, 9) r substr(prev, 11) } } NR > 1 { print prev } { prev = $0 } END { print prev }' \
  "$sec/identities/vpsc-solver/vpsc-solver.pem" > "$bad/tampered.pem"
cmp -s "$bad/tampered.pem" "$sec/identities/vpsc-solver/vpsc-solver.pem" && fail "the tampered copy is unchanged"
openssl ecparam -name prime256v1 -genkey -noout -out "$bad/rogue-ca.key.pem" 2> /dev/null
openssl req -x509 -new -key "$bad/rogue-ca.key.pem" -days 30 -subj "/O=vpsc/CN=vpsc CA" -out "$bad/rogue-ca.pem" 2> /dev/null
openssl x509 -req -in "$bad/solver.csr" -CA "$bad/rogue-ca.pem" -CAkey "$bad/rogue-ca.key.pem" -CAcreateserial \
  -days 30 -out "$bad/foreign.pem" 2> /dev/null
for kind in expired tampered foreign; do
  sed "s|file:[^<]*identities/vpsc-solver/vpsc-solver.pem|file:$bad/$kind.pem|" "$sec/config/vpsc-solver.xml" > "$bad/$kind.xml"
  grep -q "$bad/$kind.pem" "$bad/$kind.xml" || fail "could not point a config at the $kind certificate"
  rc=0
  CYCLONEDDS_URI="$net,file://$bad/$kind.xml" timeout 30 "$bin/vpsc-bag" record -o "$bad/$kind.mcap" --quiet \
    --duration 2 --topics vpsc/joint_states > "$bad/$kind.log" 2>&1 || rc=$?
  [ $rc != 0 ] || fail "a participant with the $kind certificate was created"
  grep -q "create participant" "$bad/$kind.log" || { cat "$bad/$kind.log"; fail "the $kind certificate: no participant error"; }
  echo "$kind certificate: rejected ($(grep -m1 -i "certificate\|validat\|identity" "$bad/$kind.log" | cut -c1-140))"
done
echo "security: every check passed"
