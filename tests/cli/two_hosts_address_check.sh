#!/usr/bin/env bash
# The two-host scripts' --self check (launch-scripts/two-hosts.sh, check_addresses) with an `ip` that writes
# its lines one at a time, as the real one may: the host's own address, given first, must be accepted every
# time. (Piped into `grep -q` under pipefail, `ip` was killed by SIGPIPE once grep had its match, and the
# pipeline's failure refused a valid address now and then -- always, with this `ip`.) An address the host
# does not have is still refused. A ctest; tests/cli/CMakeLists.txt.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/ip" <<'IP'
#!/usr/bin/env bash
echo "1: lo    inet 127.0.0.1/8 scope host lo"
sleep 0.2
for i in $(seq 2 40); do echo "$i: eth$i    inet 10.0.$i.1/24 scope global eth$i"; sleep 0.01; done
IP
chmod +x "$tmp/ip"
export PATH="$tmp:$PATH"
here="$root/launch-scripts"
die() { echo "refused: $*"; exit 2; }
domain=7
# shellcheck source=../../launch-scripts/two-hosts.sh
source "$here/two-hosts.sh"
( check_addresses 127.0.0.1 127.0.0.2 ) || { echo "two_hosts_address_check: FAILED: 127.0.0.1 refused"; exit 1; }
if out="$( check_addresses 10.9.9.9 127.0.0.2 )"; then
  echo "two_hosts_address_check: FAILED: 10.9.9.9 accepted"; exit 1
fi
[[ "$out" == *"--self 10.9.9.9 is not an address of this host"* ]] ||
  { echo "two_hosts_address_check: FAILED: unexpected refusal: $out"; exit 1; }
echo "two_hosts_address_check: the host's own address accepted, another refused"
