#!/usr/bin/env bash
# What launch-scripts/security.sh hands each process and host
# (docs/deployment.md#security-dds-security-for-the-two-machine-deployment-launch-scriptssecuritysh), one
# ctest per CASE:
#   host-bundles    every config fragment names only its own identity's private key; `security.sh bundle`
#                   gives a host exactly its identities' files (no other private key, not the CA's key); the
#                   graph runs from two such bundles (the solver host's and the input host's) with the CA's
#                   key deleted from the material they were cut from.
#   bench-default   the default material has no benchmark identity: only the input host's identities and
#                   the browser console (vpsc-console) may publish vpsc/operator_input, and vpsc-bench-latency --security refuses it, saying how to
#                   make the benchmark's material.
#   bench-runs      with `create --with-bench`, vpsc-bench-latency --security DIR runs (a few samples).
#   mismatched-key  a certificate and a private key that do not belong together (the wrong key copied into
#                   an identity's folder, or a config naming another identity's key) stop a component at
#                   start-up with an error naming both files (exit 2), while the matching pair starts.
#   tests/integration/security_material.sh BUILD_DIR DOMAIN CASE
set -euo pipefail
build="${1:?usage: security_material.sh BUILD_DIR DOMAIN CASE}"
domain="${2:?usage: security_material.sh BUILD_DIR DOMAIN CASE}"
case_name="${3:?usage: security_material.sh BUILD_DIR DOMAIN CASE}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$build/components"
tmp="$(mktemp -d)"
fail() { echo "security material test FAILED: $*" >&2; keep=1; exit 1; }
cleanup() {
  [ -z "${cleaned:-}" ] || return 0
  cleaned=1
  for run in "$tmp"/run-*; do
    [ -d "$run" ] && "$root/launch-scripts/graph.sh" stop --run-dir "$run" > /dev/null 2>&1 || true
  done
  if [ "${keep:-0}" = 1 ]; then echo "files kept in $tmp" >&2; else rm -rf "$tmp"; fi
}
trap 'keep=1; cleanup' ERR
trap cleanup EXIT
export VPSC_DOMAIN_ID="$domain"
unset VPSC_SECURITY_DIR
net="file://$root/params/dds/loopback.xml"
sec="$tmp/security"
# The identities that run on each host of the two-machine deployment (solver-host.sh, input-host.sh).
solver_host=vpsc-robot-sim,vpsc-safety-gate,vpsc-solver,vpsc-arbiter,vpsc-visibility,vpsc-input-mapper,vpsc-recorder,vpsc-console
input_host=vpsc-input-bridge,vpsc-operator-sim
# Runs "$@" as identity $1 with the material in folder $2.
as() { local id="$1" dir="$2"; shift 2; VPSC_SECURITY_DIR="$dir" CYCLONEDDS_URI="$net,file://$dir/config/$id.xml" "$@"; }
# The text of element $2 (one per line) in XML file $1.
elements() { grep -o "<$2>[^<]*</$2>" "$1" | sed -e "s|^<$2>||" -e "s|</$2>$||" || true; }
# The file that element $2 of identity $1's config fragment in folder $3 names (its ${VPSC_SECURITY_DIR} as $3).
named_file() { elements "$3/config/$1.xml" "$2" | sed -e 's|^file:||' -e "s|\${VPSC_SECURITY_DIR}|$3|"; }

case "$case_name" in
host-bundles)
  "$root/launch-scripts/security.sh" create --dir "$sec" --days 30 > /dev/null
  n=0
  for config in "$sec"/config/*.xml; do
    id="$(basename "$config" .xml)"
    keys="$(elements "$config" PrivateKey)"
    [ "$(echo "$keys" | wc -l)" = 1 ] && [[ "$keys" == */"$id.key.pem" ]] ||
      fail "$config: its private key is '$keys', expected only its own identity's ($id.key.pem)"
    # Nothing else in it names a key: no other identity's, not the CA's.
    others="$(grep -o 'file:[^<"]*' "$config" | grep -v -x -F "$keys" | grep -i 'key' || true)"
    [ -z "$others" ] || fail "$config also names: $others"
    n=$((n + 1))
  done
  [ $n -ge 13 ] || fail "only $n config fragments"
  echo "each of $n config fragments names only its own identity's private key"

  # A bundle per host: exactly its identities' files and the shared public ones.
  for host in solver input; do
    ids="$([ $host = solver ] && echo "$solver_host" || echo "$input_host")"
    "$root/launch-scripts/security.sh" bundle --dir "$sec" --out "$tmp/$host-host" --identities "$ids" > /dev/null ||
      fail "security.sh bundle --identities $ids failed"
    expected="$( { printf '%s\n' ca/ca.pem governance.p7s permissions.p7s
                   for id in ${ids//,/ }; do printf '%s\n' "config/$id.xml" "identities/$id/$id.pem" "identities/$id/$id.key.pem"; done; } | sort)"
    got="$(cd "$tmp/$host-host" && find . -type f | sed 's|^\./||' | sort)"
    [ "$got" = "$expected" ] || fail "the $host host's bundle holds:
$got
expected:
$expected"
    keys="$(cd "$tmp/$host-host" && grep -rl 'PRIVATE KEY' . | sed 's|^\./||' | sort | paste -sd' ')"
    want="$(for id in ${ids//,/ }; do echo "identities/$id/$id.key.pem"; done | sort | paste -sd' ')"
    [ "$keys" = "$want" ] || fail "private keys in the $host host's bundle: $keys (expected only $want)"
    echo "$host host's bundle: $(echo "$got" | wc -l) files, private keys only of ${ids//,/, }"
  done
  # A wrong identity name is refused, naming the valid ones.
  if "$root/launch-scripts/security.sh" bundle --dir "$sec" --out "$tmp/wrong" --identities vpsc-nobody > "$tmp/wrong.log" 2>&1; then
    fail "bundle accepted an unknown identity"
  fi
  grep -q "vpsc-nobody.*vpsc-solver" "$tmp/wrong.log" || { cat "$tmp/wrong.log"; fail "the refusal does not name the identities there are"; }

  # The run needs no CA key: delete it from the material, run the graph from the two bundles.
  rm -f "$sec"/ca/*key*
  [ -z "$(find "$sec/ca" "$tmp/solver-host/ca" "$tmp/input-host/ca" -name '*key*')" ] || fail "a CA key is left"
  "$root/launch-scripts/graph.sh" start --run-dir "$tmp/run-solver-host" --domain "$domain" --security "$tmp/solver-host" \
    --components robot-sim,safety-gate,solver,arbiter,visibility,input-mapper > /dev/null
  "$root/launch-scripts/graph.sh" start --run-dir "$tmp/run-input-host" --domain "$domain" --security "$tmp/input-host" \
    --components operator-sim --scenario "$root/tests/data/scenarios/circle.yaml" > /dev/null
  # Until the operator's input has turned into commands to the arms (the handshakes take seconds), at most 90 s.
  for _ in $(seq 18); do
    as vpsc-recorder "$tmp/solver-host" "$bin/vpsc-bag" record -o "$tmp/bundles.mcap" --quiet --duration 5 \
      --topics vpsc/ee_goal,vpsc/joint_commands,vpsc/safe_joint_commands,vpsc/joint_states
    count() { "$bin/vpsc-bag" info "$tmp/bundles.mcap" | awk -v t="$1" '$1 == t { print $2 }'; }
    ok=1
    for topic in vpsc/ee_goal vpsc/joint_commands vpsc/safe_joint_commands vpsc/joint_states; do
      [ "$(count $topic)" -gt 20 ] 2> /dev/null || ok=0
    done
    [ $ok = 0 ] || break
  done
  [ $ok = 1 ] || fail "from the bundles, without the CA key, the graph did not run: $("$bin/vpsc-bag" info "$tmp/bundles.mcap" | grep vpsc/ | paste -sd';')"
  "$root/launch-scripts/graph.sh" status --run-dir "$tmp/run-solver-host" > /dev/null || fail "a component stopped"
  echo "from the two bundles, with the CA key deleted: operator input -> goals -> commands -> safe commands flow"
  ;;

bench-default)
  "$root/launch-scripts/security.sh" create --dir "$sec" --days 30 > /dev/null
  # Who may publish vpsc/operator_input: the grants whose <publish> lists it.
  publishers="$(awk '/<grant name=/ { split($0, a, "\""); g = a[2] } /<publish>/ { p = 1 } /<\/publish>/ { p = 0 }
                     p && /<topic>vpsc\/operator_input<\/topic>/ { print g }' "$sec/permissions.xml" | sort | paste -sd' ')"
  [ "$publishers" = "vpsc-console vpsc-input-bridge vpsc-operator-sim" ] ||
    fail "in the default material these identities may publish vpsc/operator_input: $publishers (expected only the operator's: vpsc-console, the browser console, and the input host's: vpsc-input-bridge vpsc-operator-sim)"
  for f in "$sec/identities/vpsc-bench" "$sec/config/vpsc-bench.xml"; do [ ! -e "$f" ] || fail "the default material has $f"; done
  ! grep -q 'vpsc-bench' "$sec/permissions.xml" || fail "the default permissions name vpsc-bench"
  rc=0
  "$bin/vpsc-bench-latency" --security "$sec" --samples 10 --pings 10 > "$tmp/bench.log" 2>&1 || rc=$?
  [ $rc = 2 ] || { cat "$tmp/bench.log"; fail "vpsc-bench-latency --security on the default material: exit $rc, expected 2"; }
  grep -q -- "--with-bench" "$tmp/bench.log" || { cat "$tmp/bench.log"; fail "the refusal does not say how to make the benchmark's material"; }
  echo "default material: only the input host's identities and vpsc-console may publish vpsc/operator_input; no vpsc-bench ($(head -1 "$tmp/bench.log" | cut -c1-150))"
  ;;

bench-runs)
  "$root/launch-scripts/security.sh" create --dir "$sec" --days 30 --with-bench > /dev/null
  [ -f "$sec/config/vpsc-bench.xml" ] || fail "--with-bench made no config/vpsc-bench.xml"
  "$bin/vpsc-bench-latency" --security "$sec" --samples 10 --pings 10 --log-dir "$tmp/bench-logs" > "$tmp/bench.out" 2> "$tmp/bench.err" ||
    { cat "$tmp/bench.out" "$tmp/bench.err"; fail "vpsc-bench-latency --security failed"; }
  grep -q "operator input -> joint command" "$tmp/bench.out" || { cat "$tmp/bench.out"; fail "no latency figures"; }
  echo "vpsc-bench-latency --security (--with-bench material): $(grep -m1 'operator input -> joint command' "$tmp/bench.out" | tr -s ' ')"
  ;;

mismatched-key)
  "$root/launch-scripts/security.sh" create --dir "$sec" --days 30 > /dev/null
  robot_sim=("$bin/vpsc-robot-sim" --params "$root/params/nodes/robot-sim.yaml")
  # Control: the matching pair starts (a recording of 1 s, exit 0).
  as vpsc-robot-sim "$sec" "$bin/vpsc-bag" record -o "$tmp/control.mcap" --quiet --duration 1 --topics vpsc/joint_states \
    > "$tmp/control.log" 2>&1 || { cat "$tmp/control.log"; fail "the matching certificate and key did not start"; }
  # (a) The wrong key copied into robot-sim's identity: the solver's.
  wrong="$tmp/wrong-key"
  cp -r "$sec" "$wrong"
  cp "$(named_file vpsc-solver PrivateKey "$wrong")" "$(named_file vpsc-robot-sim PrivateKey "$wrong")"
  # (b) robot-sim's config naming the monitor's key.
  robot_sim_key="$(elements "$sec/config/vpsc-robot-sim.xml" PrivateKey)"
  monitor_key="$(elements "$sec/config/vpsc-monitor.xml" PrivateKey)"
  sed "s|<PrivateKey>$robot_sim_key</PrivateKey>|<PrivateKey>$monitor_key</PrivateKey>|" \
    "$sec/config/vpsc-robot-sim.xml" > "$tmp/other-key.xml"
  [ "$(elements "$tmp/other-key.xml" PrivateKey)" = "$monitor_key" ] || fail "could not point the config at another key"
  for kind in copied configured; do
    if [ $kind = copied ]; then
      dir="$wrong" uri="$net,file://$wrong/config/vpsc-robot-sim.xml"
      cert="$(named_file vpsc-robot-sim IdentityCertificate "$wrong")" key="$(named_file vpsc-robot-sim PrivateKey "$wrong")"
    else
      dir="$sec" uri="$net,file://$tmp/other-key.xml"
      cert="$(named_file vpsc-robot-sim IdentityCertificate "$sec")" key="$(named_file vpsc-monitor PrivateKey "$sec")"
    fi
    for program in robot-sim bag; do
      cmd=("${robot_sim[@]}")
      [ $program = robot-sim ] || cmd=("$bin/vpsc-bag" record -o "$tmp/$kind.mcap" --quiet --duration 2 --topics vpsc/joint_states)
      rc=0
      # A component that starts runs until stopped: 60 s without an exit means it accepted the pair.
      VPSC_SECURITY_DIR="$dir" CYCLONEDDS_URI="$uri" timeout 60 "${cmd[@]}" > "$tmp/$kind-$program.log" 2>&1 || rc=$?
      [ $rc != 0 ] && [ $rc != 124 ] ||
        { cat "$tmp/$kind-$program.log"; fail "vpsc-$program started with a $kind key that is not its certificate's (exit $rc)"; }
      [ $rc = 2 ] || { cat "$tmp/$kind-$program.log"; fail "vpsc-$program: exit $rc, expected 2 (a configuration error)"; }
      grep -qF "$key" "$tmp/$kind-$program.log" && grep -qF "$cert" "$tmp/$kind-$program.log" &&
        grep -q "does not belong to" "$tmp/$kind-$program.log" ||
        { cat "$tmp/$kind-$program.log"; fail "vpsc-$program's error does not name both files ($cert, $key)"; }
    done
    echo "$kind key: refused at start-up, exit 2 ($(grep -m1 'does not belong' "$tmp/$kind-robot-sim.log" | cut -c1-220)...)"
  done
  ;;

*) echo "security_material.sh: unknown CASE '$case_name'" >&2; exit 2 ;;
esac
echo "security material ($case_name): every check passed"
