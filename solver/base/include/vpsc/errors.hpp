// Error type for everything read from outside the program (URDFs, params, scenes, command lines).
#pragma once

#include <stdexcept>
#include <string>

namespace vpsc {

/// Thrown at configuration time only (never from a solve). The message names the file, the field or key, the
/// offending value and what would be valid.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace vpsc
