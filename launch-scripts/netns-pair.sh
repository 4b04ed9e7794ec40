# Two network namespaces joined by a veth pair, with private test addresses (sourced by
# tests/integration/two_hosts_netns.sh and launch-scripts/bench-two-hosts.sh; needs root).
# netns_pair_up sets ns_in ns_sv if_in if_sv a_in a_sv; netns_pair_down removes everything it made.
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
netns_pair_down() {
  ip netns del "$ns_in" 2>/dev/null || true  # deleting a namespace deletes its end of the veth pair
  ip netns del "$ns_sv" 2>/dev/null || true
}
