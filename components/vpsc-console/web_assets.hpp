// The console's page (components/vpsc-console/web/: index.html, the CSS, the ES modules, the icon), compiled
// into the executable at build time (embed_web.cmake): the page the console serves is always the one it was
// built with, and nothing beside the executable is needed.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace vpsc::console {

struct EmbeddedFile {
  const char* path;           ///< the URL path: "/" + the file's path under web/ ("/console.js")
  const unsigned char* data;  ///< the file's bytes, unchanged
  size_t size;                ///< bytes
};

/// Every file of web/, sorted by path. Static data: safe from any thread.
const std::vector<EmbeddedFile>& embeddedWebFiles();

}  // namespace vpsc::console
