# Two network namespaces joined by a veth pair, with private test addresses (sourced by
# tests/integration/two_hosts_netns.sh, device_drives_arms.sh and launch-scripts/bench-two-hosts.sh; needs root).
# netns_pair_up sets ns_in ns_sv if_in if_sv a_in a_sv; netns_pair_down removes everything it made;
# netns_stop_processes stops the caller's processes (array pids) before the namespaces go.
netns_pair_up() {
  local id=$(( $$ % 200 + 20 ))
  ns_in="vpsc-in-$$" ns_sv="vpsc-sv-$$" if_in="vpi$$" if_sv="vps$$"
  a_in="10.213.$id.1" a_sv="10.213.$id.2"
  ip netns add "$ns_in" || return 1
  ip netns add "$ns_sv" || return 1
  ip link add "$if_in" type veth peer name "$if_sv" || return 1
  ip link set "$if_in" netns "$ns_in"
  ip link set "$if_sv" netns "$ns_sv"
  ip -n "$ns_in" addr add "$a_in/24" dev "$if_in"
  ip -n "$ns_sv" addr add "$a_sv/24" dev "$if_sv"
  ip -n "$ns_in" link set lo up
  ip -n "$ns_sv" link set lo up
  ip -n "$ns_in" link set "$if_in" up
  ip -n "$ns_sv" link set "$if_sv" up
}
# SIGTERM to every pid in the caller's array `pids`, up to 10 s each to end, then SIGKILL; then reaps them
# (a process left running would keep its namespace's end of the link busy).
netns_stop_processes() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  wait 2>/dev/null || true
}
netns_pair_down() {
  ip netns del "$ns_in" 2>/dev/null || true  # deleting a namespace deletes its end of the veth pair
  ip netns del "$ns_sv" 2>/dev/null || true
}

# Three namespaces: the two hosts and a relay between them (for link impairment without netem: the relay
# namespace runs tests/tools/udp_impair_relay.py). Sets the variables of netns_pair_up plus ns_rt and
#   relay_for_in  the relay address the input side talks to (it stands for the solver host)
#   relay_for_sv  the relay address the solver side talks to (it stands for the input host)
# Each host advertises the relay address the other side talks to (VPSC_DDS_ADVERTISE), so all DDS traffic
# crosses the relay; the relay forwards relay_for_sv -> a_in and relay_for_in -> a_sv.
netns_relay_up() {
  local id=$(( $$ % 100 + 20 ))
  ns_in="vpsc-in-$$" ns_sv="vpsc-sv-$$" ns_rt="vpsc-rt-$$"
  if_in="vpi$$" if_sv="vps$$"
  a_in="10.214.$id.1" a_sv="10.215.$id.2" relay_for_in="10.214.$id.102" relay_for_sv="10.215.$id.101"
  ip netns add "$ns_in" && ip netns add "$ns_sv" && ip netns add "$ns_rt" || return 1
  ip link add "$if_in" type veth peer name "rti$$" && ip link add "$if_sv" type veth peer name "rts$$" || return 1
  ip link set "$if_in" netns "$ns_in"; ip link set "rti$$" netns "$ns_rt"
  ip link set "$if_sv" netns "$ns_sv"; ip link set "rts$$" netns "$ns_rt"
  ip -n "$ns_in" addr add "$a_in/24" dev "$if_in"
  ip -n "$ns_sv" addr add "$a_sv/24" dev "$if_sv"
  ip -n "$ns_rt" addr add "10.214.$id.254/24" dev "rti$$"
  ip -n "$ns_rt" addr add "$relay_for_in/24" dev "rti$$"
  ip -n "$ns_rt" addr add "10.215.$id.254/24" dev "rts$$"
  ip -n "$ns_rt" addr add "$relay_for_sv/24" dev "rts$$"
  for ns in "$ns_in" "$ns_sv" "$ns_rt"; do ip -n "$ns" link set lo up; done
  ip -n "$ns_in" link set "$if_in" up; ip -n "$ns_sv" link set "$if_sv" up
  ip -n "$ns_rt" link set "rti$$" up; ip -n "$ns_rt" link set "rts$$" up
}
netns_relay_down() {
  netns_pair_down
  ip netns del "$ns_rt" 2>/dev/null || true
}
