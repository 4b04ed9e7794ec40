// vpsc-input-bridge's params (params/nodes/input-bridge.yaml), DDS-free and portable (built for the input
// side too): loaded and validated before any socket or DDS entity exists, and unit-tested
// (tests/unit/test_node_params.cpp).
#pragma once

#include <cstdint>
#include <string>

#include "vpsc/yaml_util.hpp"

namespace vpsc {

struct InputBridgeNodeParams {
  /// The IPv4 address of the interface the input PC sends to; 0.0.0.0: every interface. Its syntax is the
  /// socket's to judge (input::UdpSocket::bound), and the node names this file when it refuses it.
  std::string listen_address = "0.0.0.0";
  uint16_t port = 7870;            ///< UDP, 1-65535 (--port overrides it, 0 there: any free port)
  double restart_after_s = 1.0;    ///< a sender silent this long may restart at any sequence number
  double silence_warning_s = 0.5;  ///< no valid packet for this long: the status turns WARN

  /// Reads every key of the file's map; throws ConfigError naming the file, the key, the value and what is
  /// valid. Unknown keys are refused.
  static InputBridgeNodeParams load(const YamlMap& m);
};

}  // namespace vpsc
