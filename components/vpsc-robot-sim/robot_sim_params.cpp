#include "robot_sim_params.hpp"

#include "vpsc/errors.hpp"

namespace vpsc {

RobotSimNodeParams RobotSimNodeParams::load(const YamlMap& m) {
  m.allowOnly({"pair", "scene", "command_topic", "rate_hz", "publish_rate_hz", "command_timeout_s",
               "max_command_offset_rad", "collision_check_rate_hz", "start"});
  RobotSimNodeParams p;
  if (m.has("pair")) p.pair_file = resolveRelativeTo(m.file(), m.string("pair"));
  if (m.has("scene")) p.scene_file = resolveRelativeTo(m.file(), m.string("scene"));
  const std::string topic = m.string("command_topic");
  if (topic == kJointCommandsName) {
    p.command_topic = CommandTopic::kJointCommands;
  } else if (topic != kSafeJointCommandsName) {
    throw ConfigError(m.where("command_topic") + ": expected '" + kSafeJointCommandsName +
                      "' (behind vpsc-safety-gate) or '" + kJointCommandsName +
                      "' (the solver's, unchecked), got '" + topic + "'");
  }
  p.rate_hz = m.number("rate_hz", 10.0, 5000.0, "Hz");
  p.publish_rate_hz = m.number("publish_rate_hz", 1.0, 2000.0, "Hz");
  p.command_timeout_s = m.number("command_timeout_s", 0.005, 10.0, "s");
  p.max_command_offset_rad = m.number("max_command_offset_rad", 0.01, 10.0, " rad");
  p.collision_check_rate_hz = m.number("collision_check_rate_hz", 0.0, 1000.0, "Hz");
  const YamlMap start = m.map("start");
  start.allowOnly({"manipulator", "camera_arm"});
  int arm = 0;
  for (const char* key : {"manipulator", "camera_arm"}) {
    const std::string value = start.string(key);
    if (value == "pair") {
      p.start[arm] = Start::kPair;
    } else if (value == "scene") {
      p.start[arm] = Start::kScene;
    } else if (value == "auto") {
      p.start[arm] = Start::kAuto;
    } else {
      throw ConfigError(start.where(key) +
                        ": expected 'pair' (the pair file's start configuration), 'scene' (the scene "
                        "file's configuration for the pair) or 'auto' (the scene's if it has one, else "
                        "the pair's), got '" +
                        value + "'");
    }
    ++arm;
  }
  return p;
}

}  // namespace vpsc
