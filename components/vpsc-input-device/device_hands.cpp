#include "device_hands.hpp"

#include <algorithm>
#include <cmath>

namespace vpsc::input {

namespace {

/// `v` past a dead zone of `zone`, rescaled so the zone's edge is 0 and full deflection 1 (hand.js's
/// pastDeadzone).
double pastZone(double v, double zone) {
  const double m = std::abs(v);
  if (!(m > zone)) return 0.0;  // NaN too
  return std::copysign(std::min(1.0, (m - zone) / (1.0 - zone)), v);
}

/// `d` cut to length `max` (a step longer than the limit keeps its direction).
Eigen::Vector3d limited(const Eigen::Vector3d& d, double max) {
  const double n = d.norm();
  return n > max ? Eigen::Vector3d(d * (max / n)) : d;
}

/// The rotation by the rotation vector `r` (rad, tracking frame).
Eigen::Quaterniond fromRotationVector(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle < 1e-15) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle));
}

bool bit(uint64_t bits, int index) {
  return index >= 0 && index < 64 && ((bits >> index) & 1u) != 0;
}

}  // namespace

DeviceHands::DeviceHands(const HandsParams& params)
    : p_(params),
      right_position_m_(kRightHandStart_m[0], kRightHandStart_m[1], kRightHandStart_m[2]),
      left_position_m_(kLeftHandStart_m[0], kLeftHandStart_m[1], kLeftHandStart_m[2]) {}

std::vector<double> DeviceHands::pastDeadZones(const std::vector<double>& axes) const {
  std::vector<double> out(axes.size(), 0.0);
  std::vector<bool> radial(axes.size(), false);
  for (const auto& pair : p_.radial_pairs) {
    const size_t a = static_cast<size_t>(pair[0]), b = static_cast<size_t>(pair[1]);
    if (a >= axes.size() || b >= axes.size()) continue;
    radial[a] = radial[b] = true;
    const double x = std::clamp(axes[a], -1.0, 1.0), y = std::clamp(axes[b], -1.0, 1.0);
    const double m = std::hypot(x, y);
    if (!(m > p_.dead_zone)) continue;  // NaN too: nothing
    const double s = std::min(1.0, (m - p_.dead_zone) / (1.0 - p_.dead_zone)) / m;
    out[a] = x * s;
    out[b] = y * s;
  }
  for (size_t i = 0; i < axes.size(); ++i) {
    if (!radial[i]) out[i] = pastZone(std::clamp(axes[i], -1.0, 1.0), p_.dead_zone);
  }
  return out;
}

Eigen::Vector3d DeviceHands::mapped(const std::array<std::vector<AxisTerm>, 3>& map,
                                    const std::vector<double>& axes) const {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    double sum = 0.0;
    for (const AxisTerm& t : map[static_cast<size_t>(k)]) {
      if (t.axis >= 0 && static_cast<size_t>(t.axis) < axes.size()) sum += t.sign * axes[static_cast<size_t>(t.axis)];
    }
    v[k] = std::clamp(sum, -1.0, 1.0);
  }
  return v;
}

std::array<ControllerSample, 2> DeviceHands::step(const DeviceSnapshot& snapshot, double dt_s) {
  const double dt = std::clamp(std::isfinite(dt_s) ? dt_s : 0.0, 0.0, p_.max_step_s);
  // Lost and back inside one poll (lost_since_last_poll) is a loss as well: this tick is a disconnected one.
  const bool connected = snapshot.connected && !snapshot.lost_since_last_poll;
  // Lost: everything released now, and the clutch must be seen released again before it engages (a pad
  // that comes back with its shoulder held, e.g. squeezed in a hand while re-plugged, must not move the arm).
  const uint64_t held = connected ? snapshot.buttons : 0;
  const uint64_t pressed = connected ? snapshot.pressed_since_last_poll : 0;
  if (!connected) {
    clutch_armed_ = false;
    exploration_pending_ = 0;
    exploration_was_down_ = false;
  } else if (!bit(held, p_.clutch_button) || bit(pressed, p_.clutch_button)) {
    // Released now, or a press counted in this poll (which implies it was released before it).
    clutch_armed_ = true;
  }
  const bool clutch = connected && clutch_armed_ && bit(held, p_.clutch_button);
  const bool nudging = connected && bit(held, p_.nudge_button);

  // Exploration: a press edge seen by the backend, or by the held state between two ticks -- but a button
  // already held when the device appears is not a press (as for the clutch).
  const bool exploration_down = bit(held, p_.exploration_button);
  if (connected) {
    const bool edge = bit(pressed, p_.exploration_button) ||
                      (exploration_down && !exploration_was_down_ && connected_last_);
    if (edge) ++exploration_pending_;
  }
  exploration_was_down_ = exploration_down;
  connected_last_ = connected;

  std::vector<double> axes = connected ? pastDeadZones(snapshot.axes) : std::vector<double>{};
  const Eigen::Vector3d translation = mapped(p_.translation, axes).cwiseProduct(p_.translation_speed_m_s);
  const Eigen::Vector3d rotation = mapped(p_.rotation, axes).cwiseProduct(p_.rotation_rate_rad_s);
  const double max_step_m = p_.max_hand_speed_m_s * dt, max_turn_rad = p_.max_turn_rate_rad_s * dt;

  // The right hand moves and turns unless the nudge routes the axes to the left hand.
  if (!nudging) {
    right_position_m_ += limited(translation * dt, max_step_m);
    right_orientation_ = (fromRotationVector(limited(rotation * dt, max_turn_rad)) * right_orientation_).normalized();
  }
  // The nudge offset: pushed while nudging (within the limit per axis), back to zero once released.
  Eigen::Vector3d offset;
  if (nudging) {
    offset = (nudge_offset_m_ + translation * dt).cwiseMax(-p_.nudge_limit_m).cwiseMin(p_.nudge_limit_m);
  } else {
    const double n = nudge_offset_m_.norm(), back = p_.nudge_return_speed_m_s * dt;
    offset = n > back ? Eigen::Vector3d(nudge_offset_m_ * (1.0 - back / n)) : Eigen::Vector3d::Zero();
  }
  nudge_offset_m_ += limited(offset - nudge_offset_m_, max_step_m);
  // The look-around: the rotation axes while nudging, and the look buttons, within the limit.
  Eigen::Vector3d look_rate = nudging ? rotation : Eigen::Vector3d::Zero();
  const auto button = [&](int b) { return bit(held, b) ? 1.0 : 0.0; };
  look_rate[1] += (button(p_.look_left_button) - button(p_.look_right_button)) * p_.look_rate_rad_s;
  look_rate[0] += (button(p_.look_up_button) - button(p_.look_down_button)) * p_.look_rate_rad_s;
  look_rad_ = (look_rad_ + limited(look_rate * dt, max_turn_rad)).cwiseMax(-p_.look_limit_rad).cwiseMin(p_.look_limit_rad);

  // One exploration press per packet, each after a packet without it (the mapper toggles on the press edge).
  uint32_t exploration = 0;
  if (exploration_pending_ > 0 && !exploration_sent_last_) {
    exploration = kPacketButtonExploration;
    --exploration_pending_;
    look_rad_.setZero();  // the look-around starts from here, as in hand.js
  }
  exploration_sent_last_ = exploration != 0;
  return controllers(clutch ? kPacketButtonClutch : 0u, (nudging ? kPacketButtonNudge : 0u) | exploration);
}

std::array<ControllerSample, 2> DeviceHands::controllers(uint32_t right_buttons, uint32_t left_buttons) const {
  std::array<ControllerSample, 2> c;
  const auto put = [](ControllerSample& s, uint32_t buttons, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    s.tracking_valid = true;  // virtual hands are always tracked
    s.buttons = buttons;
    for (int i = 0; i < 3; ++i) s.position[i] = p[i];
    s.orientation[0] = q.x();
    s.orientation[1] = q.y();
    s.orientation[2] = q.z();
    s.orientation[3] = q.w();
  };
  put(c[0], right_buttons, right_position_m_, right_orientation_);
  // hand.js's order: pitch (about x), then yaw (about y), here with roll (about z) last.
  const Eigen::Quaterniond look = Eigen::AngleAxisd(look_rad_[2], Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(look_rad_[1], Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(look_rad_[0], Eigen::Vector3d::UnitX());
  put(c[1], left_buttons, left_position_m_ + nudge_offset_m_, (look * left_orientation_).normalized());
  return c;
}

}  // namespace vpsc::input
