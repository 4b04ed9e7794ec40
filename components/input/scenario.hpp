// A scripted operator (params/scenarios/*.yaml): both controllers' poses over time as key frames (linear /
// slerp in between), clutch, nudge and exploration buttons, lost tracking. vpsc-operator-sim publishes it on
// DDS; vpsc-input-send sends it as operator-input UDP packets, as the input PC would. Format:
// docs/components/operator-sim.md#operator-scenarios-paramsscenariosyaml.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "vpsc/yaml_util.hpp"

namespace vpsc::input {

struct Hand {
  Eigen::Vector3d position_T = Eigen::Vector3d::Zero();  ///< m, tracking frame
  Eigen::Quaterniond orientation_T = Eigen::Quaterniond::Identity();
  bool tracked = true;
};

struct KeyFrame {
  double t_s = 0.0;
  Hand hands[2];                 ///< 0: right (manipulator), 1: left (camera)
  unsigned buttons[2] = {0, 0};  ///< input::kPacketButton* bits (= idl/vpsc_msgs.idl's BUTTON_*)
};

struct Scenario {
  std::string name;
  double rate_hz = 90.0;
  std::vector<KeyFrame> frames;  ///< increasing t_s, at least one
  double duration() const { return frames.back().t_s; }
};

/// Throws ConfigError naming the file, key and value.
Scenario loadScenario(const YamlMap& m);
/// The operator at scenario time t: poses interpolated between the surrounding key frames, buttons as of
/// the last one passed.
KeyFrame scenarioAt(const Scenario& s, double t);

}  // namespace vpsc::input
