// Shared by the fuzz targets: the input as a file (the loaders under test read files, as they do in use).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace vpsc::fuzz {

/// A private scratch folder for this process under $TMPDIR (run.sh points it into the build folder and
/// removes it): DIR/pairs (inputs are written there) and DIR/robots (the project's URDFs, so a pair file's
/// "../robots/ur5.urdf" resolves as it does from params/pairs/).
inline const std::string& scratchDir() {
  static const std::string dir = [] {
    const std::string d =
        std::filesystem::temp_directory_path().string() + "/vpsc-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(d + "/pairs");
    std::error_code ignored;
    std::filesystem::create_directory_symlink(std::string(VPSC_PARAMS_DIR) + "/robots", d + "/robots",
                                              ignored);
    return d;
  }();
  return dir;
}

/// Writes the bytes to DIR/pairs/input<ext> and returns the path.
inline std::string writeInput(const uint8_t* data, size_t size, const std::string& ext) {
  const std::string path = scratchDir() + "/pairs/input" + ext;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace vpsc::fuzz
