// The operator's two virtual hands driven by a velocity device (a SpaceMouse, a gamepad): the same model as the
// browser console's (components/vpsc-console/web/hand.js), in C++ and driven by a params file. Each tick takes
// the device's state and the time since the previous tick, integrates the device's velocities into hand poses
// and gives both controllers of an operator-input packet. Tracking frame (OpenVR's, as vpsc-input-mapper
// expects): x = the operator's right, y = up, z = towards the operator; metres, unit quaternions.
// Controller 0 = right hand = manipulator (clutch), controller 1 = left hand = camera (nudge, exploration).
// DDS-free and device-library-free (portable: the Windows build compiles it).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "device_source.hpp"
#include "operator_packet.hpp"

namespace vpsc::input {

/// One term of a tracking axis's input: `sign` (+1 or -1) times device axis `axis` (an index into the
/// device's axisNames()), after its dead zone.
struct AxisTerm {
  int axis = 0;
  double sign = 1.0;
};

/// What the hands do with a device's axes and buttons (input_device_params.hpp reads it from a file).
struct HandsParams {
  /// A longer tick (a stalled loop) is integrated as this long, s: the hands never leap.
  double max_step_s = 0.1;
  /// Tracking x, y, z <- the sum of these terms, clamped to [-1, 1] (1 = full deflection).
  std::array<std::vector<AxisTerm>, 3> translation;
  /// Turning about tracking x, y, z <- the sum of these terms, clamped to [-1, 1].
  std::array<std::vector<AxisTerm>, 3> rotation;
  /// Below this deflection an axis gives nothing; above it the rest is rescaled so that the zone's edge is 0
  /// and full deflection is 1 (so the motion starts smoothly at the edge, not with a step).
  double dead_zone = 0.15;
  /// Axis pairs (a stick's x and y) whose dead zone is radial: on the pair's length, not per axis (a stick
  /// pushed diagonally does not stick to the axes).
  std::vector<std::array<int, 2>> radial_pairs;
  /// Speed of the hand at full deflection of each tracking axis, m/s; rate of turning about each, rad/s.
  Eigen::Vector3d translation_speed_m_s{0.25, 0.25, 0.25};
  Eigen::Vector3d rotation_rate_rad_s{1.5, 1.5, 1.5};
  /// No hand moves faster than this between two ticks, m/s (the mapper takes a faster motion, above its
  /// max_hand_speed_m_s of 5, for a tracking glitch and disengages).
  double max_hand_speed_m_s = 1.0;
  /// No hand turns faster than this between two ticks, rad/s.
  double max_turn_rate_rad_s = 6.283185307179586;
  /// The nudge offset (the left hand pushed from where it rests) stays within this per axis, m, and returns
  /// to zero at nudge_return_speed_m_s once the nudge is released.
  double nudge_limit_m = 0.15;
  double nudge_return_speed_m_s = 0.5;
  /// The left hand's look-around turn (about each tracking axis) stays within this, rad; it starts from zero
  /// at each exploration press.
  double look_limit_rad = 0.6;
  /// Buttons (indices into the device's buttonNames()), -1 for none: clutch (held: the manipulator follows),
  /// nudge (held: the translation axes push the left hand and the rotation axes turn it), exploration (each
  /// press: one exploration press edge).
  int clutch_button = -1, nudge_button = -1, exploration_button = -1;
  /// Buttons that turn the left hand's look-around at look_rate_rad_s (the gamepad's D-pad), -1 for none:
  /// yaw left / right (about +y / -y), pitch up / down (about +x / -x).
  int look_left_button = -1, look_right_button = -1, look_up_button = -1, look_down_button = -1;
  double look_rate_rad_s = 1.0;
};

/// Where the hands start, tracking frame, m: where hand.js starts them (about where a seated operator holds
/// controllers; only the hands' motion matters to the mapper).
constexpr double kRightHandStart_m[3] = {0.2, 1.0, -0.3};
constexpr double kLeftHandStart_m[3] = {-0.2, 1.0, -0.3};

class DeviceHands {
 public:
  explicit DeviceHands(const HandsParams& params);

  /// One tick: the device's state now and the time since the previous tick (clamped to [0, max_step_s]; a
  /// non-finite one is 0). Returns the two controllers to send (0: right hand, 1: left hand), both tracked.
  /// - not connected, or lost since the last poll even if connected again (lost_since_last_poll): every
  ///   button released in this very tick, no motion; the clutch then needs its button
  ///   seen released and pressed again once the device is back (also at start: a button already held when
  ///   the device is first seen does not engage);
  /// - exploration: every press (a down edge of the button, or a press the backend counted inside one poll)
  ///   becomes one packet with the exploration bit, after a packet without it, never merged nor lost while
  ///   the device stays connected (a press queued when the device is lost is dropped with the other buttons).
  std::array<ControllerSample, 2> step(const DeviceSnapshot& snapshot, double dt_s);

  /// Whether the clutch button would engage now (connected, and pressed freshly since the device was seen).
  bool clutchArmed() const { return clutch_armed_; }
  /// Presses of the exploration button not yet sent.
  int explorationPending() const { return exploration_pending_; }
  const Eigen::Vector3d& rightPosition_m() const { return right_position_m_; }
  const Eigen::Quaterniond& rightOrientation() const { return right_orientation_; }
  const Eigen::Vector3d& nudgeOffset_m() const { return nudge_offset_m_; }
  /// The left hand's look-around turn about tracking x, y, z, rad.
  const Eigen::Vector3d& look_rad() const { return look_rad_; }

  /// The device's axes after the dead zones (radial for the pairs, per axis for the rest), each in [-1, 1].
  std::vector<double> pastDeadZones(const std::vector<double>& axes) const;

 private:
  Eigen::Vector3d mapped(const std::array<std::vector<AxisTerm>, 3>& map, const std::vector<double>& axes) const;
  std::array<ControllerSample, 2> controllers(uint32_t right_buttons, uint32_t left_buttons) const;

  HandsParams p_;
  Eigen::Vector3d right_position_m_, left_position_m_, nudge_offset_m_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond right_orientation_ = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond left_orientation_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d look_rad_ = Eigen::Vector3d::Zero();
  bool clutch_armed_ = false;
  bool exploration_sent_last_ = false;
  bool exploration_was_down_ = false;
  bool connected_last_ = false;
  int exploration_pending_ = 0;
};

}  // namespace vpsc::input
