// vpsc-console's node (docs/components/console.md): the HTTPS and WebSocket server (web::WebServer, TLS), the
// console's decisions (console::ConsoleCore: HTTP, handshakes, control, the operator-input packets, the
// reset), and DDS: readers for what the status shows (vpsc/mode, visibility, safety_status, solver_status,
// ee_goal, component_status, safe_joint_commands for the latency) and the camera image, writers for
// vpsc/operator_input, vpsc/safety_reset and its own vpsc/component_status.
//
// Threads: the main (DDS) thread takes samples into the status view, sends the status at status_rate_hz and
// the component status each second; the server thread runs every server callback (ConsoleCore's calls, the
// samples ConsoleCore accepts written from there at once); the JPEG thread encodes the newest camera image,
// only while a client is connected, into the one frame every client shares. One mutex guards ConsoleCore,
// the status view, the clients' queues and the shared frame; no thread holds it while touching a socket,
// DDS or the JPEG encoder.
//
// Per client: a bounded queue of text frames (a newer status replaces an unsent older one) and the newest
// camera frame it has not been sent, which goes out only when its socket holds nothing unsent -- a slow
// client drops frames, never builds a queue.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "console_params.hpp"

namespace vpsc::console_node {

/// A fresh access token: 32 lowercase hex characters from 128 bits of the system's random source
/// (/dev/urandom). Throws std::runtime_error if it cannot be read.
std::string randomToken();

/// The token kept in `path`: read when the file exists (it must hold 32 lowercase hex characters, an
/// optional newline, and be readable by its owner only), else made (randomToken()) and written with mode
/// 0600. Throws vpsc::ConfigError naming the file and what is wrong (unreadable, not a token, group or
/// others may read it: chmod 600).
std::string loadOrMakeToken(const std::string& path);

/// The address the printed URL names: `address`, or for 0.0.0.0 (every interface) this host's name.
std::string urlHost(const std::string& address);

class ConsoleNode {
 public:
  /// Builds the console (`token`: 32 lowercase hex characters; `pair_name`: the robot pair's name, told to
  /// the page) and binds the listening socket with the certificate and key of `params` -- all before any DDS
  /// entity exists, so a port in use or a bad certificate is a ConfigError (exit 2) like a bad params file.
  /// Throws ConfigError when params has no tls_certificate or tls_private_key.
  ConsoleNode(const ConsoleNodeParams& params, const std::string& pair_name, const std::string& token);
  ~ConsoleNode();
  ConsoleNode(const ConsoleNode&) = delete;
  ConsoleNode& operator=(const ConsoleNode&) = delete;

  /// The port it listens on.
  uint16_t port() const;
  /// "https://HOST:PORT/?token=TOKEN": what the operator opens (HOST: urlHost(params.address)).
  std::string url() const;
  /// Serves until SIGINT/SIGTERM; returns the exit status.
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vpsc::console_node
