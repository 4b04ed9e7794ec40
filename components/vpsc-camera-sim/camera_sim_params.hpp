// vpsc-camera-sim's params (params/nodes/camera-sim.yaml), DDS-free: loaded and validated before the renderer
// or any DDS entity exists, and unit-tested (tests/unit/test_node_params.cpp). The image size against the
// robot pair's camera (same aspect ratio) is checked by the node, which loads the pair.
#pragma once

#include <string>

#include "vpsc/yaml_util.hpp"

namespace vpsc {

struct CameraSimNodeParams {
  std::string pair_file;   ///< `pair`, resolved against the params file ("" if absent: --pair must be given)
  std::string scene_file;  ///< `scene`, likewise
  int width_px = 640;      ///< `image_size` [w, h], px: the pair's camera size, or scaled (same aspect ratio)
  int height_px = 360;
  int samples = 4;                     ///< multisample anti-aliasing, 1 (none) to 8
  double rate_hz = 30.0;               ///< frames per second
  double joint_state_timeout_s = 0.2;  ///< no joint states for this long: no images (a frozen view would lie)
  double snapshot_every_s =
      5.0;        ///< with --snapshots: a PNG this often; 0: none (then --snapshots is refused)
  int nice = 10;  ///< the process's priority below the solver's, 0-19

  /// Reads every key of the file's map; throws ConfigError naming the file, the key, the value and what is
  /// valid. Unknown keys are refused.
  static CameraSimNodeParams load(const YamlMap& m);
};

}  // namespace vpsc
