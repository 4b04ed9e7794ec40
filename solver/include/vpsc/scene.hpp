// The static environment: convex primitives (boxes, cylinders, spheres) in the world frame, from a scene
// file.
#pragma once

#include <string>
#include <vector>

#include "vpsc/geometry.hpp"

namespace vpsc {

struct Scene {
  std::string name;
  std::string file;  ///< where it was loaded from ("" for scenes built in code)
  std::vector<Shape> objects;

  /// Loads `params/scenes/*.yaml` (format in the README): keys `name`, `description`, `objects`; each object
  /// has `name`, `type` (box | cylinder | sphere), `pose` {xyz, rpy} of its centre in the world frame, and
  /// `size` [x, y, z] full extents (box), `radius` (sphere), `radius` + `length` (cylinder along local z).
  /// Throws ConfigError naming the file and key for anything malformed.
  static Scene loadFile(const std::string& path);
};

}  // namespace vpsc
