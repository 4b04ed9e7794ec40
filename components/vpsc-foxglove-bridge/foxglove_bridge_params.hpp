// vpsc-foxglove-bridge's params (params/nodes/foxglove-bridge.yaml), DDS-free: loaded and validated before
// any socket or DDS entity exists, and unit-tested (tests/unit/test_node_params.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "derived_channels.hpp"
#include "vpsc/ipv4_address.hpp"  // isDottedIpv4, which the bridge's address must be
#include "vpsc/yaml_util.hpp"

namespace vpsc {

struct FoxgloveBridgeNodeParams {
  std::string pair_file;   ///< `pair`, resolved against the params file ("" if absent: --pair must be given)
  std::string scene_file;  ///< `scene`, likewise
  /// The IPv4 address the WebSocket server listens on: 127.0.0.1 (this host only) unless a LAN must see it
  /// (0.0.0.0: every interface; docs/foxglove.md has the firewall rule). Dotted decimal only.
  std::string address = "127.0.0.1";
  uint16_t port = 8765;  ///< TCP, 1-65535
  /// Clients connected at once; a client beyond them is refused with a close reason saying so. At least 8
  /// (issue 20: eight engineers watching one run).
  int max_clients = 16;
  /// What one client's send queue may hold (bytes); beyond it the client loses frames (the bulky ones first,
  /// the newest kept) instead of costing the bridge memory. Must hold at least one raw camera image.
  size_t client_queue_bytes = 8u << 20;
  /// How long a message data or time frame may wait in a client's send queue (ns, from
  /// `client_max_delay_ms`): an older one is removed unsent (counted as expired), so a slow client sees a
  /// live view with gaps rather than an ever later one. The server's JSON and a latched channel's newest
  /// frame are exempt.
  uint64_t client_max_delay_ns = 500'000'000;
  /// The largest frame a client may send (bytes): a bigger one closes its connection (1009, message too
  /// big). A client sends only small JSON requests.
  size_t max_client_frame_bytes = 64u << 10;
  /// The `time` capability's frames per second (wall clock).
  double time_rate_hz = 10.0;
  /// The derived channels' options (`derived`: jpeg_quality, max_image_rate_hz, max_scene_rate_hz).
  foxglove::DerivedChannelsOptions derived;

  /// Reads every key of the file's map; throws ConfigError naming the file, the key, the value and what is
  /// valid. Unknown keys are refused.
  static FoxgloveBridgeNodeParams load(const YamlMap& m);
};

}  // namespace vpsc
