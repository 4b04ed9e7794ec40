#!/usr/bin/env bash
# DDS Security for the vpsc graph
# (docs/deployment.md#security-dds-security-for-the-two-machine-deployment-launch-scriptssecuritysh):
# creates, with openssl, a certificate authority, one identity (certificate + private key) per component, the
# governance document (authenticated, encrypted discovery, liveliness and topic data; no unauthenticated
# participants) and the permissions document (per identity: which topics it may publish and subscribe), both
# signed by the CA, and per identity the Cyclone DDS config fragment that loads the security plugins with
# them; and cuts from it what one host needs.
#   launch-scripts/security.sh create --dir DIR [--days N] [--with-bench] [--force]
#   launch-scripts/security.sh bundle --dir DIR --out OUT --identities NAME[,NAME...]
# create writes into DIR: ca/ (ca.pem, and the CA's private key ca.key.pem: needed only to make material,
#               never at run time -- delete it or keep it offline), identities/NAME/ (NAME.pem + NAME.key.pem,
#               one folder per identity), governance.{xml,p7s}, permissions.{xml,p7s}, config/NAME.xml
#   --days N    validity of the certificates and permissions (default 365)
#   --with-bench  also the identity vpsc-bench (vpsc-bench-latency's probe, which publishes operator input):
#               material for a benchmark machine, not for a deployment
#   --force     replace the material in DIR (all of it: an identity not made again is removed)
# bundle copies into the new folder OUT only what the processes of those identities need at run time:
#   ca/ca.pem, governance.p7s, permissions.p7s and, per identity, identities/NAME/ and config/NAME.xml.
#   Give each host its bundle (the page named above lists which identities run where).
# Identities: the components (vpsc-input-bridge, vpsc-operator-sim, vpsc-input-mapper, vpsc-visibility,
# vpsc-arbiter, vpsc-solver, vpsc-safety-gate, vpsc-robot-sim, vpsc-camera-sim, vpsc-camera-capture,
# vpsc-monitor, vpsc-foxglove-bridge: reads everything, writes only its own component status) plus
# vpsc-recorder (vpsc-bag record: reads everything, writes nothing) and vpsc-console (vpsc-safety-gate
# --send-reset); with --with-bench also vpsc-bench.
# A process runs with VPSC_SECURITY_DIR=DIR (or a bundle) and CYCLONEDDS_URI="file://<network config>,
# file://DIR/config/NAME.xml"; graph.sh --security DIR does that for every component it starts. Each config
# fragment names only its own identity's certificate and key, the CA's certificate and the signed documents.
set -euo pipefail
die() { echo "security.sh: $*" >&2; exit 2; }
usage() { sed -n '2,26p' "$0" | sed 's/^# \{0,1\}//'; }
[ $# -ge 1 ] || { usage >&2; exit 2; }
cmd="$1"; shift
case "$cmd" in
  create|bundle) ;;
  -h|--help) usage; exit 0 ;;
  *) die "unknown command '$cmd' (create, bundle)" ;;
esac
dir="" days=365 force=0 with_bench=0 out="" bundle_ids=""
while [ $# -gt 0 ]; do
  case "$cmd $1" in
    *" --dir") dir="${2:?--dir needs a folder}"; shift 2 ;;
    "create --days") [[ "${2-}" =~ ^[1-9][0-9]*$ ]] || die "--days: expected a positive whole number, got '${2-}'"; days="$2"; shift 2 ;;
    "create --with-bench") with_bench=1; shift ;;
    "create --force") force=1; shift ;;
    "bundle --out") out="${2:?--out needs a folder}"; shift 2 ;;
    "bundle --identities") bundle_ids="${2:?--identities needs a comma-separated list}"; shift 2 ;;
    *) die "$cmd: unknown option '$1' (see --help)" ;;
  esac
done
[ -n "$dir" ] || die "--dir DIR is required"

if [ "$cmd" = bundle ]; then
  [ -n "$out" ] || die "bundle: --out OUT is required (a new folder for one host)"
  [ -n "$bundle_ids" ] || die "bundle: --identities NAME[,NAME...] is required"
  for f in ca/ca.pem governance.p7s permissions.p7s; do
    [ -f "$dir/$f" ] || die "bundle: '$dir' has no $f (made by: security.sh create --dir DIR)"
  done
  shopt -s nullglob
  there=()
  for d in "$dir"/identities/*/; do there+=("$(basename "$d")"); done
  if [ ${#there[@]} = 0 ] && [ -n "$(echo "$dir"/identities/*.key.pem)" ]; then
    die "bundle: '$dir' has the older layout (identities/NAME.pem, one folder for every key): make it again with security.sh create --dir DIR --force"
  fi
  IFS=',' read -r -a wanted <<< "$bundle_ids"
  for id in "${wanted[@]}"; do
    [[ " ${there[*]} " == *" $id "* ]] || die "bundle: no identity '$id' in '$dir' (it has: ${there[*]})"
    for f in "identities/$id/$id.pem" "identities/$id/$id.key.pem" "config/$id.xml"; do
      [ -f "$dir/$f" ] || die "bundle: '$dir' lacks $f"
    done
  done
  if [ -e "$out" ] && [ -n "$(ls -A "$out")" ]; then die "bundle: '$out' exists and is not empty: give a new folder"; fi
  umask 077
  mkdir -p "$out/ca" "$out/config" "$out/identities"
  cp -p "$dir/ca/ca.pem" "$out/ca/"
  cp -p "$dir/governance.p7s" "$dir/permissions.p7s" "$out/"
  for id in "${wanted[@]}"; do
    mkdir -p "$out/identities/$id"
    cp -p "$dir/identities/$id/$id.pem" "$dir/identities/$id/$id.key.pem" "$out/identities/$id/"
    cp -p "$dir/config/$id.xml" "$out/config/"
  done
  echo "security.sh: $out holds the run-time files of ${wanted[*]}: their certificates, keys and configs, the CA certificate and the signed documents (no other key)"
  exit 0
fi
command -v openssl > /dev/null || die "openssl is not installed (apt-get install openssl)"
if [ -e "$dir/ca/ca.pem" ] && [ $force = 0 ]; then
  die "$dir already holds a CA (ca/ca.pem): use another --dir, or --force to replace everything in it"
fi
# --force: what an earlier create made goes first, so that no key of an identity not made now stays behind.
[ $force = 0 ] || rm -rf "$dir/ca" "$dir/identities" "$dir/config" "$dir"/governance.{xml,p7s} "$dir"/permissions.{xml,p7s}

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
# The Foxglove bridge is a viewer: every topic to show, and its own heartbeat -- never a command.
pub[vpsc-foxglove-bridge]="vpsc/component_status";                          sub[vpsc-foxglove-bridge]="$all"
pub[vpsc-console]="vpsc/safety_reset";                                      sub[vpsc-console]="vpsc/safety_status"
# The benchmark's probe plays the operator: only with --with-bench, since a deployment's material with this
# grant would let one more identity drive the arms.
pub[vpsc-bench]="vpsc/operator_input vpsc_bench/*"
sub[vpsc-bench]="vpsc/ee_goal vpsc/joint_commands vpsc/safe_joint_commands vpsc/solver_status vpsc_bench/*"
identities=(vpsc-input-bridge vpsc-operator-sim vpsc-input-mapper vpsc-visibility vpsc-arbiter vpsc-solver
            vpsc-safety-gate vpsc-robot-sim vpsc-camera-sim vpsc-camera-capture vpsc-monitor
            vpsc-foxglove-bridge vpsc-recorder vpsc-console)
[ $with_bench = 0 ] || identities+=(vpsc-bench)

topics_xml() {  # $1: space-separated topic patterns
  local t
  echo "            <topics>"
  for t in $1; do echo "              <topic>$t</topic>"; done
  echo "            </topics>"
}

# ---- identities: one key + certificate (signed by the CA) per identity, each in its own folder ----
for id in "${identities[@]}"; do
  d="$dir/identities/$id"
  mkdir -p "$d"
  chmod 700 "$d"
  openssl ecparam -name prime256v1 -genkey -noout -out "$d/$id.key.pem" 2> /dev/null
  chmod 600 "$d/$id.key.pem"
  openssl req -new -key "$d/$id.key.pem" -subj "/O=vpsc/CN=$id" -out "$d/$id.csr" 2> /dev/null
  openssl x509 -req -in "$d/$id.csr" -CA "$dir/ca/ca.pem" -CAkey "$dir/ca/ca.key.pem" \
    -CAcreateserial -days "$days" -sha256 -out "$d/$id.pem" 2> /dev/null
  rm -f "$d/$id.csr"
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
     VPSC_SECURITY_DIR set to the folder holding ca/ca.pem, identities/$id/ and the signed documents (the
     material, or a host's part of it: security.sh bundle): VPSC_SECURITY_DIR=DIR
     CYCLONEDDS_URI="file://\$PWD/params/dds/loopback.xml,file://DIR/config/$id.xml". The plugin paths are
     Debian's; elsewhere (Windows: dds_security_auth.dll ...) edit the three Library paths. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <Security>
      <Authentication>
        <Library path="$plugin_dir/libdds_security_auth.so" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:\${VPSC_SECURITY_DIR}/ca/ca.pem</IdentityCA>
        <IdentityCertificate>file:\${VPSC_SECURITY_DIR}/identities/$id/$id.pem</IdentityCertificate>
        <PrivateKey>file:\${VPSC_SECURITY_DIR}/identities/$id/$id.key.pem</PrivateKey>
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
echo "security.sh: CA, ${#identities[@]} identities, signed governance and permissions in $dir (valid $days days;" \
  "ca/ca.key.pem is not needed at run time)"
