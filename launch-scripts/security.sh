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
#   launch-scripts/security.sh tls --dir DIR --hosts H1[,H2...] [--days N] [--force]
# create writes into DIR: ca/ (ca.pem, and the CA's private key ca.key.pem: needed only to make material,
#               never at run time -- delete it or keep it offline), identities/NAME/ (NAME.pem + NAME.key.pem,
#               one folder per identity), governance.{xml,p7s}, permissions.{xml,p7s}, config/NAME.xml
#   --days N    validity of the certificates and permissions (default 365)
#   --with-bench  also the identity vpsc-bench (vpsc-bench-latency's probe, which publishes operator input):
#               material for a benchmark machine, not for a deployment
#   --force     replace the material in DIR (all of it: an identity not made again is removed, and tls/,
#               the console's CA and certificate, goes too)
# bundle copies into the new folder OUT only what the processes of those identities need at run time:
#   ca/ca.pem, governance.p7s, permissions.p7s and, per identity, identities/NAME/ and config/NAME.xml.
#   Give each host its bundle (the page named above lists which identities run where).
# tls makes the HTTPS server certificate of vpsc-console (docs/components/console.md): DIR/tls/console.pem
#   (the certificate, then the CA's: the chain a browser is sent) and DIR/tls/console.key.pem (0600), signed by
#   the console's own CA DIR/tls/ca.pem (+ ca.key.pem, 0600) -- never the DDS Security CA in DIR/ca. That CA
#   is made on first use (valid 3 years) and kept; it carries critical nameConstraints: it can vouch only for
#   loopback and private addresses (127/8, 10/8, 172.16/12, 192.168/16, 169.254/16, ::1, fc00::/7, fe80::/10)
#   and localhost, .local, .lan, .home.arpa, .internal and the one-label host names given. The browser
#   trusts the console once tls/ca.pem is imported as a trusted root (docs/operator.md).
#   --hosts H1,H2  the names the browser opens it by, each an IPv4 address, an IPv6 address or a DNS name
#               (e.g. 127.0.0.1,localhost,192.168.1.20,solver-laptop): each one a subjectAltName; a public
#               address or name is refused
#   --days N    the certificate's validity, at most 825 (browsers refuse longer server certificates;
#               default 397)
#   --force     replace the certificate (the console CA stays while it covers the hosts, else a new one)
# Identities: the components (vpsc-input-bridge, vpsc-operator-sim, vpsc-input-mapper, vpsc-visibility,
# vpsc-arbiter, vpsc-solver, vpsc-safety-gate, vpsc-robot-sim, vpsc-camera-sim, vpsc-camera-capture,
# vpsc-monitor, vpsc-foxglove-bridge: reads everything, writes only its own component status) plus
# vpsc-recorder (vpsc-bag record: reads everything, writes nothing) and vpsc-console (the browser operator
# console: publishes operator input, the safety-gate reset and its status; also vpsc-safety-gate --send-reset);
# with --with-bench also vpsc-bench.
# A process runs with VPSC_SECURITY_DIR=DIR (or a bundle) and CYCLONEDDS_URI="file://<network config>,
# file://DIR/config/NAME.xml"; graph.sh --security DIR does that for every component it starts. Each config
# fragment names only its own identity's certificate and key, the CA's certificate and the signed documents.
set -euo pipefail
die() { echo "security.sh: $*" >&2; exit 2; }
usage() { sed -n '2,44p' "$0" | sed 's/^# \{0,1\}//'; }
[ $# -ge 1 ] || { usage >&2; exit 2; }
cmd="$1"; shift
case "$cmd" in
  create|bundle|tls) ;;
  -h|--help) usage; exit 0 ;;
  *) die "unknown command '$cmd' (create, bundle, tls)" ;;
esac
dir="" days=365 force=0 with_bench=0 out="" bundle_ids="" hosts=""
[ "$cmd" != tls ] || days=397
while [ $# -gt 0 ]; do
  case "$cmd $1" in
    *" --dir") dir="${2:?--dir needs a folder}"; shift 2 ;;
    "create --days"|"tls --days") [[ "${2-}" =~ ^[1-9][0-9]{0,5}$ ]] || die "--days: expected a positive whole number, got '${2-}'"; days="$2"; shift 2 ;;
    "create --with-bench") with_bench=1; shift ;;
    "create --force"|"tls --force") force=1; shift ;;
    "tls --hosts") [ -n "${2-}" ] || die "tls: --hosts needs a comma-separated list of addresses and names"; hosts="$2"; shift 2 ;;
    "bundle --out") out="${2:?--out needs a folder}"; shift 2 ;;
    "bundle --identities") bundle_ids="${2:?--identities needs a comma-separated list}"; shift 2 ;;
    *" -h"|*" --help") usage; exit 0 ;;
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

if [ "$cmd" = tls ]; then
  [ -n "$hosts" ] || die "tls: --hosts H1[,H2...] is required (the addresses and names a browser opens the console by)"
  [ "$days" -le 825 ] || die "tls: --days: at most 825 (browsers refuse server certificates valid longer), got $days"
  # Each host: an IPv4 address (four numbers 0-255, no leading zeros), an IPv6 address, or a DNS name (labels
  # of letters, digits and inner hyphens, at most 63 characters each, 253 in all; no wildcard) -- and local:
  # the console's CA may vouch only for local names (its nameConstraints), so a public address or name is
  # refused here rather than in the operator's browser.
  san="" ipv4='^(25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])(\.(25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])){3}$'
  label='[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?'
  local_suffixes="localhost local lan home.arpa internal"
  permitted_ranges="IPv4 127.0.0.0/8, 10.0.0.0/8, 172.16.0.0/12, 192.168.0.0/16, 169.254.0.0/16; IPv6 ::1, fc00::/7, fe80::/10"
  [[ ! "$hosts" =~ (^,|,,|,$) ]] || die "tls: --hosts: an empty name in '$hosts' (give H1,H2,... without empty ones)"
  IFS=',' read -r -a host_list <<< "$hosts"
  [ ${#host_list[@]} -gt 0 ] || die "tls: --hosts: empty list"
  dns_hosts=()
  for h in "${host_list[@]}"; do
    if [[ "$h" =~ $ipv4 ]] || { [[ "$h" == *:* ]] && [[ "$h" =~ ^[0-9A-Fa-f:.]+$ ]] &&
         python3 -c 'import ipaddress,sys; ipaddress.IPv6Address(sys.argv[1])' "$h" 2> /dev/null; }; then
      python3 - "$h" <<'PY' || die "tls: --hosts: '$h' is a public address: the console's CA vouches only for loopback and private addresses ($permitted_ranges); open the console by one of those"
import ipaddress, sys
a = ipaddress.ip_address(sys.argv[1])
nets = ["127.0.0.0/8", "10.0.0.0/8", "172.16.0.0/12", "192.168.0.0/16", "169.254.0.0/16", "::1/128", "fc00::/7", "fe80::/10"]
sys.exit(0 if any(a in ipaddress.ip_network(n) for n in nets) else 1)
PY
      san+="${san:+,}IP:$h"
    elif [ ${#h} -le 253 ] && [[ "$h" =~ ^$label(\.$label)*$ ]] && ! [[ "$h" =~ ^[0-9.]+$ ]]; then
      lower="${h,,}" local_name=0
      [[ "$lower" == *.* ]] || local_name=1  # one label: a host name on the LAN (solver-laptop)
      for suffix in $local_suffixes; do [[ "$lower" == "$suffix" || "$lower" == *".$suffix" ]] && local_name=1; done
      [ $local_name = 1 ] || die "tls: --hosts: '$h' is not a local name: the console's CA vouches only for localhost, one-label host names (solver-laptop) and names under .local, .lan, .home.arpa, .internal; give one of those or the laptop's private address"
      san+="${san:+,}DNS:$h"
      [[ "$lower" == *.* ]] || dns_hosts+=("$lower")
    else die "tls: --hosts: '$h' is neither an IPv4 address (e.g. 192.168.1.20), an IPv6 address nor a DNS name (letters, digits, inner hyphens, dot-separated; no wildcard)"
    fi
  done
  if [ -e "$dir/tls/console.pem" ] && [ $force = 0 ]; then
    die "tls: $dir/tls/console.pem exists: --force replaces it (the console's CA stays when it covers the hosts)"
  fi
  mkdir -p "$dir/tls"
  chmod 700 "$dir/tls"
  dir="$(cd "$dir" && pwd)"
  tmp_tls="$(mktemp -d "$dir/.tls.XXXXXX")"
  trap 'rm -rf "$tmp_tls"' EXIT
  chmod 700 "$tmp_tls"
  ca="$dir/tls/ca.pem" ca_key="$dir/tls/ca.key.pem"
  # The console's own CA, never the DDS Security CA (DIR/ca): what the operator's browser trusts can sign
  # only for local names (nameConstraints, critical), for 3 years at most; its key never signs DDS material.
  make_ca() {
    local dns="" d seen=" "
    for d in $local_suffixes "${dns_hosts[@]}"; do
      [[ "$seen" != *" $d "* ]] || continue
      seen+="$d "
      dns+="permitted;DNS.$((++n_dns)) = $d"$'\n'
    done
    cat > "$tmp_tls/ca.cnf" <<CNF
[req]
distinguished_name = dn
[dn]
[ca_ext]
basicConstraints = critical, CA:TRUE, pathlen:0
keyUsage = critical, keyCertSign, cRLSign
subjectKeyIdentifier = hash
nameConstraints = critical, @constraints
[constraints]
permitted;IP.1 = 127.0.0.0/255.0.0.0
permitted;IP.2 = 10.0.0.0/255.0.0.0
permitted;IP.3 = 172.16.0.0/255.240.0.0
permitted;IP.4 = 192.168.0.0/255.255.0.0
permitted;IP.5 = 169.254.0.0/255.255.0.0
permitted;IP.6 = ::1/ffff:ffff:ffff:ffff:ffff:ffff:ffff:ffff
permitted;IP.7 = fc00::/fe00::
permitted;IP.8 = fe80::/ffc0::
$dns
CNF
    openssl ecparam -name prime256v1 -genkey -noout -out "$tmp_tls/ca.key.pem" 2> /dev/null
    chmod 600 "$tmp_tls/ca.key.pem"
    openssl req -x509 -new -key "$tmp_tls/ca.key.pem" -sha256 -days 1095 -config "$tmp_tls/ca.cnf" \
      -extensions ca_ext -subj "/O=vpsc/CN=vpsc console CA (local names only)" -out "$tmp_tls/ca.pem" \
      2> "$tmp_tls/ca.err" || die "tls: making the console's CA failed: $(cat "$tmp_tls/ca.err")"
    mv "$tmp_tls/ca.key.pem" "$ca_key"
    mv "$tmp_tls/ca.pem" "$ca"
    chmod 644 "$ca"
    rm -f "$dir/tls/ca.srl"
  }
  n_dns=0
  sign() {
    openssl ecparam -name prime256v1 -genkey -noout -out "$tmp_tls/console.key.pem" 2> /dev/null
    chmod 600 "$tmp_tls/console.key.pem"
    openssl req -new -key "$tmp_tls/console.key.pem" -subj "/O=vpsc/CN=vpsc-console" -out "$tmp_tls/console.csr" 2> /dev/null
    cat > "$tmp_tls/ext.cnf" <<EXT
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature
extendedKeyUsage = serverAuth
subjectAltName = $san
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid, issuer
EXT
    openssl x509 -req -in "$tmp_tls/console.csr" -CA "$ca" -CAkey "$ca_key" \
      -CAcreateserial -CAserial "$dir/tls/ca.srl" -days "$days" -sha256 -extfile "$tmp_tls/ext.cnf" \
      -out "$tmp_tls/leaf.pem" 2> "$tmp_tls/x509.err" || die "tls: signing failed: $(cat "$tmp_tls/x509.err")"
    # The CA must vouch for every name (its constraints) for as long as the certificate is valid.
    openssl verify -CAfile "$ca" -attime "$(( $(date +%s) + days * 86400 - 60 ))" "$tmp_tls/leaf.pem" > /dev/null 2>&1 &&
      openssl verify -CAfile "$ca" "$tmp_tls/leaf.pem" > /dev/null 2>&1
  }
  made_ca=0
  if [ -f "$ca" ] && [ -f "$ca_key" ] && openssl x509 -in "$ca" -noout -ext nameConstraints 2> /dev/null | grep -q 'Permitted'; then
    # The console's CA from before (the one the browser already trusts): kept while it covers the hosts.
    if ! sign; then
      echo "security.sh: the console CA $ca does not cover ${hosts//,/, } (a host name it was not made for, or it expires first): making a new one; the browser must trust the new $ca" >&2
      make_ca; made_ca=1
      sign || die "tls: the new certificate does not verify against $ca"
    fi
  else
    [ ! -f "$ca" ] || echo "security.sh: $ca has no nameConstraints (an older console CA): making a new one; remove the old one from the browser's trusted roots" >&2
    make_ca; made_ca=1
    sign || die "tls: the new certificate does not verify against $ca"
  fi
  cat "$tmp_tls/leaf.pem" "$ca" > "$tmp_tls/console.pem"
  rm -f "$dir/tls/console.pem" "$dir/tls/console.key.pem"
  mv "$tmp_tls/console.pem" "$tmp_tls/console.key.pem" "$dir/tls/"
  chmod 644 "$dir/tls/console.pem"
  echo "security.sh: $dir/tls/console.pem and console.key.pem for ${hosts//,/, } (valid $days days), signed by" \
    "$([ $made_ca = 1 ] && echo "a new console CA" || echo "the console CA") $ca (local names only, 3 years):" \
    "import that into the browser's trusted roots (docs/operator.md)"
  exit 0
fi

if [ -e "$dir/ca/ca.pem" ] && [ $force = 0 ]; then
  die "$dir already holds a CA (ca/ca.pem): use another --dir, or --force to replace everything in it"
fi
# --force: what an earlier create made goes first, so that no key of an identity not made now stays behind.
[ $force = 0 ] || rm -rf "$dir/ca" "$dir/tls" "$dir/identities" "$dir/config" "$dir"/governance.{xml,p7s} "$dir"/permissions.{xml,p7s}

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
# The browser console: a person's hand input (as the input bridge writes it), the confirmed gate reset and its
# heartbeat; it shows the camera, the state of the graph and the latency to the safe commands.
pub[vpsc-console]="vpsc/operator_input vpsc/safety_reset vpsc/component_status"
sub[vpsc-console]="vpsc/camera/image vpsc/mode vpsc/visibility vpsc/safety_status vpsc/solver_status vpsc/ee_goal vpsc/component_status vpsc/safe_joint_commands"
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
