#!/usr/bin/env bash
# DDS Security for the vpsc graph (README "Security"): creates, with openssl, a certificate authority, one
# identity (certificate + private key) per component, the governance document (authenticated, encrypted
# discovery, liveliness and topic data; no unauthenticated participants) and the permissions document (per
# identity: which topics it may publish and subscribe), both signed by the CA, and per identity the Cyclone
# DDS config fragment that loads the security plugins with them.
#   launch-scripts/security.sh create --dir DIR [--days N] [--force]
#   --dir DIR   where to write: ca/, identities/NAME.{pem,key.pem}, governance.{xml,p7s},
#               permissions.{xml,p7s}, config/NAME.xml (one per identity)
#   --days N    validity of the certificates and permissions (default 365)
# Identities: the components (vpsc-input-bridge, vpsc-operator-sim, vpsc-input-mapper, vpsc-visibility,
# vpsc-arbiter, vpsc-solver, vpsc-safety-gate, vpsc-robot-sim, vpsc-camera-sim, vpsc-camera-capture,
# vpsc-monitor) plus vpsc-recorder (vpsc-bag record: reads everything, writes nothing), vpsc-console
# (vpsc-safety-gate --send-reset) and vpsc-bench (vpsc-bench-latency's probe).
# A component runs with VPSC_SECURITY_DIR=DIR and CYCLONEDDS_URI="file://<network config>,
# file://DIR/config/NAME.xml"; graph.sh --security DIR does that for every component it starts. The CA's private key (ca/ca.key.pem) signs
# everything: keep it off the robots' network; each host needs only ca/ca.pem, its own identities and the
# two signed documents.
set -euo pipefail
die() { echo "security.sh: $*" >&2; exit 2; }
[ $# -ge 1 ] || { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
cmd="$1"; shift
[ "$cmd" = create ] || { [ "$cmd" = -h ] || [ "$cmd" = --help ] && { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0; }; die "unknown command '$cmd' (create)"; }
dir="" days=365 force=0
while [ $# -gt 0 ]; do
  case "$1" in
    --dir) dir="${2:?--dir needs a folder}"; shift 2 ;;
    --days) [[ "${2-}" =~ ^[1-9][0-9]*$ ]] || die "--days: expected a positive whole number, got '${2-}'"; days="$2"; shift 2 ;;
    --force) force=1; shift ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[ -n "$dir" ] || die "--dir DIR is required"
command -v openssl > /dev/null || die "openssl is not installed (apt-get install openssl)"
if [ -e "$dir/ca/ca.pem" ] && [ $force = 0 ]; then
  die "$dir already holds a CA (ca/ca.pem): use another --dir, or --force to replace everything in it"
fi

# The plugins ship with Debian's Cyclone DDS outside the linker's path: found here, named by full path.
plugin_dir=""
for d in /usr/lib/*/libddsc0debian /usr/lib/*-linux-gnu /usr/lib /usr/local/lib; do
  if [ -f "$d/libdds_security_auth.so" ]; then plugin_dir="$d"; break; fi
done
[ -n "$plugin_dir" ] || die "the Cyclone DDS security plugins (libdds_security_auth.so) are not installed (libddsc0debian)"

mkdir -p "$dir/ca" "$dir/identities" "$dir/config"
dir="$(cd "$dir" && pwd)"
now_utc="$(date -u +%Y-%m-%dT%H:%M:%S)"
until_utc="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"

# ---- the CA ----
openssl ecparam -name prime256v1 -genkey -noout -out "$dir/ca/ca.key.pem" 2> /dev/null
chmod 600 "$dir/ca/ca.key.pem"
openssl req -x509 -new -key "$dir/ca/ca.key.pem" -sha256 -days "$days" -subj "/O=vpsc/CN=vpsc CA" \
  -out "$dir/ca/ca.pem" 2> /dev/null

# ---- who may do what: identity -> topics it publishes / subscribes (DDS topic names, fnmatch patterns) ----
declare -A pub sub
all="vpsc/*"
pub[vpsc-input-bridge]="vpsc/operator_input vpsc/component_status";       sub[vpsc-input-bridge]=""
pub[vpsc-operator-sim]="vpsc/operator_input vpsc/component_status";       sub[vpsc-operator-sim]="vpsc/ee_goal"
pub[vpsc-input-mapper]="vpsc/ee_goal vpsc/camera_nudge vpsc/exploration vpsc/component_status"
sub[vpsc-input-mapper]="vpsc/operator_input vpsc/joint_states"
pub[vpsc-visibility]="vpsc/visibility vpsc/marker_detection vpsc/component_status"
sub[vpsc-visibility]="vpsc/joint_states vpsc/camera/image"
pub[vpsc-arbiter]="vpsc/viewpoint_goal vpsc/mode vpsc/steps vpsc/component_status"
sub[vpsc-arbiter]="vpsc/visibility vpsc/camera_nudge vpsc/exploration vpsc/joint_states"
pub[vpsc-solver]="vpsc/joint_commands vpsc/camera_pose vpsc/solver_status vpsc/steps vpsc/component_status"
sub[vpsc-solver]="vpsc/ee_goal vpsc/viewpoint_goal vpsc/joint_states vpsc/safety_status"
pub[vpsc-safety-gate]="vpsc/safe_joint_commands vpsc/safety_status vpsc/component_status"
sub[vpsc-safety-gate]="vpsc/joint_commands vpsc/joint_states vpsc/safety_reset"
pub[vpsc-robot-sim]="vpsc/joint_states vpsc/component_status";             sub[vpsc-robot-sim]="vpsc/safe_joint_commands"
pub[vpsc-camera-sim]="vpsc/camera/image vpsc/component_status"
sub[vpsc-camera-sim]="vpsc/joint_states vpsc/viewpoint_goal vpsc/visibility vpsc/mode"
pub[vpsc-camera-capture]="vpsc/camera/image vpsc/component_status";       sub[vpsc-camera-capture]=""
pub[vpsc-monitor]="";                                                       sub[vpsc-monitor]="$all"
pub[vpsc-recorder]="";                                                      sub[vpsc-recorder]="$all"
pub[vpsc-console]="vpsc/safety_reset";                                      sub[vpsc-console]="vpsc/safety_status"
pub[vpsc-bench]="vpsc/operator_input vpsc_bench/*"
sub[vpsc-bench]="vpsc/ee_goal vpsc/joint_commands vpsc/safe_joint_commands vpsc/solver_status vpsc_bench/*"
identities=(vpsc-input-bridge vpsc-operator-sim vpsc-input-mapper vpsc-visibility vpsc-arbiter vpsc-solver
            vpsc-safety-gate vpsc-robot-sim vpsc-camera-sim vpsc-camera-capture vpsc-monitor vpsc-recorder
            vpsc-console vpsc-bench)

topics_xml() {  # $1: space-separated topic patterns
  local t
  echo "            <topics>"
  for t in $1; do echo "              <topic>$t</topic>"; done
  echo "            </topics>"
}

# ---- identities: one key + certificate (signed by the CA) per identity ----
for id in "${identities[@]}"; do
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/identities/$id.key.pem" 2> /dev/null
  chmod 600 "$dir/identities/$id.key.pem"
  openssl req -new -key "$dir/identities/$id.key.pem" -subj "/O=vpsc/CN=$id" -out "$dir/identities/$id.csr" 2> /dev/null
  openssl x509 -req -in "$dir/identities/$id.csr" -CA "$dir/ca/ca.pem" -CAkey "$dir/ca/ca.key.pem" \
    -CAcreateserial -days "$days" -sha256 -out "$dir/identities/$id.pem" 2> /dev/null
  rm -f "$dir/identities/$id.csr"
done

# ---- governance: every domain protected ----
cat > "$dir/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML

# ---- permissions: one grant per identity, default DENY ----
{
  cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
XML
  for id in "${identities[@]}"; do
    echo "    <grant name=\"$id\">"
    echo "      <subject_name>CN=$id,O=vpsc</subject_name>"
    echo "      <validity><not_before>$now_utc</not_before><not_after>$until_utc</not_after></validity>"
    if [ -n "${pub[$id]}${sub[$id]}" ]; then
      echo "      <allow_rule>"
      echo "        <domains><id_range><min>0</min><max>230</max></id_range></domains>"
      if [ -n "${pub[$id]}" ]; then echo "        <publish>"; topics_xml "${pub[$id]}"; echo "        </publish>"; fi
      if [ -n "${sub[$id]}" ]; then echo "        <subscribe>"; topics_xml "${sub[$id]}"; echo "        </subscribe>"; fi
      echo "      </allow_rule>"
    fi
    echo "      <default>DENY</default>"
    echo "    </grant>"
  done
  echo "  </permissions>"
  echo "</dds>"
} > "$dir/permissions.xml"

for doc in governance permissions; do
  openssl smime -sign -in "$dir/$doc.xml" -text -out "$dir/$doc.p7s" -signer "$dir/ca/ca.pem" \
    -inkey "$dir/ca/ca.key.pem" 2> /dev/null
done

# ---- per identity: the Cyclone DDS config fragment (merged after the network config) ----
for id in "${identities[@]}"; do
  cat > "$dir/config/$id.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- DDS Security for identity $id (made by launch-scripts/security.sh). Use after the network config, with
     VPSC_SECURITY_DIR set to the folder holding ca/, identities/ and the signed documents (so the folder can
     be copied to another host): VPSC_SECURITY_DIR=DIR
     CYCLONEDDS_URI="file://\$PWD/params/dds/loopback.xml,file://DIR/config/$id.xml". The plugin paths are
     Debian's; elsewhere (Windows: dds_security_auth.dll ...) edit the three Library paths. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <Security>
      <Authentication>
        <Library path="$plugin_dir/libdds_security_auth.so" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:\${VPSC_SECURITY_DIR}/ca/ca.pem</IdentityCA>
        <IdentityCertificate>file:\${VPSC_SECURITY_DIR}/identities/$id.pem</IdentityCertificate>
        <PrivateKey>file:\${VPSC_SECURITY_DIR}/identities/$id.key.pem</PrivateKey>
      </Authentication>
      <Cryptographic>
        <Library path="$plugin_dir/libdds_security_crypto.so" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
      <AccessControl>
        <Library path="$plugin_dir/libdds_security_ac.so" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:\${VPSC_SECURITY_DIR}/ca/ca.pem</PermissionsCA>
        <Governance>file:\${VPSC_SECURITY_DIR}/governance.p7s</Governance>
        <Permissions>file:\${VPSC_SECURITY_DIR}/permissions.p7s</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
XML
done
echo "security.sh: CA, ${#identities[@]} identities, signed governance and permissions in $dir (valid $days days)"
