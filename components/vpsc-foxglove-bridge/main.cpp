// vpsc-foxglove-bridge: the running graph for Foxglove (and Lichtblick) over the Foxglove WebSocket protocol
// (docs/foxglove.md). Every graph topic as its DDS bytes with the project's IDL as schema, the derived
// Foxglove channels (frames, scene, camera image as JPEG, logs), the robots' URDFs as parameters, and the
// time capability. Read-only: it writes only its own vpsc/component_status; its own process and readers,
// so a slow or stalled client never slows the graph.
#include "foxglove_bridge_node.hpp"
#include "foxglove_bridge_params.hpp"
#include "node.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"

namespace {

using namespace vpsc;

struct Options {
  node::CommonOptions common;
  std::string address;      ///< empty: the params file's
  long port_override = -1;  ///< -1: the params file's
};

cli::Command commandLine(Options& o) {
  return node::commandLine(
      {"vpsc-foxglove-bridge",
       "",
       "Every graph topic and the derived Foxglove channels -> Foxglove WebSocket clients\n"
       "(ws://ADDRESS:PORT; subprotocols foxglove.sdk.v1, foxglove.websocket.v1). Params\n"
       "(params/nodes/foxglove-bridge.yaml): pair, scene, address, port, max_clients, client_queue_mib,\n"
       "max_client_frame_kib, time_rate_hz, derived {jpeg_quality, max_image_rate_hz, max_scene_rate_hz}.",
       {cli::text("--address", "IPV4", &o.address,
                  "the address to listen on instead of the file's (127.0.0.1: this host only, 0.0.0.0: every "
                  "interface)"),
        cli::integer("--port", "N", &o.port_override, 1, 65535, "the TCP port instead of the file's")}},
      node::kUsesPairAndScene, &o.common);
}

int run(const Options& o) {
  const node::ParamsFile file(o.common);
  FoxgloveBridgeNodeParams p = FoxgloveBridgeNodeParams::load(file.map());
  if (!o.address.empty()) {
    if (!isDottedIpv4(o.address)) {
      throw cli::UsageError(
          "--address: expected an IPv4 address in dotted decimal (127.0.0.1, 0.0.0.0), got '" + o.address +
          "'");
    }
    p.address = o.address;
  }
  if (o.port_override >= 0) p.port = static_cast<uint16_t>(o.port_override);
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
