#include "safety_gate.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vpsc/errors.hpp"

namespace vpsc::safety {

const char* violationName(Violation v) {
  switch (v) {
    case Violation::kNone:
      return "none";
    case Violation::kNotFinite:
      return "not finite";
    case Violation::kMalformed:
      return "malformed";
    case Violation::kStale:
      return "stale";
    case Violation::kRejoin:
      return "rejoin";
    case Violation::kWrongSize:
      return "wrong size";
    case Violation::kJointLimit:
      return "joint limit";
    case Violation::kVelocity:
      return "velocity";
    case Violation::kAcceleration:
      return "acceleration";
    case Violation::kCollision:
      return "collision";
    case Violation::kLatched:
      return "latched";
  }
  return "?";
}

SafetyGate::SafetyGate(const RobotPair& pair, const Scene& scene, const SafetyGateParams& params)
    : pair_(pair), params_(params), kin_(pair), collision_(kin_, scene) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(params.command_timeout_s) || !positive(params.min_step_time_s) ||
      !(params.max_step_time_s >= params.min_step_time_s) || !(params.velocity_tolerance >= 1.0) ||
      !positive(params.acceleration_limit_rad_s2) || !(params.collision_clearance_m >= 0.0) ||
      params.violations_to_latch < 1 || !positive(params.latch_window_s) ||
      !positive(params.max_command_age_s) || !(params.velocity_change_tolerance_rad_s >= 0.0)) {
    throw ConfigError(
        "safety gate params: timeouts, step times, the acceleration limit and the latch window "
        "and the command age must be > 0, max_step_time_s >= min_step_time_s, velocity_tolerance >= 1, "
        "collision_clearance_m >= 0, velocity_change_tolerance_rad_s >= 0, violations_to_latch >= 1");
  }
  theta_ = pair.startConfiguration();
  for (int arm = 0; arm < 2; ++arm) v_[arm] = Eigen::VectorXd::Zero(kin_.model(arm).numJoints());
}

void SafetyGate::reset(const Eigen::VectorXd& theta_measured, double now_s) {
  if (theta_measured.size() != pair_.dof()) {
    throw std::invalid_argument("safety gate reset: expected " + std::to_string(pair_.dof()) + " joints");
  }
  theta_ = theta_measured;
  for (int arm = 0; arm < 2; ++arm) {
    v_[arm].setZero();
    last_command_s_[arm] = now_s;
    have_stamp_[arm] = false;
    holding_[arm] = true;
    rejoin_[arm] = true;
    taken_up_[arm] = 0;
  }
  last_tick_s_ = now_s;
  violation_times_s_.clear();
  latched_ = false;
  initialized_ = true;
}

Eigen::VectorXd SafetyGate::safe(int arm) const {
  return theta_.segment(kin_.offset(arm), kin_.model(arm).numJoints());
}

bool SafetyGate::collides(const Eigen::VectorXd& theta, std::string* what) {
  kin_.update(theta);
  const DistanceReport d = collision_.distances(kin_);
  if (!d.inCollision(params_.collision_clearance_m)) return false;
  if (what) *what = collision_.describe(kin_, d);
  return true;
}

GateDecision SafetyGate::refuse(Violation v, const std::string& reason, double now_s, bool counts) {
  GateDecision d;
  d.violation = v;
  d.reason = reason;
  last_reason_ = reason;
  ++violations_total_;
  if (!counts) return d;
  violation_times_s_.push_back(now_s);
  violation_times_s_.erase(std::remove_if(violation_times_s_.begin(), violation_times_s_.end(),
                                          [&](double t) { return t < now_s - params_.latch_window_s; }),
                           violation_times_s_.end());
  if (static_cast<int>(violation_times_s_.size()) >= params_.violations_to_latch && !latched_) {
    latched_ = true;
    last_reason_ = reason + "; " + std::to_string(violation_times_s_.size()) + " violations within " +
                   std::to_string(params_.latch_window_s).substr(0, 4) + " s: latched until a reset";
  }
  return d;
}

GateDecision SafetyGate::submit(int arm, const Eigen::VectorXd& q, double now_s, double stamp_s,
                                double age_s) {
  GateDecision d = check(arm, q, now_s, stamp_s, age_s);
  if (d.forwarded || (arm != kManipulator && arm != kCameraArm) || d.violation == Violation::kLatched)
    return d;
  holding_[arm] = true;  // refused: the arm brakes from now on (not only after the timeout)
  if (d.violation == Violation::kRejoin) {
    taken_up_[arm] = 0;  // not taken up yet: start counting again
  } else {
    rejoin_[arm] = false;  // its own fault: the sender must continue from where it stops without more faults
  }
  return d;
}

GateDecision SafetyGate::check(int arm, const Eigen::VectorXd& q, double now_s, double stamp_s,
                               double age_s) {
  if (arm != kManipulator && arm != kCameraArm) {
    return refuse(Violation::kMalformed, "command for arm index " + std::to_string(arm), now_s);
  }
  if (!initialized_) return refuse(Violation::kLatched, "no measured configuration yet (reset)", now_s);
  if (latched_) {
    GateDecision d;
    d.violation = Violation::kLatched;
    d.reason = "latched after repeated violations (" + last_reason_ + "): reset needed";
    return d;
  }
  const RobotModel& model = kin_.model(arm);
  const int n = model.numJoints();
  const char* arm_name = arm == kManipulator ? "manipulator" : "camera arm";
  std::ostringstream why;
  why.precision(4);
  if (q.size() != n) {
    why << arm_name << ": " << q.size() << " joints, the model has " << n;
    return refuse(Violation::kWrongSize, why.str(), now_s);
  }
  if (!q.allFinite()) {
    why << arm_name << ": a joint value is not finite";
    return refuse(Violation::kNotFinite, why.str(), now_s);
  }
  if (!std::isfinite(stamp_s) || !(std::abs(age_s) <= params_.max_command_age_s)) {
    why << arm_name << ": stamped " << age_s << " s from the gate's clock (at most "
        << params_.max_command_age_s << " s either way)";
    return refuse(Violation::kStale, why.str(), now_s);
  }
  if (have_stamp_[arm] && !(stamp_s > last_stamp_s_[arm])) {
    why << arm_name << ": stamped " << (last_stamp_s_[arm] - stamp_s)
        << " s before the previous command (out of order or repeated)";
    return refuse(Violation::kStale, why.str(), now_s);
  }
  const Eigen::VectorXd q_safe = safe(arm);
  // A first command after a reset has no previous stamp: one long step's worth.
  const double since = have_stamp_[arm] ? stamp_s - last_stamp_s_[arm] : params_.max_step_time_s;
  const double dt = std::clamp(since, params_.min_step_time_s, params_.max_step_time_s);
  Eigen::VectorXd v = (q - q_safe) / dt;
  // A motion check failing on an arm held after the start or a timeout: the sender (a restarted solver, one
  // that paused) has not caught up with where the arm is yet. Refused, not counted toward the latch.
  const bool rejoining = rejoin_[arm];
  auto motionRefusal = [&](Violation violation) {
    if (!rejoining) return refuse(violation, why.str(), now_s);
    why << " -- the arm is held after " << (have_stamp_[arm] ? "a timeout" : "the start")
        << ": waiting for commands from its held configuration";
    return refuse(Violation::kRejoin, why.str(), now_s, false);
  };
  for (int j = 0; j < n; ++j) {
    const JointInfo& joint = model.joints()[size_t(j)];
    if (q[j] < joint.lower || q[j] > joint.upper) {
      why << arm_name << ": joint '" << joint.name << "' at " << q[j] << " rad, beyond its limits ["
          << joint.lower << ", " << joint.upper << "]";
      return refuse(Violation::kJointLimit, why.str(), now_s);
    }
    if (std::abs(q[j] - q_safe[j]) > params_.velocity_tolerance * joint.max_velocity * dt) {
      why << arm_name << ": joint '" << joint.name << "' would move " << std::abs(q[j] - q_safe[j])
          << " rad in " << dt << " s, above its velocity limit " << joint.max_velocity << " rad/s";
      return motionRefusal(Violation::kVelocity);
    }
    // Against the arm's current safe velocity: the last forwarded command's, the braking one, or zero at rest
    // (a reset, a finished hold) -- so a command cannot stop a braking arm faster than the limit either.
    const double v_before = v_[arm][j];
    if (std::abs(v[j] - v_before) >
        params_.acceleration_limit_rad_s2 * dt + params_.velocity_change_tolerance_rad_s + 1e-9) {
      why << arm_name << ": joint '" << joint.name << "' velocity change " << (v[j] - v_before)
          << " rad/s in " << dt << " s, above the acceleration limit " << params_.acceleration_limit_rad_s2
          << " rad/s^2";
      return motionRefusal(Violation::kAcceleration);
    }
  }
  Eigen::VectorXd theta = theta_;
  theta.segment(kin_.offset(arm), n) = q;
  std::string what;
  if (collides(theta, &what)) {
    why << arm_name << ": the commanded configuration collides: " << what;
    return refuse(Violation::kCollision, why.str(), now_s);
  }
  theta_ = theta;
  v_[arm] = v;
  last_command_s_[arm] = now_s;
  last_stamp_s_[arm] = stamp_s;
  have_stamp_[arm] = true;
  holding_[arm] = false;
  // Taken up after two forwarded commands in a row: only the second has a velocity between two of the
  // sender's own commands (the first's is measured from the held configuration).
  if (rejoin_[arm] && ++taken_up_[arm] >= 2) rejoin_[arm] = false;
  GateDecision d;
  d.forwarded = true;
  return d;
}

void SafetyGate::tick(double now_s) {
  const double dt = now_s - last_tick_s_;
  last_tick_s_ = now_s;
  if (!initialized_ || !(dt > 0.0)) return;
  for (int arm = 0; arm < 2; ++arm) {
    const bool stale = now_s - last_command_s_[arm] > params_.command_timeout_s;
    if (!stale && !latched_ && !holding_[arm]) continue;  // following commands
    if (!holding_[arm] && stale &&
        !latched_) {  // the commands stopped (not refused): take the sender up again
      rejoin_[arm] = true;
      taken_up_[arm] = 0;
    }
    holding_[arm] = true;
    if (v_[arm].isZero()) continue;
    // Brake: every joint's speed falls by the acceleration limit per second, the arm moving on meanwhile;
    // a braking step that would collide stops the arm where it is.
    const RobotModel& model = kin_.model(arm);
    const int n = model.numJoints();
    Eigen::VectorXd v = v_[arm];
    for (int j = 0; j < n; ++j) {
      const double s = std::max(0.0, std::abs(v[j]) - params_.acceleration_limit_rad_s2 * dt);
      v[j] = std::copysign(s, v[j]);
    }
    Eigen::VectorXd theta = theta_;
    Eigen::VectorXd q = safe(arm) + 0.5 * (v_[arm] + v) * dt;
    for (int j = 0; j < n; ++j) {
      const JointInfo& joint = model.joints()[size_t(j)];
      if (q[j] <= joint.lower || q[j] >= joint.upper) {  // braking into a limit: stop at it
        q[j] = std::clamp(q[j], joint.lower, joint.upper);
        v[j] = 0.0;
      }
    }
    theta.segment(kin_.offset(arm), n) = q;
    if (collides(theta, nullptr)) {
      v_[arm].setZero();
      continue;
    }
    theta_ = theta;
    v_[arm] = v;
  }
}

}  // namespace vpsc::safety
