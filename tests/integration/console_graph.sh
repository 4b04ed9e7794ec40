# Sourced by the console's browser tests (console_check.sh) and its benchmark (launch-scripts/bench-console.sh):
# starts the simulated box graph with the rendered camera on a private domain and vpsc-console on 127.0.0.1:PORT
# over HTTPS with a certificate made in the test's folder by `security.sh tls`, and stops every process it
# started on exit. No scripted operator: the browser is the operator. Before sourcing, set: root, bin
# (BUILD_DIR/components), domain, port, tmp (a fresh folder), name (the script's name for messages);
# optionally graph_params_dir (graph.sh --params-dir; default params/).
#   console_start_graph   the graph (graph.sh), the TLS material, then the console; console_pid is set, and
#                         cert (the console's certificate), ca (the CA's), token_file
#   console_wait_ready    waits (60 s) for the console's own "vpsc-console: open https://127.0.0.1:PORT/?token=T"
#                         stdout line (printed once it listens) with its process alive -- never "the port
#                         accepts", which a foreign server on the port would pass; token is set (from that
#                         line; it must agree with the token file). A console that exited fails at once with
#                         its log's last lines.
export CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"
export VPSC_DOMAIN_ID="$domain"
pair="$root/params/pairs/ur5_sawyer.yaml"
scene="$root/params/scenes/box.yaml"
graph_params_dir="${graph_params_dir:-$root/params}"
console_pid=""
console_cleanup() {
  [ -z "$console_pid" ] || kill -TERM "$console_pid" 2>/dev/null || true
  "$root/launch-scripts/graph.sh" stop --run-dir "$tmp/graph" >/dev/null 2>&1 || true
  [ -z "$console_pid" ] || wait "$console_pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap console_cleanup EXIT

console_start_graph() {
  [ -x "$bin/vpsc-console" ] || { echo "$name: FAILED: no $bin/vpsc-console (build it)"; exit 1; }
  # A port another program holds would make the console exit: say so instead of a vague failure.
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
    echo "$name: FAILED: port $port on 127.0.0.1 is already in use (another test or program)"; exit 1
  fi
  # The console's certificate from a CA made here (never the project's real one), for 127.0.0.1.
  if ! "$root/launch-scripts/security.sh" tls --dir "$tmp/security" --hosts 127.0.0.1,localhost > "$tmp/tls.log" 2>&1; then
    echo "$name: FAILED: security.sh tls:"; tail -n 20 "$tmp/tls.log"; exit 1
  fi
  cert="$tmp/security/tls/console.pem"
  key="$tmp/security/tls/console.key.pem"
  ca=""
  for f in "$tmp/security/tls/ca.pem" "$tmp/security/ca.pem" "$tmp/security/ca/ca.pem" "$tmp/security/ca/ca.crt"; do
    [ -f "$f" ] && { ca="$f"; break; }
  done
  [ -f "$cert" ] && [ -f "$key" ] && [ -n "$ca" ] || {
    echo "$name: FAILED: security.sh tls made no $cert, $key and CA certificate:"; find "$tmp/security" -type f; exit 1; }
  "$root/launch-scripts/graph.sh" start --run-dir "$tmp/graph" --domain "$domain" --params-dir "$graph_params_dir" \
    --components robot-sim,safety-gate,solver,arbiter,visibility,input-mapper,camera-sim > /dev/null
  token_file="$tmp/console.token"
  "$bin/vpsc-console" --params "$graph_params_dir/nodes/console.yaml" --pair "$pair" --port "$port" \
    --tls-cert "$cert" --tls-key "$key" --token-file "$token_file" > "$tmp/console.out" 2> "$tmp/console.log" < /dev/null &
  console_pid=$!
}

console_wait_ready() {
  local line="" url_prefix="https://127.0.0.1:$port/?token="
  for _ in $(seq 600); do
    kill -0 "$console_pid" 2>/dev/null || console_exited "vpsc-console exited before it was ready"
    line="$(sed -n 's/^vpsc-console: open //p' "$tmp/console.out" | head -n 1)"
    [ -z "$line" ] || break
    sleep 0.1
  done
  [ -n "$line" ] || console_exited "vpsc-console printed no 'vpsc-console: open' line within 60 s"
  case "$line" in
    "$url_prefix"*) token="${line#"$url_prefix"}" ;;
    *) console_exited "vpsc-console opened '$line', expected ${url_prefix}TOKEN" ;;
  esac
  [[ "$token" =~ ^[0-9a-f]{32}$ ]] || console_exited "vpsc-console's token '$token' is not 32 lowercase hex digits"
  [ "$token" = "$(tr -d '\n' < "$token_file" 2>/dev/null)" ] ||
    console_exited "vpsc-console's printed token differs from its token file $token_file"
  # Alive after the line too (it printed, then failed?): the checks must talk to this process.
  kill -0 "$console_pid" 2>/dev/null || console_exited "vpsc-console exited right after it opened"
}

# Fails the test with why ($1) and the console's last output lines.
console_exited() {
  echo "$name: FAILED: $1:"
  tail -n 20 "$tmp/console.log"; tail -n 5 "$tmp/console.out"
  exit 1
}

# On a failed check: the console's last log lines and the graph's state, for the reader of the test log.
console_report_failure() {
  echo "--- vpsc-console log (last 30 lines):"; tail -n 30 "$tmp/console.log" || true
  echo "--- vpsc-console stdout:"; tail -n 5 "$tmp/console.out" || true
  "$root/launch-scripts/graph.sh" status --run-dir "$tmp/graph" 2>&1 | tail -n 20 || true
}
