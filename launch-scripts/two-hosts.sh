# Shared by solver-host.sh and input-host.sh (sourced): address checks and the run loop.
source "$here/dds-domain.sh"
check_addresses() {
  local a
  for a in "$1" "$2"; do
    [[ "$a" =~ ^([0-9]{1,3}\.){3}[0-9]{1,3}$ ]] || die "--self and --peer need IPv4 addresses, got '${a}'"
  done
  [ "$1" != "$2" ] || die "--self and --peer are the same address ($1)"
  check_domain --domain "$domain" "${security_dir:-}"
  # (Read whole, not piped into grep -q: under pipefail, ip killed by SIGPIPE when grep -q stops early made a
  # valid address look absent now and then.)
  if command -v ip >/dev/null; then
    local addresses
    addresses="$(ip -4 -o addr show)"
    [[ "$addresses" == *" $1/"* ]] ||
      die "--self $1 is not an address of this host (ip -4 addr: $(awk '{print $4}' <<< "$addresses" | paste -sd' '))"
  fi
  export VPSC_DDS_SELF="$1" VPSC_DDS_PEER="$2" VPSC_DOMAIN_ID="$domain"
  if [ -n "${3:-}" ]; then
    [[ "$3" =~ ^([0-9]{1,3}\.){3}[0-9]{1,3}$ ]] || die "--advertise needs an IPv4 address, got '$3'"
    export VPSC_DDS_ADVERTISE="$3"  # the address the peer must send to (a NAT's, or a relay's)
  fi
  export CYCLONEDDS_URI="file://$root/params/dds/two-hosts.xml"
}

# run_host NAME COMPONENTS RECORD [graph.sh start options...]: starts them, waits, stops them. With `sender`
# set (a command), it runs it beside them, its log RUN_DIR/${sender_name:-input-send}.log.
run_host() {
  local name="$1" components="$2" rec="$3"
  shift 3
  mkdir -p "$run_dir"
  recorder="" sender_pid=""  # globals: the EXIT trap runs after this function returned
  stop_all() {
    trap - EXIT INT TERM
    [ -z "$sender_pid" ] || kill -TERM "$sender_pid" 2>/dev/null || true
    "$here/graph.sh" stop --run-dir "$run_dir" >/dev/null || true
    if [ -n "$recorder" ]; then kill -TERM "$recorder" 2>/dev/null || true; wait "$recorder" 2>/dev/null || true; fi
  }
  trap stop_all EXIT
  trap 'exit 130' INT TERM
  if [ "$rec" = 1 ]; then
    local rec_uri="$CYCLONEDDS_URI"
    if [ -n "${security_dir:-}" ]; then  # the recorder as its own identity (reads everything)
      rec_uri="$CYCLONEDDS_URI,file://$(cd "$security_dir" && pwd)/config/vpsc-recorder.xml"
      export VPSC_SECURITY_DIR="$(cd "$security_dir" && pwd)"
    fi
    CYCLONEDDS_URI="$rec_uri" "$root/build/components/vpsc-bag" record --quiet -o "$run_dir/session.mcap" > "$run_dir/bag.log" 2>&1 < /dev/null &
    recorder=$!
  fi
  "$here/graph.sh" start --run-dir "$run_dir" --components "$components" --domain "$domain" \
    --dds-config "$root/params/dds/two-hosts.xml" "$@"
  echo "$name: DDS domain $domain on $VPSC_DDS_SELF, peer $VPSC_DDS_PEER; Ctrl-C stops (logs in $run_dir)"
  [ -z "${after_start:-}" ] || "$after_start"  # e.g. solver-host.sh --console: print the console's URL
  if [ -n "${sender:-}" ]; then
    "${sender[@]}" > "$run_dir/${sender_name:-input-send}.log" 2>&1 < /dev/null &
    sender_pid=$!
  fi
  while "$here/graph.sh" status --run-dir "$run_dir" > /dev/null; do
    if [ -n "$sender_pid" ] && ! kill -0 "$sender_pid" 2>/dev/null; then
      if ! wait "$sender_pid"; then
        # The operator is gone: stop everything (exit non-zero) rather than keep a bridge with nobody behind it.
        echo "$name: vpsc-${sender_name:-input-send} failed:" \
          "$(tail -1 "$run_dir/${sender_name:-input-send}.log"); stopping" >&2
        sender_pid=""
        return 1
      fi
      sender_pid=""
      [ "${until_done:-0}" = 0 ] || { echo "$name: scripted operator done"; return 0; }
    fi
    sleep 0.5 &
    wait $! || true
  done
  echo "$name: a component stopped:" >&2
  "$here/graph.sh" status --run-dir "$run_dir" >&2 || true
  return 1
}
