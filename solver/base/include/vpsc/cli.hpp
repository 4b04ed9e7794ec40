// Small command-line helpers shared by the project's executables: every flag value is validated and a bad one
// is reported with the flag's name and what would be valid.
#pragma once

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vpsc::cli {

/// A command-line error: the message is printed with the usage text and the program exits with status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline double parseNumber(const std::string& flag, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream os;
    os << flag << ": expected a number in [" << lo << ", " << hi << "], got '" << text << "'";
    throw UsageError(os.str());
  }
  return v;
}

inline long parseInteger(const std::string& flag, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo || v > hi) {
    std::ostringstream os;
    os << flag << ": expected a whole number in [" << lo << ", " << hi << "], got '" << text << "'";
    throw UsageError(os.str());
  }
  return v;
}

/// "a,b,c" -> {"a", "b", "c"}; empty items are errors.
inline std::vector<std::string> parseList(const std::string& flag, const std::string& text) {
  std::vector<std::string> items;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) throw UsageError(flag + ": empty item in the comma-separated list '" + text + "'");
    items.push_back(item);
  }
  if (items.empty()) throw UsageError(flag + ": expected a comma-separated list, got ''");
  return items;
}

/// Each item of `items` must be one of `valid`.
inline void checkChoices(const std::string& flag, const std::vector<std::string>& items,
                         const std::vector<std::string>& valid) {
  for (const std::string& item : items) {
    bool ok = false;
    for (const std::string& v : valid) ok = ok || v == item;
    if (!ok) {
      std::string list;
      for (const std::string& v : valid) list += (list.empty() ? "" : ", ") + v;
      throw UsageError(flag + ": unknown value '" + item + "'; valid: " + list);
    }
  }
}

/// Walks argv; value(i) returns the next argument or throws a UsageError naming the flag.
class Args {
 public:
  Args(int argc, char** argv) : args_(argv + 1, argv + argc) {}
  bool done() const { return i_ >= args_.size(); }
  const std::string& next() { return args_[i_++]; }
  std::string value(const std::string& flag) {
    if (done()) throw UsageError(flag + ": missing value");
    return args_[i_++];
  }

 private:
  std::vector<std::string> args_;
  size_t i_ = 0;
};

}  // namespace vpsc::cli
