// Helpers for the params-file tests: a modified copy of a shipped file, and the error it must give.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "vpsc/errors.hpp"

namespace vpsc::test {

inline std::string readFile(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// Writes `text` to a unique temporary file, with the shipped files' relative URDF paths made absolute.
inline std::string writeVariant(const std::string& text) {
  static int counter = 0;
  const std::string path = ::testing::TempDir() + "vpsc_variant_" + std::to_string(::getpid()) + "_" +
                           std::to_string(counter++) + ".yaml";
  std::string fixed = text;
  const std::string rel = "urdf: ../robots/", abs = "urdf: " + paramsPath("robots/");
  for (size_t at = fixed.find(rel); at != std::string::npos; at = fixed.find(rel, at + abs.size())) {
    fixed.replace(at, rel.size(), abs);
  }
  std::ofstream(path) << fixed;
  return path;
}

/// Loads a modified copy of a shipped file and expects an error containing all fragments.
template <class Loader>
void expectError(const std::string& shipped, const std::string& from, const std::string& to, Loader load,
                 const std::vector<std::string>& fragments) {
  const std::string original = readFile(paramsPath(shipped));
  const size_t at = original.find(from);
  ASSERT_NE(at, std::string::npos) << "'" << from << "' not in " << shipped;
  std::string text = original;
  text.replace(at, from.size(), to);
  const std::string path = writeVariant(text);
  try {
    load(path);
    ADD_FAILURE() << "expected an error after replacing '" << from << "' with '" << to << "'";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    for (const auto& f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
  std::filesystem::remove(path);
}

}  // namespace vpsc::test
