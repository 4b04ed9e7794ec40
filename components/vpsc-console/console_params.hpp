// vpsc-console's params (params/nodes/console.yaml), DDS-free: loaded and validated before any socket, file
// or DDS entity exists, and unit-tested (tests/unit/test_node_params.cpp). docs/components/console.md has
// what each one does.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "vpsc/yaml_util.hpp"

namespace vpsc {

struct ConsoleNodeParams {
  std::string pair_file;  ///< `pair`, resolved against the params file ("" if absent: --pair must be given)
  /// The IPv4 address the HTTPS server listens on: 127.0.0.1 (this host only) unless a browser on another
  /// machine must reach it (0.0.0.0: every interface; docs/deployment.md). Dotted decimal only.
  std::string address = "127.0.0.1";
  uint16_t port = 8443;  ///< TCP, 1-65535
  /// WebSocket clients at once (viewers and the one controlling client); one more is refused.
  int max_clients = 8;
  /// The status message's rate to every client (Hz; newest wins for a client that has not taken the last).
  double status_rate_hz = 10.0;
  /// The largest text frame a client may send (bytes): a bigger one is refused as `oversized_text`.
  size_t max_text_frame_bytes = 4096;
  /// Operator-input packets a second accepted from the controlling client; beyond it refused as `rate`.
  double max_packet_rate_hz = 250.0;
  /// A packet stream silent this long may restart at any sequence number (s; input::PacketSequence).
  double restart_after_s = 1.0;
  /// A packet delivered this much later than the control tenure's quickest one (ms; its delay = the console's
  /// receive time - the packet's sender time) is refused as `late`: a stale pose, e.g. from a TCP stall.
  double max_packet_delay_ms = 100.0;
  int jpeg_quality = 80;  ///< the camera frames' JPEG quality, 1-100
  /// JPEG-encode the newest camera image at most this often (Hz; 0: every image).
  double max_frame_rate_hz = 30.0;
  /// WebSocket ping to every client this often (s); a client whose pong has not come within pong_timeout_s
  /// is closed (a browser gone without a close: its control ends).
  double ping_interval_s = 5.0;
  double pong_timeout_s = 10.0;
  /// The server certificate (PEM: the certificate, then its chain) and its private key (PEM), resolved
  /// against the params file; "" when the file has none (--tls-cert / --tls-key must then be given). Made
  /// by `launch-scripts/security.sh tls`.
  std::string tls_certificate;
  std::string tls_private_key;
  /// `token_file`, resolved against the params file: the access token kept there (made 0600 when absent),
  /// so it survives restarts; "": a new token at every start.
  std::string token_file;

  /// Reads every key of the file's map; throws ConfigError naming the file, the key, the value and what is
  /// valid. Unknown keys are refused.
  static ConsoleNodeParams load(const YamlMap& m);
};

}  // namespace vpsc
