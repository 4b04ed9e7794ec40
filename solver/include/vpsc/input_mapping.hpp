// Operator input -> manipulator EE goal, camera nudge and exploration commands (the input mapper's DDS-free
// core). Mimicry-style relative control (paper section VI-A): while the clutch is held the EE goal moves by
// the controller's motion since the previous sample, expressed in the *current camera view* -- moving the
// hand to the right moves the tool to the right on the operator's screen, moving it away from the operator
// moves the tool away from the camera, whatever the camera's pose. Releasing the clutch freezes the goal, so
// the operator can reposition the hand. Allocation-free per update.
//
// Frames: controller poses are in the input device's tracking frame, x = operator's right, y = up, z =
// towards the operator (OpenVR). The screen shows the camera's optical frame (x right, y down, z forward), so
// tracking -> optical is the rotation diag(1, -1, -1), and optical -> world is the camera's orientation.
#pragma once

#include <Eigen/Geometry>

#include "vpsc/objectives.hpp"

namespace vpsc {

class YamlMap;

struct InputMappingParams {
  double translation_scale = 1.0;           ///< EE metres per hand metre
  double rotation_scale = 1.0;              ///< EE radians per hand radian
  double nudge_full_scale_m = 0.15;         ///< hand offset from the nudge press that gives |g| = 1
  double nudge_deadband_m = 0.01;           ///< smaller offsets give no nudge
  double exploration_full_scale_rad = 0.5;  ///< controller rotation from the toggle that gives full speed
  double exploration_deadband_rad = 0.05;
  /// A hand moving faster than this between two samples is a tracking glitch: the clutch disengages and must
  /// be pressed again (no jump of the goal).
  double max_hand_speed_m_s = 5.0;
  /// Reads the keys of a params-file section (all optional; unknown keys are errors).
  static InputMappingParams fromYaml(const YamlMap& map);
};

/// Controller button bits (the OperatorInput IDL's BUTTON_* constants).
enum : unsigned { kButtonClutch = 1u, kButtonNudge = 2u, kButtonExploration = 4u };

struct ControllerSample {
  bool tracking_valid = false;
  Eigen::Vector3d position_T = Eigen::Vector3d::Zero();  ///< tracking frame, m
  Eigen::Quaterniond orientation_T = Eigen::Quaterniond::Identity();
  unsigned buttons = 0;
};

struct MapperInput {
  double time_s = 0.0;              ///< receiver's clock, s (for the hand-speed check)
  ControllerSample controllers[2];  ///< [0] manipulator hand, [1] camera hand
  /// The camera's optical frame in the world now (for the view-relative mapping).
  Eigen::Matrix3d R_W_camera = Eigen::Matrix3d::Identity();
};

struct MapperOutput {
  EeGoal goal;           ///< the manipulator's tip-link goal, world frame
  bool engaged = false;  ///< the clutch is engaged: the goal follows the hand
  Eigen::Vector3d nudge_camera = Eigen::Vector3d::Zero();  ///< optical frame, |.| <= 1
  bool exploration = false;
  Eigen::Vector3d exploration_velocity_camera = Eigen::Vector3d::Zero();  ///< optical frame, |.| <= 1
  /// Why the goal does not follow the hand, or "" when it does or the clutch is simply released.
  const char* status = "";
};

class InputMapper {
 public:
  explicit InputMapper(InputMappingParams params) : params_(params) {}
  /// The goal starts at `current_ee` (the manipulator's measured pose). A clutch held at that moment engages
  /// (the motion is relative, so there is no jump); after lost tracking or a glitch it must be pressed anew.
  void reset(const EeGoal& current_ee);
  bool initialized() const { return initialized_; }
  /// One operator sample. Non-finite or non-unit poses count as lost tracking. Never throws.
  const MapperOutput& update(const MapperInput& in);
  const MapperOutput& output() const { return out_; }
  const InputMappingParams& params() const { return params_; }

 private:
  InputMappingParams params_;
  MapperOutput out_;
  bool initialized_ = false;
  bool have_previous_ = false;
  bool clutch_armed_ = false;  ///< the clutch was seen released since the last disengagement
  ControllerSample previous_;
  double previous_time_s_ = 0.0;
  bool nudge_held_ = false;
  Eigen::Vector3d nudge_origin_T_ = Eigen::Vector3d::Zero();
  bool exploration_button_ = false;
  Eigen::Quaterniond exploration_reference_T_ = Eigen::Quaterniond::Identity();
};

/// Tracking frame (x right, y up, z towards the operator) -> camera optical frame (x right, y down, z
/// forward).
const Eigen::Matrix3d& trackingToOptical();

}  // namespace vpsc
