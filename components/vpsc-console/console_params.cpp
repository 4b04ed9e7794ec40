#include "console_params.hpp"

#include "vpsc/errors.hpp"
#include "vpsc/ipv4_address.hpp"

namespace vpsc {

ConsoleNodeParams ConsoleNodeParams::load(const YamlMap& m) {
  m.allowOnly({"pair", "address", "port", "max_clients", "status_rate_hz", "max_text_frame_bytes",
               "max_packet_rate_hz", "restart_after_s", "max_packet_delay_ms", "jpeg_quality", "max_frame_rate_hz", "ping_interval_s",
               "pong_timeout_s", "tls_certificate", "tls_private_key", "token_file"});
  ConsoleNodeParams p;
  if (m.has("pair")) p.pair_file = resolveRelativeTo(m.file(), m.string("pair"));
  p.address = m.string("address");
  if (!isDottedIpv4(p.address)) {
    throw ConfigError(m.where("address") + ": expected an IPv4 address in dotted decimal (127.0.0.1: this " +
                      "host only, 0.0.0.0: every interface), got '" + p.address + "'");
  }
  p.port = static_cast<uint16_t>(m.integer("port", 1, 65535));
  // One operator and a few people watching; each client costs a JPEG stream.
  p.max_clients = m.integer("max_clients", 1, 64);
  p.status_rate_hz = m.number("status_rate_hz", 0.5, 60.0, "Hz");
  // The largest message a page sends is a hello with a 40-character name: 256 bytes hold any valid one.
  p.max_text_frame_bytes = static_cast<size_t>(m.integer("max_text_frame_bytes", 256, 65536));
  // The page sends at 60 Hz or at the headset's frame rate (up to 144 Hz).
  p.max_packet_rate_hz = m.number("max_packet_rate_hz", 1.0, 1000.0, "Hz");
  p.restart_after_s = m.number("restart_after_s", 0.01, 60.0, "s");
  // Below 20 ms the jitter of a busy browser's timer alone would refuse packets; above 2 s a stalled pose is
  // far past the mapper's input timeout anyway.
  p.max_packet_delay_ms = m.number("max_packet_delay_ms", 20.0, 2000.0, "ms");
  p.jpeg_quality = m.integer("jpeg_quality", 1, 100);
  p.max_frame_rate_hz = m.number("max_frame_rate_hz", 0.0, 240.0, "Hz");
  p.ping_interval_s = m.number("ping_interval_s", 0.5, 60.0, "s");
  p.pong_timeout_s = m.number("pong_timeout_s", 0.5, 120.0, "s");
  for (const char* key : {"tls_certificate", "tls_private_key", "token_file"}) {
    if (m.has(key) && m.string(key).empty())
      throw ConfigError(m.where(key) + ": expected a file path, got an empty string (leave the key out instead)");
  }
  if (m.has("tls_certificate")) p.tls_certificate = resolveRelativeTo(m.file(), m.string("tls_certificate"));
  if (m.has("tls_private_key")) p.tls_private_key = resolveRelativeTo(m.file(), m.string("tls_private_key"));
  if (m.has("token_file")) p.token_file = resolveRelativeTo(m.file(), m.string("token_file"));
  return p;
}

}  // namespace vpsc
