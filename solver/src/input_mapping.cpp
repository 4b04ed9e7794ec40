#include "vpsc/input_mapping.hpp"

#include <algorithm>
#include <cmath>

#include "vpsc/errors.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {

InputMappingParams InputMappingParams::fromYaml(const YamlMap& m) {
  InputMappingParams p;
  m.allowOnly({"translation_scale", "rotation_scale", "nudge_full_scale_m", "nudge_deadband_m",
               "exploration_full_scale_rad", "exploration_deadband_rad", "max_hand_speed_m_s"});
  if (m.has("translation_scale")) p.translation_scale = m.number("translation_scale", 0.01, 10.0);
  if (m.has("rotation_scale")) p.rotation_scale = m.number("rotation_scale", 0.0, 2.0);
  if (m.has("nudge_full_scale_m")) p.nudge_full_scale_m = m.number("nudge_full_scale_m", 0.01, 1.0, "m");
  if (m.has("nudge_deadband_m")) p.nudge_deadband_m = m.number("nudge_deadband_m", 0.0, 0.2, "m");
  if (m.has("exploration_full_scale_rad"))
    p.exploration_full_scale_rad = m.number("exploration_full_scale_rad", 0.05, 3.0, "rad");
  if (m.has("exploration_deadband_rad"))
    p.exploration_deadband_rad = m.number("exploration_deadband_rad", 0.0, 1.0, "rad");
  if (m.has("max_hand_speed_m_s")) p.max_hand_speed_m_s = m.number("max_hand_speed_m_s", 0.1, 100.0, "m/s");
  if (p.nudge_deadband_m >= p.nudge_full_scale_m) {
    throw ConfigError(m.where("nudge_deadband_m") + ": must be below nudge_full_scale_m");
  }
  return p;
}

const Eigen::Matrix3d& trackingToOptical() {
  static const Eigen::Matrix3d M = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  return M;
}

namespace {
/// Why the manipulator hand's sample cannot move the goal (static text, each ending in the hold), or nullptr.
/// Lost tracking first: a controller that is not tracked may carry any pose.
const char* whyManipulatorSampleInvalid(const ControllerSample& c) {
  if (!c.tracking_valid) return "manipulator controller not tracked: goal held, press the clutch again";
  if (!c.position_T.allFinite() || !c.orientation_T.coeffs().allFinite())
    return "manipulator controller pose is not finite: goal held, press the clutch again";
  if (!(std::abs(c.orientation_T.norm() - 1.0) < 1e-3)) {
    return "manipulator controller orientation is not a unit quaternion (|q| off 1 by 1e-3 or more): goal "
           "held, press the clutch again";
  }
  return nullptr;
}

/// The same checks for the camera hand (its invalid samples only stop the nudge and the exploration input).
bool sampleValid(const ControllerSample& c) {
  return whyManipulatorSampleInvalid(c) == nullptr;
}

/// |v| scaled from the deadband (0) to full scale (1), clamped.
Eigen::Vector3d shaped(const Eigen::Vector3d& v, double deadband, double full_scale) {
  const double n = v.norm();
  if (n <= deadband) return Eigen::Vector3d::Zero();
  return v / n * std::min(1.0, (n - deadband) / (full_scale - deadband));
}
}  // namespace

void InputMapper::reset(const EeGoal& current_ee) {
  out_ = MapperOutput();
  out_.goal = current_ee;
  out_.goal.orientation_W.normalize();
  initialized_ = true;
  have_previous_ = false;
  clutch_armed_ = true;  // a clutch already held at start engages (motion is relative: no jump)
  nudge_held_ = false;
  exploration_button_ = false;
}

const MapperOutput& InputMapper::update(const MapperInput& in) {
  out_.status = "";
  if (!initialized_) {
    out_.status = "waiting for the manipulator's pose";
    return out_;
  }
  const ControllerSample& hand = in.controllers[0];
  const char* invalid = whyManipulatorSampleInvalid(hand);
  if (!invalid && !in.R_W_camera.allFinite())
    invalid = "camera orientation is not finite: goal held, press the clutch again";
  const bool clutch = (hand.buttons & kButtonClutch) != 0;
  if (invalid) {
    out_.engaged = false;
    clutch_armed_ = false;
    have_previous_ = false;
    out_.status = invalid;
  } else {
    if (!clutch) clutch_armed_ = true;
    bool jump = false;
    if (have_previous_) {
      const double dt = in.time_s - previous_time_s_;
      const double moved = (hand.position_T - previous_.position_T).norm();
      jump = dt > 0.0 && moved > params_.max_hand_speed_m_s * std::max(dt, 1e-3);
    }
    if (jump) {
      out_.engaged = false;
      clutch_armed_ = false;
      out_.status = "controller jumped (tracking glitch): goal held, press the clutch again";
    } else if (clutch && clutch_armed_) {
      if (out_.engaged && have_previous_) {
        const Eigen::Matrix3d C = in.R_W_camera * trackingToOptical();  // tracking -> world, via the screen
        out_.goal.position_W += params_.translation_scale * (C * (hand.position_T - previous_.position_T));
        const Eigen::AngleAxisd d(hand.orientation_T * previous_.orientation_T.inverse());
        if (params_.rotation_scale > 0.0 && std::abs(d.angle()) > 1e-12) {
          const Eigen::AngleAxisd d_W(params_.rotation_scale * d.angle(), C * d.axis());
          out_.goal.orientation_W = (Eigen::Quaterniond(d_W) * out_.goal.orientation_W).normalized();
        }
      }
      out_.engaged = true;
    } else {
      out_.engaged = false;
      if (clutch && !clutch_armed_) out_.status = "release and press the clutch again to engage";
    }
    previous_ = hand;
    previous_time_s_ = in.time_s;
    have_previous_ = true;
  }

  // The camera hand: nudge while its trigger is held, exploration toggled by its menu button.
  const ControllerSample& cam = in.controllers[1];
  const bool cam_valid = sampleValid(cam);
  const bool nudge = cam_valid && (cam.buttons & kButtonNudge) != 0;
  if (nudge && !nudge_held_) nudge_origin_T_ = cam.position_T;
  nudge_held_ = nudge;
  out_.nudge_camera = nudge ? shaped(trackingToOptical() * (cam.position_T - nudge_origin_T_),
                                     params_.nudge_deadband_m, params_.nudge_full_scale_m)
                            : Eigen::Vector3d::Zero();
  const bool toggle = cam_valid && (cam.buttons & kButtonExploration) != 0;
  if (toggle && !exploration_button_) {
    out_.exploration = !out_.exploration;
    exploration_reference_T_ = cam.orientation_T;
  }
  exploration_button_ = toggle;
  out_.exploration_velocity_camera.setZero();
  if (out_.exploration && cam_valid) {
    // Turning the controller left/up moves the look-at point left/up on the screen.
    const Eigen::AngleAxisd d(cam.orientation_T * exploration_reference_T_.inverse());
    const Eigen::Vector3d w_T = d.angle() * d.axis();
    const Eigen::Vector3d v(-w_T.y(), -w_T.x(), 0.0);
    out_.exploration_velocity_camera =
        shaped(v, params_.exploration_deadband_rad, params_.exploration_full_scale_rad);
  }
  return out_;
}

}  // namespace vpsc
