#!/usr/bin/env bash
# vpsc-console from the command line, and the certificate it serves (launch-scripts/security.sh tls), one
# ctest per CASE (tests/cli/CMakeLists.txt). Each prints what it saw; the ctest's PASS regex judges.
#   tests/cli/console_check.sh BIN_DIR CASE [PORT]     (DDS domain from VPSC_DOMAIN_ID: 170-171)
# CASEs:
#   tls-hosts         security.sh tls refuses bad --hosts (each named), --days over 825 and an existing
#                     certificate without --force; a good list gives every host as a subjectAltName
#                     (openssl x509 -text), serverAuth, EC P-256, ecdsa-with-SHA256, a chain the console's CA
#                     (tls/ca.pem) verifies, a key readable by its owner only; with `create`'s DDS Security
#                     material in DIR the console still gets its own CA, never the DDS one
#   tls-ca            the console's CA: critical nameConstraints permitting only the loopback, private and
#                     link-local ranges and the local names (+ the given one-label host), valid 3 years at
#                     most, its key 0600; public addresses and names refused (named); kept by --force while
#                     it covers the hosts
#   server-cert       the console refuses to serve the CA's own certificate (a CA) and a certificate
#                     without serverAuth: exit 2 naming the file
#   no-certificate    no certificate or key given: exit 2 saying how to make them
#   missing-certificate  a certificate file that does not exist: exit 2 naming it
#   port-in-use       a second console on the port of a running one: exit 2 naming the address
#   https-token       over HTTPS (curl --cacert): / without the token 401 naming the printed URL, with it 200
#                     and the cookie, an asset with the cookie 200 (the committed file byte for byte), POST
#                     405, a plain-HTTP request on the port gets no page; SIGTERM ends it with 0
#   token-file        --token-file: made 0600, the same token after a restart; a file others may read, and
#                     one that is no token, are refused (exit 2) naming it
set -euo pipefail
bin="${1:?usage: console_check.sh BIN_DIR CASE [PORT]}"
case_name="${2:?usage: console_check.sh BIN_DIR CASE [PORT]}"
port="${3:-18870}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tmp="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2> /dev/null || true; wait "$p" 2> /dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
export CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"
params="$root/params/nodes/console.yaml"
tls() { "$root/launch-scripts/security.sh" tls "$@"; }
material() { tls --dir "$tmp/m" --hosts 127.0.0.1,localhost > /dev/null; }
# Starts a console on $port with the material (extra flags: "$@"); sets $console, $log; waits until it
# printed its URL (60 s at most, a busy machine); prints the log and fails if it ended first.
start_console() {
  log="$tmp/console-$port-${#pids[@]}.log"
  "$bin/vpsc-console" --params "$params" --port "$port" --tls-cert "$tmp/m/tls/console.pem" \
    --tls-key "$tmp/m/tls/console.key.pem" "$@" > "$log.out" 2> "$log" &
  console=$!
  pids+=("$console")
  for _ in $(seq 600); do
    grep -q '^vpsc-console: open ' "$log.out" && return 0
    kill -0 "$console" 2> /dev/null || break
    sleep 0.1
  done
  cat "$log" "$log.out"
  echo "the console did not start"
  exit 1
}
stop_console() {
  local rc=0
  kill -TERM "$console"
  wait "$console" || rc=$?
  pids=("${pids[@]/$console}")
  echo "console: exit status $rc"
}
url() { sed -n 's/^vpsc-console: open //p' "$log.out"; }

case "$case_name" in
tls-hosts)
  for bad in 10.0.0.256 01.2.3.4 bad_name '*.lan' -lead.example ''; do
    rc=0; out="$(tls --dir "$tmp/bad" --hosts "127.0.0.1,$bad" 2>&1)" || rc=$?
    echo "hosts '127.0.0.1,$bad': exit $rc: $out"
  done
  rc=0; out="$(tls --dir "$tmp/bad" --hosts 127.0.0.1 --days 826 2>&1)" || rc=$?
  echo "days 826: exit $rc: $out"
  tls --dir "$tmp/m" --hosts 127.0.0.1,localhost,192.168.10.2,solver-laptop.lan,::1 > /dev/null
  openssl x509 -in "$tmp/m/tls/console.pem" -noout -text | grep -A1 -E 'Subject Alternative Name|Extended Key Usage' |
    grep -v -e '^--' | sed 's/^ *//'
  openssl x509 -in "$tmp/m/tls/console.pem" -noout -text | grep -m1 -o 'ecdsa-with-SHA256'
  openssl x509 -in "$tmp/m/tls/console.pem" -noout -text | grep -o 'NIST CURVE: P-256'
  echo "certificates in console.pem: $(grep -c 'BEGIN CERTIFICATE' "$tmp/m/tls/console.pem")"
  openssl verify -CAfile "$tmp/m/tls/ca.pem" "$tmp/m/tls/console.pem"
  echo "key mode: $(stat -c %a "$tmp/m/tls/console.key.pem")"
  rc=0; out="$(tls --dir "$tmp/m" --hosts 127.0.0.1 2>&1)" || rc=$?
  echo "again without --force: exit $rc: $out"
  # Beside the DDS Security material (security.sh create): the console's own CA signs it, not the DDS CA.
  "$root/launch-scripts/security.sh" create --dir "$tmp/dds" --days 2 > /dev/null
  dds_ca_before="$(md5sum < "$tmp/dds/ca/ca.pem")"
  tls --dir "$tmp/dds" --hosts 127.0.0.1 > /dev/null
  echo "issuer beside create's CA: $(openssl x509 -in "$tmp/dds/tls/console.pem" -noout -issuer)"
  openssl verify -CAfile "$tmp/dds/tls/ca.pem" "$tmp/dds/tls/console.pem"
  openssl verify -CAfile "$tmp/dds/ca/ca.pem" "$tmp/dds/tls/console.pem" > /dev/null 2>&1 &&
    echo "the DDS CA verifies it" || echo "the DDS CA does not verify it"
  [ "$dds_ca_before" = "$(md5sum < "$tmp/dds/ca/ca.pem")" ] && echo "the DDS CA untouched"
  ;;
tls-ca)
  tls --dir "$tmp/m" --hosts 127.0.0.1,localhost,solver-laptop,10.1.2.3 > /dev/null
  openssl x509 -in "$tmp/m/tls/ca.pem" -noout -ext basicConstraints,nameConstraints | sed 's/^ *//'
  not_before="$(date -d "$(openssl x509 -in "$tmp/m/tls/ca.pem" -noout -startdate | cut -d= -f2)" +%s)"
  not_after="$(date -d "$(openssl x509 -in "$tmp/m/tls/ca.pem" -noout -enddate | cut -d= -f2)" +%s)"
  echo "CA valid $(( (not_after - not_before) / 86400 )) days"
  echo "CA key mode: $(stat -c %a "$tmp/m/tls/ca.key.pem")"
  openssl verify -CAfile "$tmp/m/tls/ca.pem" "$tmp/m/tls/console.pem"
  # A certificate for a public name, signed with the CA's key outside security.sh: the CA's constraints
  # make every verifier refuse it -- what the constraints are for, should the key leak.
  openssl ecparam -name prime256v1 -genkey -noout -out "$tmp/evil.key.pem"
  openssl req -new -key "$tmp/evil.key.pem" -subj "/CN=bank.example" -out "$tmp/evil.csr" 2> /dev/null
  printf 'subjectAltName=DNS:bank.example,IP:8.8.8.8\nextendedKeyUsage=serverAuth\n' > "$tmp/evil.ext"
  openssl x509 -req -in "$tmp/evil.csr" -CA "$tmp/m/tls/ca.pem" -CAkey "$tmp/m/tls/ca.key.pem" -CAcreateserial \
    -CAserial "$tmp/evil.srl" -days 2 -sha256 -extfile "$tmp/evil.ext" -out "$tmp/evil.pem" 2> /dev/null
  rc=0; out="$(openssl verify -CAfile "$tmp/m/tls/ca.pem" "$tmp/evil.pem" 2>&1)" || rc=$?
  echo "a public name signed by the CA: verify exit $rc: $(grep -o -m1 'permitted subtree violation' <<< "$out" || echo "$out")"
  for bad in 8.8.8.8 172.32.0.1 2001:db8::1 bank.example; do
    rc=0; out="$(tls --dir "$tmp/m" --hosts "127.0.0.1,$bad" --force 2>&1)" || rc=$?
    echo "host $bad: exit $rc: $out"
  done
  before="$(md5sum < "$tmp/m/tls/ca.pem")"
  tls --dir "$tmp/m" --hosts 127.0.0.1,192.168.7.7 --force > /dev/null
  [ "$before" = "$(md5sum < "$tmp/m/tls/ca.pem")" ] && echo "--force kept the CA" || echo "--force made a new CA"
  ;;
server-cert)
  material
  for which in ca no-server-auth; do
    if [ $which = ca ]; then cert="$tmp/m/tls/ca.pem" key="$tmp/m/tls/ca.key.pem"
    else
      cert="$tmp/client.pem" key="$tmp/m/tls/console.key.pem"
      openssl req -new -key "$key" -subj "/CN=vpsc-console" -out "$tmp/client.csr" 2> /dev/null
      printf 'subjectAltName=IP:127.0.0.1\nbasicConstraints=CA:FALSE\nextendedKeyUsage=clientAuth\n' > "$tmp/client.ext"
      openssl x509 -req -in "$tmp/client.csr" -CA "$tmp/m/tls/ca.pem" -CAkey "$tmp/m/tls/ca.key.pem" \
        -CAcreateserial -CAserial "$tmp/client.srl" -days 2 -sha256 -extfile "$tmp/client.ext" -out "$cert" 2> /dev/null
    fi
    rc=0
    "$bin/vpsc-console" --params "$params" --port "$port" --tls-cert "$cert" --tls-key "$key" > /dev/null \
      2> "$tmp/err" || rc=$?
    cat "$tmp/err"; echo "$which: exit status $rc"
  done
  ;;
no-certificate)
  rc=0; "$bin/vpsc-console" --params "$params" --port "$port" > /dev/null 2> "$tmp/err" || rc=$?
  cat "$tmp/err"; echo "exit status $rc"
  ;;
missing-certificate)
  material
  rc=0
  "$bin/vpsc-console" --params "$params" --port "$port" --tls-cert "$tmp/m/tls/no-such.pem" \
    --tls-key "$tmp/m/tls/console.key.pem" > /dev/null 2> "$tmp/err" || rc=$?
  cat "$tmp/err"; echo "exit status $rc"
  ;;
port-in-use)
  material
  start_console
  rc=0
  "$bin/vpsc-console" --params "$params" --port "$port" --tls-cert "$tmp/m/tls/console.pem" \
    --tls-key "$tmp/m/tls/console.key.pem" > /dev/null 2> "$tmp/err" || rc=$?
  cat "$tmp/err"; echo "second console: exit status $rc"
  stop_console
  ;;
https-token)
  material
  start_console
  page="$(url)"
  echo "printed: $page"
  token="${page##*token=}"
  c=(curl -sS --max-time 20 --cacert "$tmp/m/tls/ca.pem")
  echo "without token: $("${c[@]}" -o "$tmp/body" -w '%{http_code}' "https://127.0.0.1:$port/")"
  grep -o 'https://HOST:PORT/?token=[^<" ]*\|vpsc-console printed' "$tmp/body" | head -1 || true
  echo "wrong token: $("${c[@]}" -o /dev/null -w '%{http_code}' "https://127.0.0.1:$port/?token=0123456789abcdef0123456789abcdef")"
  echo "with token: $("${c[@]}" -D "$tmp/headers" -o "$tmp/page" -w '%{http_code}' "$page")"
  grep -i -o '^set-cookie: vpsc_console_token=[0-9a-f]*; Path=/; Secure; HttpOnly; SameSite=Strict' "$tmp/headers"
  grep -q -i '<html' "$tmp/page" && echo "the page is HTML"
  echo "asset with the cookie: $("${c[@]}" -o /dev/null -w '%{http_code}' -H "Cookie: vpsc_console_token=$token" "https://localhost:$port/console.js")"
  echo "asset without: $("${c[@]}" -o /dev/null -w '%{http_code}' "https://localhost:$port/console.js")"
  # The page compiled in is the committed one, byte for byte (components/vpsc-console/embed_web.cmake).
  for f in index.html console.js packet.js console.css favicon.svg; do
    "${c[@]}" -o "$tmp/served" -H "Cookie: vpsc_console_token=$token" "https://127.0.0.1:$port/$f"
    cmp -s "$tmp/served" "$root/components/vpsc-console/web/$f" && echo "served $f as committed" || echo "served $f DIFFERS"
  done
  echo "POST: $("${c[@]}" -o /dev/null -w '%{http_code}' -X POST "$page")"
  # TLS only: a plain HTTP request on the port gets no page.
  plain="$(curl -s --max-time 10 -o /dev/null -w '%{http_code}' "http://127.0.0.1:$port/?token=$token" || true)"
  echo "plain http: ${plain:-none}"
  stop_console
  ;;
token-file)
  material
  start_console --token-file "$tmp/token"
  first="$(url)"
  stop_console
  echo "token file mode: $(stat -c %a "$tmp/token")"
  start_console --token-file "$tmp/token"
  second="$(url)"
  stop_console
  [ "$first" = "$second" ] && echo "the same token after a restart" || echo "a different token: $first then $second"
  chmod 644 "$tmp/token"
  rc=0; "$bin/vpsc-console" --params "$params" --port "$port" --tls-cert "$tmp/m/tls/console.pem" \
    --tls-key "$tmp/m/tls/console.key.pem" --token-file "$tmp/token" > /dev/null 2> "$tmp/err" || rc=$?
  cat "$tmp/err"; echo "readable by others: exit status $rc"
  echo "not-a-token" > "$tmp/token2"; chmod 600 "$tmp/token2"
  rc=0; "$bin/vpsc-console" --params "$params" --port "$port" --tls-cert "$tmp/m/tls/console.pem" \
    --tls-key "$tmp/m/tls/console.key.pem" --token-file "$tmp/token2" > /dev/null 2> "$tmp/err" || rc=$?
  cat "$tmp/err"; echo "not a token: exit status $rc"
  ;;
*) echo "console_check.sh: unknown case '$case_name'" >&2; exit 2 ;;
esac
