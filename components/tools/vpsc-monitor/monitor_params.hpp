// vpsc-monitor's params (params/nodes/monitor.yaml), DDS-free: loaded and validated before any DDS entity
// exists, and unit-tested (tests/unit/test_node_params.cpp).
#pragma once

#include <string>

#include "vpsc/yaml_util.hpp"

namespace vpsc {

struct MonitorNodeParams {
  std::string pair_file;   ///< `pair`, resolved against the params file ("" if absent: --pair must be given)
  std::string scene_file;  ///< `scene`, likewise
  double collision_check_rate_hz =
      50.0;                      ///< its own collision checks of the measured joint states per second
  double status_period_s = 0.5;  ///< the live status line's period

  /// Reads every key of the file's map; throws ConfigError naming the file, the key, the value and what is
  /// valid. Unknown keys are refused.
  static MonitorNodeParams load(const YamlMap& m);
};

}  // namespace vpsc
