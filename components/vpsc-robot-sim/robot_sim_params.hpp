// vpsc-robot-sim's params (params/nodes/robot-sim.yaml), DDS-free: loaded and validated before any DDS
// entity exists, and unit-tested (tests/unit/test_node_params.cpp).
#pragma once

#include <string>

#include "vpsc/yaml_util.hpp"

namespace vpsc {

struct RobotSimNodeParams {
  /// The topic the simulated drivers follow. The names are the topic table's (components/runtime/topics.hpp;
  /// the unit test checks that they agree).
  enum class CommandTopic { kSafeJointCommands, kJointCommands };
  static constexpr const char* kSafeJointCommandsName = "vpsc/safe_joint_commands";
  static constexpr const char* kJointCommandsName = "vpsc/joint_commands";
  /// Where each arm starts: the pair file's start configuration, the scene file's configuration for the
  /// pair, or the scene's if it has one, else the pair's.
  enum class Start { kPair, kScene, kAuto };

  std::string pair_file;   ///< `pair`, resolved against the params file ("" if absent: --pair must be given)
  std::string scene_file;  ///< `scene`, likewise
  CommandTopic command_topic = CommandTopic::kSafeJointCommands;
  double rate_hz = 500.0;                 ///< integration steps per second
  double publish_rate_hz = 125.0;         ///< joint states per second (per arm)
  double command_timeout_s = 0.1;         ///< no command for this long (this process's clock): hold position
  double max_command_offset_rad = 0.5;    ///< a command further than this from the arm is refused (a jump)
  double collision_check_rate_hz = 50.0;  ///< collision checks per second; 0: off
  Start start[2] = {Start::kAuto, Start::kAuto};  ///< per arm: [0] manipulator, [1] camera arm

  /// Reads every key of the file's map; throws ConfigError naming the file, the key, the value and what is
  /// valid. Unknown keys are refused.
  static RobotSimNodeParams load(const YamlMap& m);
};

}  // namespace vpsc
