# Shared by demo.sh and solver-host.sh (sourced): the operator console's address, its TLS material and its
# flags for graph.sh (docs/components/console.md).
#   console_parse OPTION SPEC    SPEC = [ADDRESS:]PORT (PORT alone keeps 127.0.0.1): sets console_address and
#                                console_port, or dies naming OPTION
#   console_prepare              makes or reuses the HTTPS certificate in console_tls_dir (security.sh tls;
#                                remade when a host the browser may use is missing or it expires within a
#                                day; the CA stays, so a browser that trusts it keeps trusting) and exports
#                                what graph.sh gives vpsc-console (VPSC_CONSOLE_*; the token kept in
#                                console_token_file survives restarts)
#   console_url RUN_DIR          waits (30 s at most) for the URL vpsc-console prints and echoes it
# Needs $here (launch-scripts/) and die().
console_config_dir="${XDG_CONFIG_HOME:-$HOME/.config}/vpsc"
console_tls_dir="$console_config_dir/console-tls"
console_token_file="$console_config_dir/console.token"

console_parse() {  # $1 the option's name, $2 [ADDRESS:]PORT
  local spec="$2"
  if [[ "$spec" == *:* ]]; then console_address="${spec%:*}" console_port="${spec##*:}";
  else console_address="127.0.0.1" console_port="$spec"; fi
  if ! [[ "$console_port" =~ ^[0-9]{1,5}$ ]] || [ "$((10#$console_port))" -lt 1 ] || [ "$((10#$console_port))" -gt 65535 ]; then
    die "$1: expected [ADDRESS:]PORT with PORT in [1, 65535] (e.g. 8443 or 0.0.0.0:8443), got '$spec'"
  fi
  [[ "$console_address" =~ ^([0-9]{1,3}\.){3}[0-9]{1,3}$ ]] ||
    die "$1: expected an IPv4 ADDRESS (127.0.0.1: this host only, 0.0.0.0: every interface), got '$console_address' in '$spec'"
  console_port=$((10#$console_port))
}

console_prepare() {
  # The names a browser may open it by: the loopback ones, and the address (every interface: this host's
  # name and addresses) when it is not loopback.
  local hosts="127.0.0.1,localhost" h missing=""
  case "$console_address" in
    127.*) ;;
    0.0.0.0)
      hosts+=",$(hostname)"
      for h in $(hostname -I 2>/dev/null); do [[ "$h" == *:* ]] || [[ "$h" == 127.* ]] || hosts+=",$h"; done ;;
    *) hosts+=",$console_address" ;;
  esac
  local cert="$console_tls_dir/tls/console.pem" key="$console_tls_dir/tls/console.key.pem"
  if [ -f "$cert" ] && [ -f "$key" ] && openssl x509 -in "$cert" -noout -checkend 86400 > /dev/null 2>&1; then
    local sans
    sans="$(openssl x509 -in "$cert" -noout -ext subjectAltName 2>/dev/null | tail -n +2 | tr -d ' ')"
    for h in ${hosts//,/ }; do
      [[ ",$sans," == *",DNS:$h,"* ]] || [[ ",$sans," == *",IPAddress:$h,"* ]] || missing+=" $h"
    done
  else
    missing=" (no valid certificate)"
  fi
  if [ -n "$missing" ]; then
    mkdir -p "$console_tls_dir"
    chmod 700 "$console_config_dir" "$console_tls_dir" 2>/dev/null || true
    "$here/security.sh" tls --dir "$console_tls_dir" --hosts "$hosts" --force > /dev/null ||
      die "could not make the console's certificate (launch-scripts/security.sh tls --dir $console_tls_dir --hosts $hosts)"
    echo "$(basename "$0"): made the console's HTTPS certificate for $hosts (missing before:$missing)"
  fi
  export VPSC_CONSOLE_ADDRESS="$console_address" VPSC_CONSOLE_PORT="$console_port"
  export VPSC_CONSOLE_TLS_CERT="$cert" VPSC_CONSOLE_TLS_KEY="$key" VPSC_CONSOLE_TOKEN_FILE="$console_token_file"
}

console_url() {  # $1 the run folder graph.sh started vpsc-console in
  local url="" _
  for _ in $(seq 300); do
    url="$(sed -n 's/^vpsc-console: open //p' "$1/console.log" 2>/dev/null | tail -1)"
    [ -z "$url" ] || break
    kill -0 "$(cat "$1/console.pid" 2>/dev/null)" 2>/dev/null || break
    sleep 0.1
  done
  [ -n "$url" ] || { tail -n 5 "$1/console.log" >&2; die "vpsc-console printed no URL (log: $1/console.log)"; }
  echo "$url"
}
