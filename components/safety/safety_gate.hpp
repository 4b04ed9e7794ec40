// The safety gate's core: is a joint command safe to send to the arms? Independent of the solver -- it
// shares the robot-pair and scene files and the geometry code, never the solver's state -- it checks every
// command against the joint limits, the velocity and acceleration limits, self / arm-arm / scene collision
// with the exact capsule geometry (no margins of the solver's), and its freshness on the gate's own clock.
// A command that fails is not forwarded: the arm it was for brakes from its last safe motion within the
// acceleration limit (every braking step collision-checked) and holds; after repeated violations the gate
// latches and forwards nothing until an explicit reset. An arm held after the start or a timeout takes up a
// restarted sender without latching (rejoin). DDS-free; vpsc-safety-gate (components/vpsc-safety-gate)
// wraps it.
#pragma once

#include <Eigen/Core>
#include <string>

#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"

namespace vpsc::safety {

struct SafetyGateParams {
  /// No new command for an arm for this long (gate clock) -> it brakes and holds.
  double command_timeout_s = 0.05;
  /// A command may move a joint at most velocity limit x tolerance x its time step: the time between its
  /// header stamp and the arm's previous forwarded command's (the sender's spacing -- arrival times carry
  /// the network's jitter), taken within [min_step_time_s, max_step_time_s]. These match the solver's own
  /// cycle-time clamp (1 ms .. 2 / its rate): after a longer gap the solver moves one long cycle's worth,
  /// and so may the command.
  double velocity_tolerance = 1.05;
  double min_step_time_s = 0.001;
  double max_step_time_s = 0.016;
  /// A command whose stamp is further than this from the gate's wall clock is stale (the gate runs on the
  /// solver's host, so both stamp with one clock).
  double max_command_age_s = 0.1;
  /// Per joint, rad/s^2 (URDFs carry no acceleration limits): the change of velocity between forwarded
  /// commands, and the braking.
  double acceleration_limit_rad_s2 = 40.0;
  /// A velocity change this small is always allowed (rad/s): at the shortest steps (1 ms) the stamps' and the
  /// sender's own clock differ by a few per cent of the step, which alone would read as a large acceleration.
  double velocity_change_tolerance_rad_s = 0.1;
  /// A commanded configuration with any checked capsule pair closer than this is refused (0: contact).
  double collision_clearance_m = 0.0;
  /// This many refused commands within latch_window_s latch the gate (reset() needed).
  int violations_to_latch = 3;
  double latch_window_s = 1.0;
};

/// Why a command was refused.
enum class Violation {
  kNone,
  kNotFinite,
  kMalformed,
  kStale,
  kRejoin,  ///< not continuing from an arm held after a timeout or the start (not counted toward the latch)
  kWrongSize,
  kJointLimit,
  kVelocity,
  kAcceleration,
  kCollision,
  kLatched
};
const char* violationName(Violation v);

struct GateDecision {
  bool forwarded = false;
  Violation violation = Violation::kNone;
  std::string
      reason;  ///< "" when forwarded; else e.g. "joint 'elbow_joint' at 3.5 rad beyond its limit 3.14"
};

class SafetyGate {
 public:
  /// Keeps references to pair and scene (they must outlive the gate). Throws ConfigError for bad params.
  SafetyGate(const RobotPair& pair, const Scene& scene, const SafetyGateParams& params);

  /// Starts (or restarts after a latch) from the arms' measured configuration [manipulator; camera arm], at
  /// rest. Clears the latch and the violation history.
  void reset(const Eigen::VectorXd& theta_measured, double now_s);
  bool initialized() const { return initialized_; }
  bool latched() const { return latched_; }

  /// A command for one arm (kManipulator / kCameraArm) that arrived at now_s (gate clock, s), stamped
  /// stamp_s by its sender (s; only differences count) and age_s old on the gate's wall clock (now - stamp).
  /// Forwarded if every check passes, with the other arm at its current safe configuration.
  GateDecision submit(int arm, const Eigen::VectorXd& q_command, double now_s, double stamp_s, double age_s);
  /// The same for a sender on the gate's own clock (stamp = arrival, age 0): tests and simulations.
  GateDecision submit(int arm, const Eigen::VectorXd& q_command, double now_s) {
    return submit(arm, q_command, now_s, now_s, 0.0);
  }

  /// Refuses a command the caller could not even read (unknown arm, joint names not the model's), counted
  /// like any other refusal (it may latch the gate).
  GateDecision refuseMalformed(const std::string& reason, double now_s) {
    return refuse(Violation::kMalformed, reason, now_s);
  }

  /// Latches the gate at once (forwarding nothing until reset()) for a reason found outside the command
  /// checks, e.g. the arms far from where the gate had them.
  void latch(const std::string& reason) {
    latched_ = true;
    last_reason_ = reason + ": latched until a reset";
  }

  /// Advances to now_s: an arm without a fresh command (or after a refused one) brakes from its last safe
  /// velocity within the acceleration limit and holds. Call at the control rate before reading safe().
  void tick(double now_s);

  /// The configuration to send to the arm now (the last forwarded command, or the braking / holding one).
  Eigen::VectorXd safe(int arm) const;
  const Eigen::VectorXd& safeVelocity(int arm) const { return v_[arm]; }
  bool holding(int arm) const { return holding_[arm]; }
  /// Refused commands since the start, and the latest reason.
  long violations() const { return violations_total_; }
  const std::string& lastReason() const { return last_reason_; }

 private:
  GateDecision refuse(Violation v, const std::string& reason, double now_s, bool counts = true);
  GateDecision check(int arm, const Eigen::VectorXd& q, double now_s, double stamp_s, double age_s);
  bool collides(const Eigen::VectorXd& theta, std::string* what);

  const RobotPair& pair_;
  SafetyGateParams params_;
  DualArmKinematics kin_;
  CollisionModel collision_;
  bool initialized_ = false;
  bool latched_ = false;
  Eigen::VectorXd theta_;                  ///< [manipulator; camera arm]: the safe configuration
  Eigen::VectorXd v_[2];                   ///< per arm: the velocity of the last safe motion, rad/s
  double last_command_s_[2] = {0.0, 0.0};  ///< gate clock: arrival of the last forwarded command
  double last_stamp_s_[2] = {0.0, 0.0};    ///< its sender's stamp
  bool have_stamp_[2] = {false, false};
  double last_tick_s_ = 0.0;
  bool holding_[2] = {true, true};
  /// Held after the start or a timeout (not after a refusal): a sender that restarts or resumes must first
  /// command the held configuration; until it has been taken up (two commands forwarded in a row) a motion
  /// fault is refused without counting toward the latch and the arm is held again.
  bool rejoin_[2] = {true, true};
  int taken_up_[2] = {0, 0};  ///< commands forwarded in a row while rejoining
  std::vector<double> violation_times_s_;
  long violations_total_ = 0;
  std::string last_reason_;
};

}  // namespace vpsc::safety
