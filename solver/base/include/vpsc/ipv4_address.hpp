// The IPv4 addresses the network-facing nodes listen on (vpsc-foxglove-bridge, vpsc-console), as their params
// files and flags give them. Dependency-free.
#pragma once

#include <string>

namespace vpsc {

/// Whether `text` is an IPv4 address in dotted decimal ("127.0.0.1"): four numbers 0-255, no leading zeros
/// (an octal reading would differ), nothing else.
bool isDottedIpv4(const std::string& text);

}  // namespace vpsc
