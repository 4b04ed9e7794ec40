# Sourced by the Foxglove integration scripts (foxglove_live.sh, foxglove_slow_client.sh): starts the simulated
# box graph with the camera and a scripted operator on a private domain, and vpsc-foxglove-bridge on a port,
# and stops every process it started on exit. Before sourcing, set: root, bin (BUILD_DIR/components), domain,
# port, tmp (a fresh folder), name (the script's name for messages); optionally bridge_params (default:
# params/nodes/foxglove-bridge.yaml) and graph_params_dir (graph.sh --params-dir; default params/).
#   foxglove_start_graph        the graph (graph.sh), a looping scripted operator, then the bridge; bridge_pid
#                               is set
#   foxglove_wait_bridge        waits (60 s) until the bridge's port accepts connections
export CYCLONEDDS_URI="file://$root/params/dds/loopback.xml"
export VPSC_DOMAIN_ID="$domain"
pair="$root/params/pairs/ur5_sawyer.yaml"
scene="$root/params/scenes/box.yaml"
bridge_params="${bridge_params:-$root/params/nodes/foxglove-bridge.yaml}"
graph_params_dir="${graph_params_dir:-$root/params}"
bridge_pid="" operator_pid=""
foxglove_cleanup() {
  [ -z "$bridge_pid" ] || kill -TERM "$bridge_pid" 2>/dev/null || true
  [ -z "$operator_pid" ] || kill -TERM "$operator_pid" 2>/dev/null || true
  "$root/launch-scripts/graph.sh" stop --run-dir "$tmp/graph" >/dev/null 2>&1 || true
  [ -z "$bridge_pid" ] || wait "$bridge_pid" 2>/dev/null || true
  [ -z "$operator_pid" ] || wait "$operator_pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap foxglove_cleanup EXIT

foxglove_start_graph() {
  [ -x "$bin/vpsc-foxglove-bridge" ] || { echo "$name: FAILED: no $bin/vpsc-foxglove-bridge (build it)"; exit 1; }
  # A port another program holds would make the bridge exit 2 ("in use"): say so instead of a vague failure.
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
    echo "$name: FAILED: port $port on 127.0.0.1 is already in use (another test or program)"; exit 1
  fi
  "$root/launch-scripts/graph.sh" start --run-dir "$tmp/graph" --domain "$domain" --params-dir "$graph_params_dir" \
    --components robot-sim,safety-gate,solver,arbiter,visibility,input-mapper,camera-sim > /dev/null
  # The scripted operator, looping so that things move for as long as the checks take (graph.sh plays a
  # scenario once): box_loop moves the tool out of the box, along the rim, back and in, nudges the camera.
  "$bin/vpsc-operator-sim" --loop --params "$root/params/scenarios/box_loop.yaml" > "$tmp/operator-sim.log" 2>&1 < /dev/null &
  operator_pid=$!
  "$bin/vpsc-foxglove-bridge" --params "$bridge_params" --pair "$pair" --scene "$scene" --port "$port" \
    > "$tmp/bridge.log" 2>&1 < /dev/null &
  bridge_pid=$!
}

foxglove_wait_bridge() {
  for _ in $(seq 600); do
    (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && return 0
    kill -0 "$bridge_pid" 2>/dev/null || { echo "$name: FAILED: vpsc-foxglove-bridge exited:"; tail -n 20 "$tmp/bridge.log"; exit 1; }
    sleep 0.1
  done
  echo "$name: FAILED: vpsc-foxglove-bridge did not listen on port $port within 60 s:"; tail -n 20 "$tmp/bridge.log"; exit 1
}

# On a failed check: the bridge's last log lines and the graph's state, for the reader of the test log.
foxglove_report_failure() {
  echo "--- vpsc-foxglove-bridge log (last 30 lines):"; tail -n 30 "$tmp/bridge.log" || true
  "$root/launch-scripts/graph.sh" status --run-dir "$tmp/graph" 2>&1 | tail -n 20 || true
}
