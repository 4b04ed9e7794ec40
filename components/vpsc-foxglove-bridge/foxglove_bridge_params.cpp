#include "foxglove_bridge_params.hpp"

#include "vpsc/errors.hpp"

namespace vpsc {

FoxgloveBridgeNodeParams FoxgloveBridgeNodeParams::load(const YamlMap& m) {
  m.allowOnly({"pair", "scene", "address", "port", "max_clients", "client_queue_mib", "client_max_delay_ms",
               "max_client_frame_kib", "time_rate_hz", "derived"});
  FoxgloveBridgeNodeParams p;
  if (m.has("pair")) p.pair_file = resolveRelativeTo(m.file(), m.string("pair"));
  if (m.has("scene")) p.scene_file = resolveRelativeTo(m.file(), m.string("scene"));
  p.address = m.string("address");
  if (!isDottedIpv4(p.address)) {
    throw ConfigError(m.where("address") + ": expected an IPv4 address in dotted decimal (127.0.0.1: this " +
                      "host only, 0.0.0.0: every interface), got '" + p.address + "'");
  }
  p.port = static_cast<uint16_t>(m.integer("port", 1, 65535));
  p.max_clients = m.integer("max_clients", 8, 256);
  // A raw 1280x720 RGB image of vpsc/camera/image is 2.7 MiB: a queue below 4 MiB could never hold one.
  p.client_queue_bytes = static_cast<size_t>(m.integer("client_queue_mib", 4, 1024)) << 20;
  // Below 50 ms a loaded 2-core machine's scheduling alone would expire frames; above a minute it is no
  // longer a live view.
  p.client_max_delay_ns = static_cast<uint64_t>(m.integer("client_max_delay_ms", 50, 60000)) * 1'000'000u;
  p.max_client_frame_bytes = static_cast<size_t>(m.integer("max_client_frame_kib", 1, 16384)) << 10;
  p.time_rate_hz = m.number("time_rate_hz", 0.1, 100.0, "Hz");
  const YamlMap d = m.map("derived");
  d.allowOnly({"jpeg_quality", "max_image_rate_hz", "max_scene_rate_hz"});
  p.derived.jpeg_quality = d.integer("jpeg_quality", 1, 100);
  p.derived.max_image_rate_hz = d.number("max_image_rate_hz", 0.0, 240.0, "Hz");
  p.derived.max_scene_rate_hz = d.number("max_scene_rate_hz", 0.0, 1000.0, "Hz");
  return p;
}

}  // namespace vpsc
