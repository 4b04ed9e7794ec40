// vpsc-foxglove-bridge: the running graph for Foxglove (and Lichtblick) over the Foxglove WebSocket protocol
// (docs/foxglove.md). Every graph topic as its DDS bytes with the project's IDL as schema, the derived
// Foxglove channels (frames, scene, camera image as JPEG, logs), the robots' URDFs as parameters, and the
// time capability. Read-only: it writes only its own vpsc/component_status; its own process and readers,
// so a slow or stalled client never slows the graph.
#include "foxglove_bridge_node.hpp"
#include "foxglove_bridge_params.hpp"
#include "listen_flags.hpp"
#include "node.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"

namespace {

using namespace vpsc;

struct Options {
  node::CommonOptions common;
  web::ListenFlags listen;  ///< --address, --port: the params file's unless given
};

cli::Command commandLine(Options& o) {
  return node::commandLine(
      {"vpsc-foxglove-bridge",
       "",
       "Every graph topic and the derived Foxglove channels -> Foxglove WebSocket clients\n"
       "(ws://ADDRESS:PORT; subprotocols foxglove.sdk.v1, foxglove.websocket.v1). Params\n"
       "(params/nodes/foxglove-bridge.yaml): pair, scene, address, port, max_clients, client_queue_mib,\n"
       "client_max_delay_ms, max_client_frame_kib, time_rate_hz, derived {jpeg_quality, max_image_rate_hz,\n"
       "max_scene_rate_hz}.",
       {o.listen.addressOption(), o.listen.portOption()}},
      node::kUsesPairAndScene, &o.common);
}

int run(const Options& o) {
  const node::ParamsFile file(o.common);
  FoxgloveBridgeNodeParams p = FoxgloveBridgeNodeParams::load(file.map());
  o.listen.applyTo(&p.address, &p.port);
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  foxglove_bridge::FoxgloveBridgeNode bridge(p, pair, scene);  // listens: a port in use exits 2 here
  return bridge.run();
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const vpsc::cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-foxglove-bridge", vpsc::cli::help(command),
                             [&] { return vpsc::cli::parse(command, argc, argv) ? run(options) : 0; });
}
