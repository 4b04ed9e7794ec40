#include "safety_gate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "vpsc/errors.hpp"

namespace vpsc::safety {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Rounding allowance on position comparisons (rad): far below any encoder's resolution.
constexpr double kEps = 1e-9;
/// Commands an arm's queue may hold: a queued command goes stale after max_command_age_s anyway, so only a
/// sender far faster than real time fills it -- the bound keeps it from growing without one.
constexpr size_t kMaxQueued = 128;

std::ostringstream message() {
  std::ostringstream s;
  s.precision(6);  // enough digits to see how far beyond a bound a value is
  return s;
}
}  // namespace

const char* violationName(Violation v) {
  switch (v) {
    case Violation::kNone:
      return "none";
    case Violation::kNotFinite:
      return "not finite";
    case Violation::kMalformed:
      return "malformed";
    case Violation::kWrongSize:
      return "wrong size";
    case Violation::kJointLimit:
      return "joint limit";
    case Violation::kVelocity:
      return "velocity";
    case Violation::kAcceleration:
      return "acceleration";
    case Violation::kCannotStop:
      return "cannot stop";
    case Violation::kCollision:
      return "collision";
    case Violation::kStale:
      return "stale";
    case Violation::kRejoin:
      return "rejoin";
    case Violation::kSecondWriter:
      return "second writer";
    case Violation::kTracking:
      return "tracking";
    case Violation::kLatched:
      return "latched";
    case Violation::kCount:
      break;
  }
  return "?";
}

bool countsTowardLatch(Violation v) {
  switch (v) {
    case Violation::kNotFinite:
    case Violation::kMalformed:
    case Violation::kWrongSize:
    case Violation::kJointLimit:
    case Violation::kVelocity:
    case Violation::kAcceleration:
    case Violation::kCannotStop:
    case Violation::kCollision:
      return true;
    default:
      return false;
  }
}

const char* gateStateName(GateState s) {
  switch (s) {
    case GateState::kWaiting:
      return "waiting";
    case GateState::kForwarding:
      return "forwarding";
    case GateState::kHolding:
      return "holding";
    case GateState::kLatched:
      return "latched";
  }
  return "?";
}

SafetyGate::SafetyGate(const RobotPair& pair, const Scene& scene, const SafetyGateParams& params)
    : pair_(pair), params_(params), kin_(pair), collision_(kin_, scene) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(params.tick_s) || !positive(params.command_timeout_s) || !positive(params.min_step_time_s) ||
      !(params.max_step_time_s >= params.min_step_time_s) || !(params.velocity_tolerance >= 1.0) ||
      !positive(params.acceleration_limit_rad_s2) || !(params.collision_clearance_m >= 0.0) ||
      params.violations_to_latch < 1 || !positive(params.latch_window_s) ||
      !positive(params.max_command_age_s) || !(params.velocity_change_tolerance_rad_s >= 0.0) ||
      !positive(params.joint_state_timeout_s) || !positive(params.tracking_tolerance_rad) ||
      params.consistent_joint_states < 1 || !(params.joint_state_jitter_s >= 0.0) ||
      !(params.rest_velocity_rad_s >= 0.0) || !(params.rejoin_grace_s >= 0.0) ||
      !positive(params.reset_tolerance_rad)) {
    throw ConfigError(
        "safety gate params: the tick, timeouts, step times, the acceleration limit, the latch window, the "
        "command age, the tracking and reset tolerances must be > 0, max_step_time_s >= min_step_time_s, "
        "velocity_tolerance >= 1, collision_clearance_m, velocity_change_tolerance_rad_s, "
        "joint_state_jitter_s, rest_velocity_rad_s and rejoin_grace_s >= 0, violations_to_latch and "
        "consistent_joint_states >= 1");
  }
  // Real-time velocity is checked against every command sent within this window; longer windows follow
  // from chaining (while an arm is followed or held, commands are never further apart than the timeout plus
  // a tick).
  history_s_ = 2.0 * (params.command_timeout_s + 2.0 * params.tick_s);
  const Eigen::VectorXd start = pair.startConfiguration();
  for (int arm = 0; arm < 2; ++arm) {
    const int n = kin_.model(arm).numJoints();
    out_[arm].q = start.segment(kin_.offset(arm), n);
    out_[arm].v = Eigen::VectorXd::Zero(n);
    accepted_q_[arm] = out_[arm].q;
    accepted_v_[arm] = out_[arm].v;
  }
}

const char* SafetyGate::armName(int arm) const {
  return arm == kManipulator ? "manipulator" : "camera arm";
}

Eigen::VectorXd SafetyGate::theta() const {
  Eigen::VectorXd t(pair_.dof());
  t << out_[kManipulator].q, out_[kCameraArm].q;
  return t;
}

Eigen::VectorXd SafetyGate::safe(int arm) const {
  return out_[arm].q;
}

GateState SafetyGate::state() const {
  if (!initialized_) return GateState::kWaiting;
  if (latched_) return GateState::kLatched;
  if (holding_[kManipulator] || holding_[kCameraArm]) return GateState::kHolding;
  return GateState::kForwarding;
}

DistanceReport SafetyGate::distances(const Eigen::VectorXd& theta) {
  kin_.update(theta);
  return collision_.distances(kin_);
}

// ---- joint states ---------------------------------------------------------------------------------------

bool SafetyGate::plausible(const Eigen::VectorXd& from, double from_t, double from_stamp, int arm,
                           const Eigen::VectorXd& q, double now_s, double stamp_s) const {
  const double dt_receive = now_s - from_t;
  double dt_stamp = stamp_s - from_stamp;
  if (!std::isfinite(dt_stamp) || dt_stamp < 0.0) dt_stamp = 0.0;
  // A burst after a stall arrives at once: the stamps' spacing counts, but never much more than the receive
  // spacing (a sample with a made-up stamp cannot buy itself time).
  const double dt =
      std::max({dt_receive, std::min(dt_stamp, dt_receive + params_.joint_state_jitter_s), params_.tick_s});
  const RobotModel& model = kin_.model(arm);
  for (int j = 0; j < model.numJoints(); ++j) {
    const double limit = params_.velocity_tolerance * model.joints()[size_t(j)].max_velocity * dt;
    if (!(std::abs(q[j] - from[j]) <= limit + 1e-6)) return false;
  }
  return true;
}

JointStateVerdict SafetyGate::observeJointState(int arm, const Eigen::VectorXd& q, double now_s,
                                                double stamp_s, std::uint64_t writer) {
  // One driver per arm: a second writer of joint states (a spoofer, a stale driver still running) is not
  // mixed in while the followed one is heard; once it has been silent, the next one is followed -- and its
  // samples must still be plausible against the believed ones.
  if (joint_state_writer_[arm] != 0 && writer != joint_state_writer_[arm] &&
      now_s - joint_state_writer_last_s_[arm] <= params_.joint_state_timeout_s) {
    ++foreign_joint_states_;
    return JointStateVerdict::kForeign;
  }
  joint_state_writer_[arm] = writer;
  joint_state_writer_last_s_[arm] = now_s;
  Believed& b = believed_[arm];
  if (q.size() != kin_.model(arm).numJoints() || !q.allFinite()) {
    ++implausible_joint_states_;
    return JointStateVerdict::kImplausible;
  }
  JointStateVerdict verdict = JointStateVerdict::kBelieved;
  auto believe = [&](const Eigen::VectorXd& from, double from_t) {
    const double dt = std::max(now_s - from_t, params_.tick_s);
    b.v_measured = b.have ? Eigen::VectorXd((q - from) / dt) : Eigen::VectorXd::Zero(q.size());
    b.q = q;
    b.t_s = now_s;
    b.stamp_s = stamp_s;
    b.have = true;
  };
  if (!b.have || plausible(b.q, b.t_s, b.stamp_s, arm, q, now_s, stamp_s)) {
    believe(b.q, b.t_s);
    ++b.consistent;
    b.candidate_count = 0;
  } else {
    ++implausible_joint_states_;
    const bool continues = b.candidate_count > 0 && plausible(b.candidate, b.candidate_t_s,
                                                              b.candidate_stamp_s, arm, q, now_s, stamp_s);
    const Eigen::VectorXd previous = b.candidate;
    const double previous_t = b.candidate_t_s;
    b.candidate_count = continues ? b.candidate_count + 1 : 1;
    b.candidate = q;
    b.candidate_t_s = now_s;
    b.candidate_stamp_s = stamp_s;
    if (b.candidate_count < params_.consistent_joint_states) return JointStateVerdict::kImplausible;
    // Several samples in a row agree: the arm really is there (a restarted driver, an arm moved by hand).
    believe(b.candidate_count > 1 ? previous : q, b.candidate_count > 1 ? previous_t : now_s);
    b.consistent = b.candidate_count;
    b.candidate_count = 0;
    verdict = JointStateVerdict::kReanchored;
  }
  // Tracking: the arm is not where the gate sent it. Commanding it back would be a motion nobody planned,
  // commanding where it is would trust a measurement the gate cannot check: stop sending, so that the
  // driver's own command timeout holds the arm where it is.
  if (initialized_ && !silent_) {
    const double e = (b.q - out_[arm].q).cwiseAbs().maxCoeff();
    if (e > params_.tracking_tolerance_rad) {
      std::ostringstream why = message();
      why << armName(arm) << ": measured " << e << " rad from the last command sent (tracking tolerance "
          << params_.tracking_tolerance_rad
          << " rad; a restarted driver, an arm moved by hand?): latched, sending nothing -- the driver's "
             "command timeout holds the arms where they are";
      latched_ = true;
      silent_ = true;
      ++refusals_[static_cast<int>(Violation::kTracking)];
      last_violation_ = Violation::kTracking;
      last_reason_ = why.str();
      for (int a = 0; a < 2; ++a) queue_[a].clear();
    }
  }
  return verdict;
}

std::string SafetyGate::notReadyToStart(double now_s) const {
  std::ostringstream why = message();
  for (int arm = 0; arm < 2; ++arm) {
    const Believed& b = believed_[arm];
    const RobotModel& model = kin_.model(arm);
    if (!b.have) {
      why << "no joint states of the " << armName(arm) << " yet";
    } else if (now_s - b.t_s > params_.joint_state_timeout_s) {
      why << "the " << armName(arm) << "'s joint states are " << (now_s - b.t_s) << " s old (at most "
          << params_.joint_state_timeout_s << " s)";
    } else if (b.candidate_count > 0) {
      why << "the " << armName(arm) << "'s latest " << b.candidate_count
          << " joint states jump from the ones before (implausible)";
    } else if (b.consistent < params_.consistent_joint_states) {
      why << "only " << b.consistent << " consistent joint states of the " << armName(arm) << " (need "
          << params_.consistent_joint_states << ")";
    } else if (b.v_measured.cwiseAbs().maxCoeff() > params_.rest_velocity_rad_s) {
      why << "the " << armName(arm) << " is moving (" << b.v_measured.cwiseAbs().maxCoeff()
          << " rad/s measured, at rest below " << params_.rest_velocity_rad_s << ")";
    } else {
      for (int j = 0; j < model.numJoints(); ++j) {
        const JointInfo& joint = model.joints()[size_t(j)];
        if (b.q[j] < joint.lower || b.q[j] > joint.upper) {
          why << "the " << armName(arm) << "'s joint '" << joint.name << "' is measured at "
              << formatJointPosition(b.q[j]) << " " << jointUnit(joint.type) << ", beyond its limits "
              << limitsAndExcess(joint, b.q[j]) << ": move it back with the arm's own controls";
          break;
        }
      }
    }
    if (why.tellp() > 0) return why.str();
  }
  return "";
}

// ---- start, reset ---------------------------------------------------------------------------------------

void SafetyGate::restart(const Eigen::VectorXd& theta, double now_s) {
  for (int arm = 0; arm < 2; ++arm) {
    OutputState& o = out_[arm];
    o.q = theta.segment(kin_.offset(arm), kin_.model(arm).numJoints());
    o.v.setZero(o.q.size());
    o.t_s = now_s;
    o.history.clear();
    o.history.push_back({now_s, o.q, o.v});
    queue_[arm].clear();
    holding_[arm] = true;
    have_accepted_[arm] = false;
    rejoin_[arm] = true;
    taken_up_[arm] = 0;
  }
  writer_ = 0;
  violation_times_s_.clear();
  latched_ = false;
  silent_ = false;
  initialized_ = true;
  in_contact_ = distances(theta).inCollision(params_.collision_clearance_m);
  if (in_contact_) {
    last_reason_ =
        "started in contact: only commands that reduce the penetration pass (" +
        collision_.describe(kin_, distances(theta)) + ")";
  }
}

void SafetyGate::reset(const Eigen::VectorXd& theta, double now_s) {
  if (theta.size() != pair_.dof()) {
    throw std::invalid_argument("safety gate reset: expected " + std::to_string(pair_.dof()) + " joints");
  }
  restart(theta, now_s);
}

bool SafetyGate::startIfReady(double now_s) {
  if (initialized_ || !notReadyToStart(now_s).empty()) return false;
  Eigen::VectorXd theta(pair_.dof());
  theta << believed_[kManipulator].q, believed_[kCameraArm].q;
  restart(theta, now_s);
  return true;
}

std::string SafetyGate::requestReset(double now_s) {
  if (!initialized_) return "the gate has not started yet (it starts by itself from fresh joint states)";
  const bool at_rest = holding_[kManipulator] && holding_[kCameraArm] && out_[kManipulator].v.isZero(0.0) &&
                       out_[kCameraArm].v.isZero(0.0);
  if (!latched_ && !at_rest) return "not latched and the arms are moving";
  if (!out_[kManipulator].v.isZero(0.0) || !out_[kCameraArm].v.isZero(0.0)) {
    return "the arms are still braking (a reset waits until they stopped)";
  }
  const std::string why = notReadyToStart(now_s);
  if (!why.empty()) return why;
  Eigen::VectorXd measured(pair_.dof());
  measured << believed_[kManipulator].q, believed_[kCameraArm].q;
  if (silent_) {  // the drivers hold the arms where they are: start there
    restart(measured, now_s);
    return "";
  }
  // Still sending: the arms are where the gate holds them, and a reset must not move them -- the joint
  // states only confirm that (a reset is no way to teleport the command stream).
  const double e = (measured - theta()).cwiseAbs().maxCoeff();
  if (e > params_.reset_tolerance_rad) {
    std::ostringstream msg = message();
    msg << "the arms are measured " << e << " rad from where the gate holds them (at most "
        << params_.reset_tolerance_rad << " rad)";
    return msg.str();
  }
  restart(theta(), now_s);
  return "";
}

// ---- commands -------------------------------------------------------------------------------------------

GateDecision SafetyGate::refuse(Violation v, const std::string& reason, double now_s) {
  GateDecision d;
  d.violation = v;
  d.reason = reason;
  last_reason_ = reason;
  last_violation_ = v;
  ++violations_total_;
  ++refusals_[static_cast<int>(v)];
  if (!countsTowardLatch(v)) return d;
  violation_times_s_.push_back(now_s);
  violation_times_s_.erase(std::remove_if(violation_times_s_.begin(), violation_times_s_.end(),
                                          [&](double t) { return t < now_s - params_.latch_window_s; }),
                           violation_times_s_.end());
  if (static_cast<int>(violation_times_s_.size()) >= params_.violations_to_latch && !latched_) {
    latched_ = true;
    std::ostringstream why = message();
    why << reason << "; " << violation_times_s_.size() << " violations within " << params_.latch_window_s
        << " s: latched until a reset";
    last_reason_ = why.str();
  }
  return d;
}

GateDecision SafetyGate::refuseMalformed(const std::string& reason, double now_s, std::uint64_t writer) {
  // Only the followed writer's faults count: anyone else's unreadable message must not latch the gate for
  // it (nothing unreadable makes a writer the followed one).
  if (writer_ == 0 || writer != writer_) {
    return refuse(Violation::kSecondWriter, "a command writer the gate does not follow (" + reason + ")",
                  now_s);
  }
  writer_last_s_ = now_s;
  return refuse(Violation::kMalformed, reason, now_s);
}

bool SafetyGate::motionLive(int arm, double now_s) const {
  const OutputState& o = out_[arm];
  const double gap = now_s - o.t_s;
  const double previous_gap = o.history.size() >= 2 ? o.t_s - o.history[o.history.size() - 2].t_s : 0.0;
  // The stream's period and a half, or two ticks -- plus a tick for the phase of the gate's own ticks and
  // its wake-up on a busy machine.
  return gap <= std::max(1.5 * previous_gap, 2.0 * params_.tick_s) + params_.tick_s + 1e-9;
}

Eigen::VectorXd SafetyGate::windowVelocity(int arm, const Eigen::VectorXd& q, double now_s) const {
  const OutputState& o = out_[arm];
  for (auto h = o.history.rbegin(); h != o.history.rend(); ++h) {
    if (now_s - h->t_s >= params_.tick_s) return (q - h->q) / (now_s - h->t_s);
  }
  const Sent& oldest = o.history.empty() ? Sent{o.t_s, o.q, o.v} : o.history.front();
  return (q - oldest.q) / std::max(now_s - oldest.t_s, params_.tick_s);
}

bool SafetyGate::restartFromMeasuredArm(int arm, const Eigen::VectorXd& previous, const Eigen::VectorXd& q,
                                        double now_s) const {
  const Believed& b = believed_[arm];
  if (!b.have || now_s - b.t_s > params_.joint_state_timeout_s || b.q.size() != q.size() ||
      previous.size() != q.size()) {
    return false;
  }
  // q within one longest step of the newest believed sample (the sender's own measurement may be that much
  // older) on every joint; the previous command beyond one such step on some joint (the arm had fallen
  // behind it: the solver re-syncs at 0.1 rad, two UR5 steps).
  const RobotModel& model = kin_.model(arm);
  bool previous_away = false;
  for (int j = 0; j < q.size(); ++j) {
    const double step = longestStep(model.joints()[size_t(j)]);
    if (!(std::abs(q[j] - b.q[j]) <= step + kEps)) return false;
    previous_away |= std::abs(previous[j] - b.q[j]) > step;
  }
  return previous_away;
}

void SafetyGate::startHolding(int arm, bool rejoin, double now_s) {
  if (!holding_[arm]) {
    brake_fresh_[arm] = true;
    brake_live_[arm] = motionLive(arm, now_s);
  }
  holding_[arm] = true;
  queue_[arm].clear();
  have_accepted_[arm] = false;
  if (rejoin) {
    rejoin_[arm] = true;
    taken_up_[arm] = 0;
  } else {
    rejoin_[arm] = false;  // its own fault: the sender must continue from where it stops without more faults
  }
}

GateDecision SafetyGate::checkContent(const Command& c, double now_s) {
  const int arm = c.arm;
  if (arm != kManipulator && arm != kCameraArm) {
    return refuseMalformed("command for arm index " + std::to_string(arm), now_s, c.writer);
  }
  if (!initialized_) {
    GateDecision d;
    d.violation = Violation::kLatched;
    d.reason = "not started yet (no believed joint states of both arms)";
    return d;
  }
  std::ostringstream why = message();
  // One writer at a time: while the followed writer is active, another one's commands are refused (never
  // mixed into the stream, never counted). Once it has been silent for the command timeout (the arms hold),
  // a new writer is taken up like a restarted sender.
  if (writer_ != 0 && c.writer != writer_) {
    if (now_s - writer_last_s_ <= params_.command_timeout_s) {
      why << armName(arm) << ": a second command writer while the followed one is active (ignored)";
      return refuse(Violation::kSecondWriter, why.str(), now_s);
    }
    for (int a = 0; a < 2; ++a)
      if (!holding_[a]) startHolding(a, true, now_s);
  }
  if (writer_ != c.writer) {
    for (int a = 0; a < 2; ++a) have_accepted_[a] = false;
  }
  writer_ = c.writer;
  writer_last_s_ = now_s;
  if (latched_) {
    GateDecision d;
    d.violation = Violation::kLatched;
    d.reason = "latched (" + last_reason_ + "): reset needed";
    return d;
  }
  // Nothing sent for the timeout (the gate itself was delayed, or the sender): the arm holds before this
  // command is judged, so that it is taken up from the held configuration, not as if it were on time.
  if (!holding_[arm] && now_s - out_[arm].t_s > params_.command_timeout_s) startHolding(arm, true, now_s);
  const RobotModel& model = kin_.model(arm);
  const int n = model.numJoints();
  if (c.q.size() != n) {
    why << armName(arm) << ": " << c.q.size() << " joints, the model has " << n;
    return refuse(Violation::kWrongSize, why.str(), now_s);
  }
  if (!c.q.allFinite()) {
    for (int j = 0; j < n; ++j) {
      if (!std::isfinite(c.q[j])) {
        why << armName(arm) << ": joint '" << model.joints()[size_t(j)].name << "' is not finite (" << c.q[j]
            << ")";
        break;
      }
    }
    return refuse(Violation::kNotFinite, why.str(), now_s);
  }
  if (!std::isfinite(c.stamp_s) || !(std::abs(c.age_s) <= params_.max_command_age_s)) {
    why << armName(arm) << ": stamped " << c.age_s << " s from the gate's clock (at most "
        << params_.max_command_age_s << " s either way)";
    return refuse(Violation::kStale, why.str(), now_s);
  }
  if (have_accepted_[arm] && !(c.stamp_s > accepted_stamp_s_[arm])) {
    why << armName(arm) << ": stamped " << (accepted_stamp_s_[arm] - c.stamp_s)
        << " s before the previous command (out of order or repeated)";
    return refuse(Violation::kStale, why.str(), now_s);
  }
  // The sender's own time: from its previous accepted command, or -- from a held arm -- from where the arm
  // is held, one long step's worth.
  const Eigen::VectorXd& from = have_accepted_[arm] ? accepted_q_[arm] : out_[arm].q;
  const Eigen::VectorXd& v_from = have_accepted_[arm] ? accepted_v_[arm] : out_[arm].v;
  const double dt = have_accepted_[arm] ? std::clamp(c.stamp_s - accepted_stamp_s_[arm],
                                                     params_.min_step_time_s, params_.command_timeout_s)
                                        : params_.max_step_time_s;
  // Held after the start or a timeout, or still braking: the sender cannot be continuing anything yet (a
  // re-syncing solver starts from rest while the gate brakes), so its motion faults only hold.
  const bool rejoining = rejoin_[arm] || (holding_[arm] && !out_[arm].v.isZero(0.0));
  auto motionRefusal = [&](Violation violation) {
    if (rejoining) {
      why << " -- the arm is held after a timeout or the start: waiting for commands from its held "
             "configuration";
      return refuse(Violation::kRejoin, why.str(), now_s);
    }
    // A sender that restarted from the measured arm jumps from its own previous command, which the arm
    // had fallen behind, to where the arm is -- the solver does when the arm lags its commands by its
    // re-sync tolerance, e.g. behind commands this gate deferred after a stall of its own. A restart, not
    // a fault: held, not counted. Only that: a sender whose previous command was at the arm (chatter, a
    // jump from rest) faults as before, and the hold puts the sender on probation again.
    if (have_accepted_[arm] && restartFromMeasuredArm(arm, from, c.q, now_s)) {
      why << " -- a restart from where the arm is measured: holding, waiting for commands from the held "
             "configuration";
      return refuse(Violation::kRejoin, why.str(), now_s);
    }
    return refuse(violation, why.str(), now_s);
  };
  const double a = params_.acceleration_limit_rad_s2;
  for (int j = 0; j < n; ++j) {  // first: a position beyond a limit is that, whatever the motion
    const JointInfo& joint = model.joints()[size_t(j)];
    if (c.q[j] < joint.lower || c.q[j] > joint.upper) {
      why << armName(arm) << ": joint '" << joint.name << "' at " << formatJointPosition(c.q[j]) << " "
          << jointUnit(joint.type) << ", beyond its limits " << limitsAndExcess(joint, c.q[j]);
      return refuse(Violation::kJointLimit, why.str(), now_s);
    }
  }
  for (int j = 0; j < n; ++j) {
    const JointInfo& joint = model.joints()[size_t(j)];
    if (std::abs(c.q[j] - from[j]) > params_.velocity_tolerance * joint.max_velocity * dt + kEps) {
      why << armName(arm) << ": joint '" << joint.name << "' would move " << std::abs(c.q[j] - from[j])
          << " rad in " << dt << " s (its sender's time), above its velocity limit " << joint.max_velocity
          << " rad/s";
      return motionRefusal(Violation::kVelocity);
    }
  }
  // The sender's step over a gap longer than its longest cycle means one of two things: commands were lost
  // on the way (it moved over the whole gap) or it paused (the solver then moves one clamped cycle's worth,
  // max_step_time_s). Either reading makes a consistent motion; its acceleration must pass in one of them.
  // v is the mean velocity over this step, v_from the previous step's mean (or an instantaneous one from a
  // held arm): they are half a step each from the step's boundary, so the acceleration between them is
  // over the mean of the two steps.
  const double steps[2] = {dt, std::min(dt, params_.max_step_time_s)};
  const int readings = dt > params_.max_step_time_s ? 2 : 1;
  Eigen::VectorXd v;
  double step = dt, dt_acceleration = 0.0;
  int bad_joint = -1;
  for (int k = 0; k < readings; ++k) {
    step = steps[k];
    v = (c.q - from) / step;
    dt_acceleration = 0.5 * (step + (have_accepted_[arm] ? accepted_dt_s_[arm] : 0.0));
    bad_joint = -1;
    for (int j = 0; j < n && bad_joint < 0; ++j) {
      if (std::abs(v[j] - v_from[j]) > a * dt_acceleration + params_.velocity_change_tolerance_rad_s + kEps)
        bad_joint = j;
    }
    if (bad_joint < 0) break;
  }
  if (bad_joint >= 0) {
    why << armName(arm) << ": joint '" << model.joints()[size_t(bad_joint)].name << "' velocity change "
        << (v[bad_joint] - v_from[bad_joint]) << " rad/s in " << dt_acceleration
        << " s (its sender's time" << (readings == 2 ? ", either reading of a longer gap" : "")
        << "), above the acceleration limit " << a << " rad/s^2";
    return motionRefusal(Violation::kAcceleration);
  }
  if (const int j = jointThatCannotStop(arm, c.q, v); j >= 0) {
    const JointInfo& joint = model.joints()[size_t(j)];
    const double limit = v[j] < 0 ? joint.lower : joint.upper, stop = c.q[j] + stoppingDistance(v[j]);
    char beyond[32];
    std::snprintf(beyond, sizeof beyond, "%.2g", std::abs(stop - limit));
    why << armName(arm) << ": joint '" << joint.name << "' at " << formatJointPosition(c.q[j])
        << " rad moving " << v[j] << " rad/s cannot stop before its limit " << formatJointPosition(limit)
        << " rad at " << a << " rad/s^2 (it would stop at " << formatJointPosition(stop) << ", " << beyond
        << " rad beyond it)";
    return refuse(Violation::kCannotStop, why.str(), now_s);
  }
  if (queue_[arm].size() >= kMaxQueued) {
    why << armName(arm) << ": " << queue_[arm].size()
        << " commands already wait to be sent within the real-time limits (a sender faster than real time)";
    return refuse(Violation::kStale, why.str(), now_s);
  }
  queue_[arm].push_back({c.q, v, now_s, c.age_s, next_seq_++, c.tag});
  accepted_q_[arm] = c.q;
  accepted_v_[arm] = v;
  accepted_dt_s_[arm] = step;
  accepted_stamp_s_[arm] = c.stamp_s;
  have_accepted_[arm] = true;
  GateDecision d;
  d.queued = true;
  return d;
}

GateDecision SafetyGate::submit(const Command& c, double now_s) {
  GateDecision d = checkContent(c, now_s);
  if (d.queued) {
    const std::uint64_t seq = queue_[c.arm].back().seq;
    last_send_refusal_ = {};
    release(c.arm, now_s);
    if (last_sent_seq_[c.arm] >= seq) {
      d.queued = false;
      d.forwarded = true;
    } else if (queue_[c.arm].empty()) {  // refused when its turn came
      d = last_send_refusal_;
    } else {
      ++deferred_;
    }
    return d;
  }
  const bool affects_arm = (c.arm == kManipulator || c.arm == kCameraArm) && initialized_ &&
                           d.violation != Violation::kLatched && d.violation != Violation::kSecondWriter &&
                           d.violation != Violation::kStale;
  // A content fault holds the arm at once (braking) and makes the sender's next faults count; a rejoin
  // refusal holds it and keeps waiting for the sender. A stale or out-of-order command is only dropped: the
  // next one continues the stream (and the timeout holds the arm if none comes).
  if (affects_arm) startHolding(c.arm, d.violation == Violation::kRejoin, now_s);
  return d;
}

std::string SafetyGate::timingFault(int arm, const Eigen::VectorXd& q, double now_s,
                                    Eigen::VectorXd* v_out) const {
  const OutputState& o = out_[arm];
  const RobotModel& model = kin_.model(arm);
  const double a = params_.acceleration_limit_rad_s2;
  std::ostringstream why = message();
  for (const Sent& h : o.history) {
    const double span = std::max(now_s - h.t_s, params_.tick_s);
    for (int j = 0; j < model.numJoints(); ++j) {
      const double limit = params_.velocity_tolerance * model.joints()[size_t(j)].max_velocity;
      if (std::abs(q[j] - h.q[j]) > limit * span + kEps) {
        why << "joint '" << model.joints()[size_t(j)].name << "' would move " << std::abs(q[j] - h.q[j])
            << " rad in " << span << " s of real time";
        return why.str();
      }
    }
  }
  *v_out = windowVelocity(arm, q, now_s);
  // Sent sooner than planned (a burst after a stall), a motion is faster in real time than its sender made
  // it: if it could not stop before a limit at that speed, waiting makes it slower.
  if (jointThatCannotStop(arm, q, *v_out) >= 0) return "it could not stop before a joint limit at its real-time speed";
  // Against every command sent in the window, not only the last one: the velocity tolerance is granted
  // once per window, so a sender with short steps cannot add it up step by step into a faster ramp.
  for (const Sent& h : o.history) {
    const double span = std::max(now_s - h.t_s, params_.tick_s);
    const double allowed = a * span + params_.velocity_change_tolerance_rad_s + kEps;
    for (int j = 0; j < model.numJoints(); ++j) {
      const double vo = h.v[j], vn = (*v_out)[j];
      // Real time may only slow a motion down more than planned (a command that arrives late); speeding up
      // and reversing stay within the acceleration limit.
      const bool reverses = vo * vn < 0.0;
      if ((reverses && std::abs(vn - vo) > allowed) || (!reverses && std::abs(vn) - std::abs(vo) > allowed)) {
        why << "joint '" << model.joints()[size_t(j)].name << "' would change velocity from " << vo << " to "
            << vn << " rad/s in " << span << " s of real time";
        return why.str();
      }
    }
  }
  return "";
}

double SafetyGate::stoppingDistance(double v) const {
  // A speed of velocity_change_tolerance_rad_s may be dropped at once (as everywhere else); the rest takes
  // the acceleration limit.
  const double excess = std::max(0.0, std::abs(v) - params_.velocity_change_tolerance_rad_s);
  return std::copysign(excess * excess / (2.0 * params_.acceleration_limit_rad_s2), v);
}


Eigen::VectorXd SafetyGate::brakePosition(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                          double t_s) const {
  const double a = params_.acceleration_limit_rad_s2;
  Eigen::VectorXd p = q;
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double s0 = std::max(0.0, std::abs(v[j]) - params_.velocity_change_tolerance_rad_s);
    const double tau = std::min(t_s, s0 / a);
    p[j] += std::copysign(s0 * tau - 0.5 * a * tau * tau, v[j]);
  }
  return p;
}

std::string SafetyGate::collisionFault(const Eigen::VectorXd& theta_new) {
  const double c = params_.collision_clearance_m;
  const CollisionMargins margins{c, c, c};
  if (!in_contact_) {
    const DistanceReport d = distances(theta_new);
    return d.inCollision(c) ? collision_.describe(kin_, d) : "";
  }
  // In contact (a start or reset inside an obstacle): every pair in contact now may only get shallower,
  // and no other pair may touch -- one arm backing out must not pay for a new contact elsewhere.
  struct PairDepth {
    int capsule, other, object;
    double clearance;
  };
  std::vector<PairDepth> now;
  kin_.update(theta());
  collision_.forEachClosePair(kin_, margins, [&](const Contact& k) {
    now.push_back({k.capsule, k.other_capsule, k.object, k.clearance_m});
  });
  std::string fault;
  kin_.update(theta_new);
  collision_.forEachClosePair(kin_, margins, [&](const Contact& k) {
    if (!fault.empty()) return;
    const auto it = std::find_if(now.begin(), now.end(), [&](const PairDepth& p) {
      return p.capsule == k.capsule && p.other == k.other_capsule && p.object == k.object;
    });
    std::ostringstream why = message();
    if (it == now.end()) {
      why << "a new contact (" << k.clearance_m << " m)";
    } else if (k.clearance_m < it->clearance - kEps) {
      why << "a contact deepens from " << it->clearance << " to " << k.clearance_m << " m";
    } else {
      return;
    }
    fault = why.str();
  });
  if (!fault.empty()) fault += ": " + collision_.describe(kin_, collision_.distances(kin_));
  return fault;
}

int SafetyGate::jointThatCannotStop(int arm, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  const RobotModel& model = kin_.model(arm);
  for (int j = 0; j < model.numJoints(); ++j) {
    const JointInfo& joint = model.joints()[size_t(j)];
    const double stop = q[j] + stoppingDistance(v[j]);
    if (stop < joint.lower - kEps || stop > joint.upper + kEps) return j;
  }
  return -1;
}

double SafetyGate::longestStep(const JointInfo& joint) const {
  return params_.velocity_tolerance * joint.max_velocity * params_.max_step_time_s;
}

Violation SafetyGate::sendFault(int arm, const Eigen::VectorXd& q, const Eigen::VectorXd& v, std::string* why) {
  // Stopping before the joint limits at this velocity is a timing check (timingFault), passed before this.
  const RobotModel& model = kin_.model(arm);
  std::ostringstream msg = message();
  Eigen::VectorXd theta_new = theta();
  theta_new.segment(kin_.offset(arm), model.numJoints()) = q;
  std::string fault = collisionFault(theta_new);
  if (!fault.empty()) {
    msg << armName(arm) << ": the commanded configuration collides: " << fault;
    *why = msg.str();
    return Violation::kCollision;
  }
  // The way the arm would stop if the gate had to brake now, the other arm braking too: sampled at a third,
  // two thirds and the end of the longer stop, it must be clear, so that the brake never has to stop dead.
  const int other = 1 - arm;
  const double a = params_.acceleration_limit_rad_s2, tol = params_.velocity_change_tolerance_rad_s;
  const double stop_s = std::max(std::max(0.0, v.cwiseAbs().maxCoeff() - tol),
                                  std::max(0.0, out_[other].v.cwiseAbs().maxCoeff() - tol)) / a;
  if (stop_s > 0.0) {
    for (const double f : {1.0 / 3.0, 2.0 / 3.0, 1.0}) {
      Eigen::VectorXd theta_stop = theta_new;
      theta_stop.segment(kin_.offset(arm), model.numJoints()) = brakePosition(q, v, f * stop_s);
      theta_stop.segment(kin_.offset(other), kin_.model(other).numJoints()) =
          brakePosition(out_[other].q, out_[other].v, f * stop_s);
      fault = collisionFault(theta_stop);
      if (!fault.empty()) {
        msg << armName(arm) << ": moving at " << v.cwiseAbs().maxCoeff()
            << " rad/s it could not stop before a contact at " << a << " rad/s^2: " << fault;
        *why = msg.str();
        return Violation::kCannotStop;
      }
    }
  }
  return Violation::kNone;
}

void SafetyGate::emit(int arm, const Eigen::VectorXd& q, const Eigen::VectorXd& v, double now_s,
                      bool forwarded, const CommandTag& tag) {
  OutputState& o = out_[arm];
  o.q = q;
  o.v = v;
  o.t_s = now_s;
  o.history.push_back({now_s, q, v});
  while (o.history.size() > 1 && o.history.front().t_s < now_s - history_s_) o.history.pop_front();
  if (in_contact_ && !distances(theta()).inCollision(params_.collision_clearance_m)) in_contact_ = false;
  GateOutput out;
  out.arm = arm;
  out.q = q;
  out.v = v;
  out.t_s = now_s;
  out.forwarded = forwarded;
  out.tag = tag;
  outbox_.push_back(std::move(out));
}

void SafetyGate::poll(double now_s) {
  for (int arm = 0; arm < 2; ++arm) release(arm, now_s);
}

void SafetyGate::release(int arm, double now_s) {
  if (!initialized_) return;
  {
    std::deque<Queued>& queue = queue_[arm];
    while (!queue.empty()) {
      if (latched_) {
        queue.clear();
        break;
      }
      const Queued& head = queue.front();
      if (now_s - head.arrival_s + head.age_at_arrival_s > params_.max_command_age_s) {
        std::ostringstream why = message();
        why << armName(arm) << ": a command waited " << (now_s - head.arrival_s)
            << " s to be sent within the real-time limits and is now "
            << (now_s - head.arrival_s + head.age_at_arrival_s) << " s old (at most "
            << params_.max_command_age_s << " s): holding";
        last_send_refusal_ = refuse(Violation::kStale, why.str(), now_s);
        startHolding(arm, true, now_s);
        break;
      }
      // One step never covers more than one of the sender's longest cycles: a longer one means a command in
      // between was not sent (stale, dropped), and sending its successor would jump the arm's target.
      const RobotModel& model = kin_.model(arm);
      int too_far = -1;
      for (int j = 0; j < model.numJoints() && too_far < 0; ++j) {
        if (std::abs(head.q[j] - out_[arm].q[j]) > longestStep(model.joints()[size_t(j)]) + kEps) too_far = j;
      }
      if (too_far >= 0) {
        std::ostringstream why = message();
        why << armName(arm) << ": joint '" << model.joints()[size_t(too_far)].name << "' would step "
            << std::abs(head.q[too_far] - out_[arm].q[too_far])
            << " rad from the last command sent, more than one longest cycle of its sender (one in between "
               "was not sent): holding";
        last_send_refusal_ = refuse(Violation::kRejoin, why.str(), now_s);
        startHolding(arm, true, now_s);
        break;
      }
      Eigen::VectorXd v;
      if (!timingFault(arm, head.q, now_s, &v).empty()) break;  // not yet: nextReleaseS() says when
      std::string why;
      Violation fault = sendFault(arm, head.q, v, &why);
      if (fault == Violation::kCannotStop) {
        // Only its real-time speed (sent sooner than planned) keeps it from stopping clear: wait.
        std::string at_sender_speed;
        if (sendFault(arm, head.q, head.v_sender.cwiseAbs().cwiseMin(v.cwiseAbs()).cwiseProduct(v.cwiseSign()),
                      &at_sender_speed) == Violation::kNone)
          break;
      }
      if (fault != Violation::kNone) {
        last_send_refusal_ = refuse(fault, why, now_s);
        startHolding(arm, false, now_s);
        break;
      }
      emit(arm, head.q, v, now_s, true, head.tag);
      last_sent_seq_[arm] = head.seq;
      queue.pop_front();
      if (holding_[arm]) following_since_s_[arm] = now_s;
      holding_[arm] = false;
      // Taken up after two sent in a row (only the second has a velocity between two of the sender's own
      // commands; the first's is measured from the held configuration) and the grace time.
      ++taken_up_[arm];
      if (rejoin_[arm] && taken_up_[arm] >= 2 && now_s - following_since_s_[arm] >= params_.rejoin_grace_s)
        rejoin_[arm] = false;
    }
  }
}

double SafetyGate::nextReleaseS() const {
  double next = kInf;
  for (int arm = 0; arm < 2; ++arm) {
    if (queue_[arm].empty() || latched_) continue;
    const Queued& head = queue_[arm].front();
    const double stale_at = head.arrival_s - head.age_at_arrival_s + params_.max_command_age_s;
    // Whether the head may be sent at t is monotone in t (every real-time bound grows with the time
    // since the previous sent command): bisect for the earliest t.
    double lo = out_[arm].t_s, hi = std::min(stale_at, out_[arm].t_s + 1.0);
    Eigen::VectorXd v;
    if (!timingFault(arm, head.q, hi, &v).empty()) {
      next = std::min(next, hi);
      continue;
    }
    for (int i = 0; i < 40 && hi - lo > 1e-6; ++i) {
      const double mid = 0.5 * (lo + hi);
      (timingFault(arm, head.q, mid, &v).empty() ? hi : lo) = mid;
    }
    next = std::min(next, hi);
  }
  return next;
}

void SafetyGate::brake(int arm, double now_s) {
  OutputState& o = out_[arm];
  const double gap = now_s - o.t_s;
  if (!(gap > 0.0)) return;
  const RobotModel& model = kin_.model(arm);
  const double a = params_.acceleration_limit_rad_s2;
  Eigen::VectorXd q = o.q, v = o.v;
  // A motion goes on only while it is live: the arm was sent a command within its stream's own period
  // (motionLive; for the first step judged when the hold began -- a refusal -- not at this tick). After a
  // longer silence -- the commands timed out, the gate itself was delayed -- the arm's target has stood
  // still, and braking from the old velocity would start it moving again: hold.
  const bool live = brake_fresh_[arm] ? brake_live_[arm] : motionLive(arm, now_s);
  if (!live || v.isZero(0.0)) {
    v.setZero();
    brake_fresh_[arm] = false;
    emit(arm, q, v, now_s, false, {});
    return;
  }
  // The step covers the time since the last command (at most the stream's own period and a half: live),
  // so the target keeps its real-time pace; the first step drops the velocity tolerance at once, as every
  // stopping distance the gate checked assumed.
  const double dt = gap;
  for (int j = 0; j < model.numJoints(); ++j) {
    const JointInfo& joint = model.joints()[size_t(j)];
    double speed = std::abs(o.v[j]);
    if (brake_fresh_[arm]) speed = std::max(0.0, speed - params_.velocity_change_tolerance_rad_s);
    // Never faster than it can still stop before the limit ahead (rounding only: sent commands kept room).
    const double room = o.v[j] > 0.0 ? joint.upper - o.q[j] : o.q[j] - joint.lower;
    speed = std::min(speed, std::sqrt(2.0 * a * std::max(0.0, room)));
    double step;
    if (speed <= a * dt) {  // stops within this step, after exactly its stopping distance
      step = speed * speed / (2.0 * a);
      v[j] = 0.0;
    } else {
      step = (speed - 0.5 * a * dt) * dt;
      v[j] = std::copysign(speed - a * dt, o.v[j]);
    }
    q[j] = std::clamp(o.q[j] + std::copysign(step, o.v[j]), joint.lower, joint.upper);
    // Within the real-time velocity windows of the commands sent before (two sent within a tick leave
    // less for the brake's next step).
    for (const Sent& h : o.history) {
      const double reach =
          params_.velocity_tolerance * joint.max_velocity * std::max(now_s - h.t_s, params_.tick_s);
      q[j] = std::clamp(q[j], h.q[j] - reach, h.q[j] + reach);
    }
  }
  brake_fresh_[arm] = false;
  Eigen::VectorXd theta_new = theta();
  theta_new.segment(kin_.offset(arm), model.numJoints()) = q;
  if (!collisionFault(theta_new).empty()) {
    // The way to the stop was clear when the command was sent (sampled); the other arm has moved since.
    // A stop harder than the acceleration limit is the lesser evil than a contact.
    ++brake_dead_stops_;
    q = o.q;
    v.setZero();
  }
  emit(arm, q, v, now_s, false, {});
}

void SafetyGate::tick(double now_s) {
  poll(now_s);
  if (!initialized_ || silent_) return;
  for (int arm = 0; arm < 2; ++arm) {
    if (!holding_[arm]) {
      if (latched_) {
        startHolding(arm, false, now_s);
      } else if (now_s - out_[arm].t_s > params_.command_timeout_s) {
        startHolding(arm, true, now_s);  // the commands stopped (not refused): take the sender up again
      }
    }
    // The drivers need a steady stream while an arm holds -- except while a command from a held arm at rest
    // waits for its time: a repeated hold would restart the real-time step it is waiting for.
    if (holding_[arm] && !(out_[arm].v.isZero(0.0) && !queue_[arm].empty())) brake(arm, now_s);
  }
}

std::vector<GateOutput> SafetyGate::takeOutputs() {
  std::vector<GateOutput> out;
  out.swap(outbox_);
  return out;
}

}  // namespace vpsc::safety
