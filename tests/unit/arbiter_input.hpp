// The arbiter tests' standard update input: camera 0.7 m above the visual target, looking straight down.
#pragma once

#include "vpsc/viewpoint_arbiter.hpp"

namespace vpsc::test {

inline ArbiterInput arbiterInput(bool visible) {
  ArbiterInput in;
  in.dt_s = 0.008;
  in.ee_visible = visible;
  in.ee_visual_target_W = Eigen::Vector3d(0.5, -0.3, 0.2);
  in.camera_position_W = Eigen::Vector3d(0.5, -0.3, 0.9);
  in.camera_rotation_W = uprightLookRotation(Eigen::Vector3d(0, 0, -1));
  return in;
}

}  // namespace vpsc::test
