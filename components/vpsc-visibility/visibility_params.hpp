// vpsc-visibility's params (params/nodes/visibility.yaml), DDS-free: loaded and validated before any DDS
// entity exists, and unit-tested (tests/unit/test_node_params.cpp). The markers themselves (dictionary, side,
// ids) are the robot pair file's manipulator.markers, checked by the node, which loads the pair.
#pragma once

#include <string>

#include "vpsc/yaml_util.hpp"

namespace vpsc {

struct VisibilityNodeParams {
  /// ray_cast: joint states + the scene, rays from the camera to the tool (simulation); marker: ArUco
  /// detection on vpsc/camera/image (hardware, or a rendered camera).
  enum class Backend { kRayCast, kMarker };

  std::string pair_file;   ///< `pair`, resolved against the params file ("" if absent: --pair must be given)
  std::string scene_file;  ///< `scene`, likewise (the ray_cast backend's)
  Backend backend = Backend::kRayCast;
  double max_rate_hz = 125.0;          ///< ray_cast: reports per second at most (on new joint states only)
  double joint_state_timeout_s = 0.2;  ///< no joint states for this long: no report (the arbiter times out)
  /// `marker` (required with backend marker, checked whenever given):
  double marker_min_side_px =
      10.0;  ///< a marker smaller in the image is not trusted: reported as not visible
  bool marker_arm_occlusion =
      true;  ///< a seen marker counts only if the arms' own links leave the tool in view

  /// Reads every key of the file's map; throws ConfigError naming the file, the key, the value and what is
  /// valid. Unknown keys are refused.
  static VisibilityNodeParams load(const YamlMap& m);
};

}  // namespace vpsc
