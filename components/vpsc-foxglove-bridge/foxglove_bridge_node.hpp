// vpsc-foxglove-bridge's node: every graph topic read as raw CDR (its own participant, one reader per topic
// of components/runtime/topics.hpp with the topic's QoS) and forwarded unchanged to the Foxglove clients
// subscribed to it; the derived Foxglove channels (foxglove::DerivedChannels) computed on a thread of their
// own, so that a slow JPEG never delays forwarding; the Foxglove protocol per client (foxglove::ws::
// ClientSession, bounded send queue) over the WebSocket server (components/web/web_server.hpp, its own thread).
//
// Read-only: it writes no graph topic except its own vpsc/component_status. Threads: the main (DDS) thread
// takes samples, forwards them, sends time frames and publishes the status; the derive thread runs
// DerivedChannels; the server thread moves frames between sockets and sessions. One mutex guards the channel
// table and the sessions; no thread holds it while touching a socket.
#pragma once

#include <memory>
#include <string>

#include "foxglove_bridge_params.hpp"

namespace vpsc {
struct RobotPair;
struct Scene;
}  // namespace vpsc

namespace vpsc::foxglove_bridge {

class FoxgloveBridgeNode {
 public:
  /// Builds the channel table and the parameters and binds the listening socket -- all before any DDS entity
  /// exists, so a port in use is a ConfigError (exit 2) like a bad params file. `pair` and `scene` must
  /// outlive the node.
  FoxgloveBridgeNode(const FoxgloveBridgeNodeParams& params, const RobotPair& pair, const Scene& scene);
  ~FoxgloveBridgeNode();
  FoxgloveBridgeNode(const FoxgloveBridgeNode&) = delete;
  FoxgloveBridgeNode& operator=(const FoxgloveBridgeNode&) = delete;

  /// The port it listens on.
  uint16_t port() const;
  /// Serves until SIGINT/SIGTERM; returns the exit status.
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vpsc::foxglove_bridge
