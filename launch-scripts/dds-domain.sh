# Sourced by the launch scripts: the one check of a DDS domain id given to them, the same ranges as
# VPSC_DOMAIN_ID in the components (components/runtime/dds.cpp;
# docs/deployment.md#environment-domains-and-configs): 0-232 with Cyclone DDS 0.10's default port mapping
# (domain 233's ports would be above 65535), 0-230 with DDS Security (Cyclone's security plugin refuses a
# governance document that names a higher domain).
# check_domain FLAG VALUE [SECURITY]: exits through the caller's die() unless VALUE is valid (digits only,
# leading zeros in any number); SECURITY non-empty: DDS Security is on.
check_domain() {
  local flag="$1" value="$2" security="${3:-}"
  # Without its leading zeros ("" for 0): at most 3 digits, so $(( )) cannot overflow.
  local significant="${value#"${value%%[!0]*}"}" max=232
  [ -n "$security" ] && max=230
  if [[ "$value" =~ ^[0-9]+$ ]] && [ "${#significant}" -le 3 ] && [ "$((10#${significant:-0}))" -le "$max" ]; then
    return 0
  fi
  if [ -n "$security" ]; then
    die "$flag: expected a DDS domain id in [0, 230] with --security (DDS Security cannot use a higher domain, [0, 232] without), got '$value'"
  else
    die "$flag: expected a DDS domain id in [0, 232] (with --security [0, 230]), got '$value'"
  fi
}
