// vpsc-console: the operator console in a browser (docs/components/console.md). Serves one page and a
// WebSocket over HTTPS (the project's own CA: launch-scripts/security.sh tls): the arm camera's live view,
// the status overlay and the hand input -- keyboard and mouse, a gamepad or a VR controller -- as the same
// 156-byte operator-input packets the input PC sends, judged by the same rules and published on
// vpsc/operator_input. Viewing needs the token of the URL it prints; controlling needs taking control (one
// client at a time); the safety-gate reset is a confirmed action of the controlling client, published on
// vpsc/safety_reset as the console's DDS identity.
#include <cstdio>

#include "console_node.hpp"
#include "console_params.hpp"
#include "listen_flags.hpp"
#include "node.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/robot_pair.hpp"

namespace {

using namespace vpsc;

struct Options {
  node::CommonOptions common;
  web::ListenFlags listen;  ///< --address, --port: the params file's unless given
  std::string tls_certificate, tls_private_key, token_file;  ///< empty: the params file's
};

cli::Command commandLine(Options& o) {
  return node::commandLine(
      {"vpsc-console",
       "",
       "The operator console in a browser: https://ADDRESS:PORT/?token=TOKEN (printed at start). Params\n"
       "(params/nodes/console.yaml): pair, address, port, max_clients, status_rate_hz, max_text_frame_bytes,\n"
       "max_packet_rate_hz, restart_after_s, jpeg_quality, max_frame_rate_hz, ping_interval_s,\n"
       "pong_timeout_s, max_packet_delay_ms, tls_certificate, tls_private_key, token_file.",
       {o.listen.addressOption(), o.listen.portOption(),
        cli::path("--tls-cert", "FILE", &o.tls_certificate,
                  "the HTTPS certificate (PEM, then its chain: security.sh tls makes DIR/tls/console.pem)"),
        cli::path("--tls-key", "FILE", &o.tls_private_key,
                  "the certificate's private key (PEM: DIR/tls/console.key.pem)"),
        cli::path("--token-file", "FILE", &o.token_file,
                  "keep the access token in FILE (made 0600 when absent) so that it survives restarts")}},
      node::kUsesPair, &o.common);
}

int run(const Options& o) {
  const node::ParamsFile file(o.common);
  ConsoleNodeParams p = ConsoleNodeParams::load(file.map());
  o.listen.applyTo(&p.address, &p.port);
  if (!o.tls_certificate.empty()) p.tls_certificate = o.tls_certificate;
  if (!o.tls_private_key.empty()) p.tls_private_key = o.tls_private_key;
  if (!o.token_file.empty()) p.token_file = o.token_file;
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const std::string token =
      p.token_file.empty() ? console_node::randomToken() : console_node::loadOrMakeToken(p.token_file);
  console_node::ConsoleNode console(p, pair.name, token);  // listens: a port in use or a bad certificate exits 2
  return console.run();
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const vpsc::cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-console", vpsc::cli::help(command),
                             [&] { return vpsc::cli::parse(command, argc, argv) ? run(options) : 0; });
}
