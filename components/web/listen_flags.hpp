// The --address and --port flags of a program that serves HTTP(S)/WebSocket clients (vpsc-foxglove-bridge,
// vpsc-console): the same options, help and checks for both. Header-only, C++17.
#pragma once

#include <cstdint>
#include <string>

#include "vpsc/cli.hpp"
#include "vpsc/ipv4_address.hpp"

namespace vpsc::web {

/// What the two flags gave; empty / -1: the params file's value stays.
struct ListenFlags {
  std::string address;
  long port = -1;

  cli::Option addressOption() {
    return cli::text(
        "--address", "IPV4", &address,
        "the address to listen on instead of the file's (127.0.0.1: this host only, 0.0.0.0: every "
        "interface)");
  }
  cli::Option portOption() {
    return cli::integer("--port", "N", &port, 1, 65535, "the TCP port instead of the file's");
  }

  /// Overrides the params file's address and port with the flags given; throws cli::UsageError for an
  /// --address that is not dotted-decimal IPv4.
  void applyTo(std::string* params_address, uint16_t* params_port) const {
    if (!address.empty()) {
      if (!isDottedIpv4(address)) {
        throw cli::UsageError(
            "--address: expected an IPv4 address in dotted decimal (127.0.0.1, 0.0.0.0), got '" + address +
            "'");
      }
      *params_address = address;
    }
    if (port >= 0) *params_port = static_cast<uint16_t>(port);
  }
};

}  // namespace vpsc::web
