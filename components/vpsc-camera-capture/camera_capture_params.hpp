// vpsc-camera-capture's params (params/nodes/camera-capture.yaml), DDS-free: loaded and validated before the
// device is opened, and unit-tested (tests/unit/test_node_params.cpp).
#pragma once

#include <string>

#include "vpsc/yaml_util.hpp"

namespace vpsc {

struct CameraCaptureNodeParams {
  std::string device = "/dev/video0";  ///< the V4L2 device of the arm camera
  int width_px = 1280;                 ///< must match the robot pair's camera intrinsics
  int height_px = 720;
  double rate_hz = 30.0;  ///< frames per second asked of the device

  /// Reads every key of the file's map; throws ConfigError naming the file, the key, the value and what is
  /// valid. Unknown keys are refused.
  static CameraCaptureNodeParams load(const YamlMap& m);
};

}  // namespace vpsc
