#include "input_bridge_params.hpp"

namespace vpsc {

InputBridgeNodeParams InputBridgeNodeParams::load(const YamlMap& m) {
  m.allowOnly({"listen_address", "port", "restart_after_s", "silence_warning_s"});
  InputBridgeNodeParams p;
  p.listen_address = m.string("listen_address");
  p.port = static_cast<uint16_t>(m.integer("port", 1, 65535));
  p.restart_after_s = m.number("restart_after_s", 0.01, 60.0, "s");
  p.silence_warning_s = m.number("silence_warning_s", 0.01, 60.0, "s");
  return p;
}

}  // namespace vpsc
