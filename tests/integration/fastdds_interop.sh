#!/usr/bin/env bash
# Another vendor's DDS reads the graph (a ctest; tests/CMakeLists.txt):
#   fastdds_interop.sh BUILD_DIR FASTDDS_LISTENER DOMAIN
# 1. Starts the simulated graph (robot-sim, safety gate, solver, arbiter, visibility, input mapper, scripted
#    operator) on DOMAIN with the loopback config, and vpsc-bag recording what the graph publishes.
# 2. A Fast DDS 2.9 subscriber built from idl/vpsc_msgs.idl by fastddsgen (tests/interop/fastdds_listener.cpp)
#    joins on the loopback with the shipped Fast DDS profile (params/dds/fastdds-loopback.xml) and takes joint
#    commands, solver status and component status.
# 3. Every sample Fast DDS decoded is found in the recording (same topic, key and stamp) with every field equal
#    -- numbers exactly -- so the other vendor saw the values the graph published.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$1/components"
listener="$2"
domain="$3"
samples=40
tmp="$(mktemp -d)"
cleanup() {
  "$root/launch-scripts/graph.sh" stop --run-dir "$tmp/graph" >/dev/null 2>&1 || true
  jobs -p | xargs -r kill -TERM 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
export CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"
export VPSC_DOMAIN_ID="$domain"
topics=vpsc/joint_commands,vpsc/solver_status,vpsc/component_status

"$bin/vpsc-bag" record -o "$tmp/graph.mcap" --quiet --topics "$topics" &
recorder=$!
"$root/launch-scripts/graph.sh" start --run-dir "$tmp/graph" --domain "$domain" \
  --components robot-sim,safety-gate,solver,arbiter,visibility,input-mapper,operator-sim >/dev/null
if ! "$listener" --domain "$domain" --profile "$root/params/dds/fastdds-loopback.xml" --topics "$topics" --samples "$samples" --timeout 120 > "$tmp/fastdds.txt"; then
  echo "fastdds_interop: the Fast DDS subscriber did not receive $samples samples of every topic"
  "$root/launch-scripts/graph.sh" status --run-dir "$tmp/graph" 2>&1 | tail -20 || true
  exit 1
fi
sleep 0.5  # the recorder takes what the listener saw last
kill -INT "$recorder"
wait "$recorder"
"$root/launch-scripts/graph.sh" stop --run-dir "$tmp/graph" >/dev/null

for t in ${topics//,/ }; do
  "$bin/vpsc-bag" export "$tmp/graph.mcap" --topic "$t" --csv > "$tmp/${t##*/}.csv"
done
python3 - "$tmp" "$samples" <<'EOF'
import csv, math, sys
tmp, wanted = sys.argv[1], int(sys.argv[2])
keys = {"vpsc/joint_commands": "arm", "vpsc/solver_status": None, "vpsc/component_status": "component_name"}
recorded = {}
for topic, key in keys.items():
    with open(f"{tmp}/{topic.split('/')[-1]}.csv", newline="") as f:
        for row in csv.DictReader(f):
            ident = (topic, row[key] if key else "", row["header.stamp.sec"], row["header.stamp.nanosec"])
            recorded[ident] = row

def same(a, b):
    if a == b:
        return True
    try:
        x, y = float(a), float(b)
    except ValueError:
        return False
    return x == y or (math.isnan(x) and math.isnan(y))

checked = {t: 0 for t in keys}
missing = {t: 0 for t in keys}
with open(f"{tmp}/fastdds.txt") as f:
    for line in f:
        topic, *pairs = line.rstrip("\n").split("\t")
        fields = dict(p.split("=", 1) for p in pairs)
        key = keys[topic]
        ident = (topic, fields[key] if key else "", fields["header.stamp.sec"], fields["header.stamp.nanosec"])
        row = recorded.get(ident)
        if row is None:
            missing[topic] += 1
            continue
        for path, value in fields.items():
            if path not in row:
                sys.exit(f"fastdds_interop: FAILED: {topic}: Fast DDS decoded a field '{path}' the recording has not")
            if not same(value, row[path]):
                sys.exit(f"fastdds_interop: FAILED: {topic} {ident[1:]}: {path} is {value!r} in Fast DDS, "
                         f"{row[path]!r} as published")
        # Nothing the graph published was left out: every non-empty recorded field was decoded.
        for path, value in row.items():
            if path in ("log_time_ns", "publish_time_ns") or value == "":
                continue
            if path not in fields:
                sys.exit(f"fastdds_interop: FAILED: {topic}: '{path}' was published but Fast DDS did not decode it")
        checked[topic] += 1
# A sample Fast DDS decoded but the recording lacks is a wrong key or stamp -- or, on a best-effort topic, one
# the recorder lost (UDP on a busy machine). None may be missing on the reliable topic, a tenth on the others.
reliable = {"vpsc/component_status"}
for topic in keys:
    print(f"{topic}: {checked[topic]} samples decoded by Fast DDS equal the published ones"
          f" ({missing[topic]} not in the recording)")
    allowed = 0 if topic in reliable else (checked[topic] + missing[topic]) // 10
    if missing[topic] > allowed or checked[topic] < wanted - allowed:
        sys.exit(f"fastdds_interop: FAILED: {missing[topic]} samples of {topic} decoded by Fast DDS match no "
                 f"published one by key and stamp (at most {allowed} may be lost to the recorder)")
print("fastdds_interop: a Fast DDS subscriber built from idl/ decoded the graph's values")
EOF
