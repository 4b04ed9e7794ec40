# Shared by demo.sh and solver-host.sh (sourced): the operator console's address, its TLS material and its
# flags for graph.sh (docs/components/console.md).
#   console_parse OPTION SPEC    SPEC = [ADDRESS:]PORT (PORT alone keeps 127.0.0.1): sets console_address and
#                                console_port, or dies naming OPTION
#   console_prepare              makes or reuses the HTTPS certificate in console_tls_dir (security.sh tls;
#                                remade when a host the browser may use is missing or it expires within a
#                                day; the console's CA console_ca = console_tls_dir/tls/ca.pem stays while it
#                                covers the hosts, so a browser that trusts it keeps trusting) and exports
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
  # Dotted IPv4, each of the four numbers 0-255 without leading zeros (checked here, before any material).
  local octet='(25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])'
  [[ "$console_address" =~ ^$octet(\.$octet){3}$ ]] ||
    die "$1: expected an IPv4 ADDRESS, four numbers 0-255 (127.0.0.1: this host only, 0.0.0.0: every interface), got '$console_address' in '$spec'"
  console_port=$((10#$console_port))
}

console_prepare() {
  # The names a browser may open it by: the loopback ones, and the address (every interface: this host's
  # name and addresses) when it is not loopback.
  # The console's CA vouches only for local names (security.sh tls): on every interface, this host's short
  # name and its private addresses (a public one is left out, said so).
  local hosts="127.0.0.1,localhost" h missing="" short
  case "$console_address" in
    127.*) ;;
    0.0.0.0)
      short="$(hostname -s 2>/dev/null || true)"
      [[ ! "$short" =~ ^[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?$ ]] || [ "$short" = localhost ] || hosts+=",$short"
      for h in $(hostname -I 2>/dev/null); do
        [[ "$h" == *:* ]] || [[ "$h" == 127.* ]] && continue
        if [[ "$h" =~ ^(10\.|192\.168\.|169\.254\.|172\.(1[6-9]|2[0-9]|3[01])\.) ]]; then hosts+=",$h"
        else echo "$(basename "$0"): $h is a public address: the console's certificate leaves it out (open the console by a private address)" >&2
        fi
      done ;;
    *) hosts+=",$console_address" ;;
  esac
  local cert="$console_tls_dir/tls/console.pem" key="$console_tls_dir/tls/console.key.pem"
  console_ca="$console_tls_dir/tls/ca.pem"
  # Reused only when signed by the console's own CA (tls/ca.pem, with nameConstraints: older material was
  # signed by a CA without them, ca/ca.pem) and valid for another day.
  if [ -f "$cert" ] && [ -f "$key" ] && openssl x509 -in "$cert" -noout -checkend 86400 > /dev/null 2>&1 &&
     openssl x509 -in "$console_ca" -noout -ext nameConstraints 2>/dev/null | grep -q Permitted &&
     openssl verify -CAfile "$console_ca" "$cert" > /dev/null 2>&1; then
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
