#include "safety_gate_cycle.hpp"

#include <algorithm>
#include <cmath>

#include "vpsc/yaml_util.hpp"

namespace vpsc::safety {

SafetyGateNodeParams SafetyGateNodeParams::fromYaml(const YamlMap& m) {
  m.allowOnly({"pair", "scene", "rate_hz", "joint_state_timeout_s", "tracking_tolerance_rad",
               "consistent_joint_states", "joint_state_jitter_s", "rest_velocity_rad_s", "rejoin_grace_s",
               "reset_tolerance_rad", "command_timeout_s", "max_command_age_s", "velocity_tolerance",
               "min_step_time_s", "max_step_time_s", "acceleration_limit_rad_s2",
               "velocity_change_tolerance_rad_s", "collision_clearance_m", "latch"});
  SafetyGateNodeParams p;
  p.rate_hz = m.number("rate_hz", 10.0, 2000.0, " Hz");
  SafetyGateParams& g = p.gate;
  g.tick_s = 1.0 / p.rate_hz;
  g.joint_state_timeout_s = m.number("joint_state_timeout_s", 0.005, 10.0, " s");
  g.tracking_tolerance_rad = m.number("tracking_tolerance_rad", 0.01, 10.0, " rad");
  g.consistent_joint_states = m.integer("consistent_joint_states", 1, 100);
  g.joint_state_jitter_s = m.number("joint_state_jitter_s", 0.0, 1.0, " s");
  g.rest_velocity_rad_s = m.number("rest_velocity_rad_s", 0.0, 10.0, " rad/s");
  g.rejoin_grace_s = m.number("rejoin_grace_s", 0.0, 10.0, " s");
  g.reset_tolerance_rad = m.number("reset_tolerance_rad", 1e-4, 1.0, " rad");
  g.command_timeout_s = m.number("command_timeout_s", 0.005, 10.0, " s");
  g.max_command_age_s = m.number("max_command_age_s", 0.001, 10.0, " s");
  g.velocity_tolerance = m.number("velocity_tolerance", 1.0, 2.0);
  g.min_step_time_s = m.number("min_step_time_s", 1e-4, 1.0, " s");
  g.max_step_time_s = m.number("max_step_time_s", g.min_step_time_s, 1.0, " s");
  g.acceleration_limit_rad_s2 = m.number("acceleration_limit_rad_s2", 0.1, 1e4, " rad/s^2");
  g.velocity_change_tolerance_rad_s = m.number("velocity_change_tolerance_rad_s", 0.0, 1.0, " rad/s");
  g.collision_clearance_m = m.number("collision_clearance_m", 0.0, 0.5, " m");
  const YamlMap latch = m.map("latch");
  latch.allowOnly({"violations", "window_s"});
  g.violations_to_latch = latch.integer("violations", 1, 1000);
  g.latch_window_s = latch.number("window_s", 0.01, 3600.0, " s");
  return p;
}

namespace {

/// An implausible joint state is warned about at most this often (a driver glitching at 125 Hz would
/// otherwise fill the log); every one is still counted in the status.
constexpr double kImplausibleWarningIntervalS = 1.0;
/// vpsc/safety_status is published on every change and at least this often (the monitor's 1 Hz).
constexpr double kStatusPeriodS = 1.0;

const char* armKey(int arm) {
  return arm == kManipulator ? "manipulator" : "camera_arm";
}
/// " (the contact)" when the (re)start is in contact, which the core names in its last reason.
std::string contactNote(const SafetyGate& gate) {
  return gate.inContact() ? " (" + gate.lastReason() + ")" : std::string();
}
}  // namespace

SafetyGateCycle::SafetyGateCycle(const RobotPair& pair, const Scene& scene,
                                 const SafetyGateNodeParams& params)
    : params_(params), gate_(pair, scene, params.gate), tick_s_(1.0 / params.rate_hz) {}

void SafetyGateCycle::onJointState(const ReceivedJointState& sample, double now_s) {
  const bool was_latched = gate_.latched();
  const JointStateVerdict v =
      gate_.observeJointState(sample.arm, sample.q, now_s, sample.stamp_s, sample.writer);
  if (v == JointStateVerdict::kReanchored) {
    notice(GateNotice::Level::kWarn,
           std::string(armKey(sample.arm)) +
               ": joint states believed again after consistent samples away from the previous ones");
  }
  if (gate_.latched() && !was_latched) {  // a tracking error
    notice(GateNotice::Level::kError, "LATCHED: " + gate_.lastReason());
    said_reason_ = gate_.lastReason();
    status_dirty_ = true;
  }
}

void SafetyGateCycle::startIfReady(double now_s) {
  if ((gate_.implausibleJointStates() != said_implausible_ || gate_.foreignJointStates() != said_foreign_) &&
      now_s - last_implausible_warning_s_ >= kImplausibleWarningIntervalS) {
    notice(GateNotice::Level::kWarn,
           "joint states not believed so far: " + std::to_string(gate_.implausibleJointStates()) +
               " implausible (a jump beyond the velocity limit), " +
               std::to_string(gate_.foreignJointStates()) + " from a second writer");
    said_implausible_ = gate_.implausibleJointStates();
    said_foreign_ = gate_.foreignJointStates();
    last_implausible_warning_s_ = now_s;
    status_dirty_ = true;
  }
  if (gate_.initialized()) return;
  if (gate_.startIfReady(now_s)) {
    notice(GateNotice::Level::kInfo,
           "joint states of both arms: starting from the measured configuration" + contactNote(gate_));
    waiting_for_.clear();
    status_dirty_ = true;
  } else {
    waiting_for_ = gate_.notReadyToStart(now_s);
  }
}

void SafetyGateCycle::onReset(const std::string& requested_by, double now_s) {
  const std::string refused = gate_.requestReset(now_s);
  if (refused.empty()) {
    notice(GateNotice::Level::kInfo,
           "reset by '" + requested_by + "': starting from the measured configuration" + contactNote(gate_));
    said_reason_.clear();
  } else {
    notice(GateNotice::Level::kWarn, "reset from '" + requested_by + "' refused: " + refused);
  }
  status_dirty_ = true;  // every request is answered
}

void SafetyGateCycle::onCommand(const ReceivedCommand& received, double now_s) {
  if (!gate_.initialized()) {
    ++dropped_before_start_;  // nothing to check it against yet; the arms hold where they are
    return;
  }
  if (!received.unreadable.empty()) {
    gate_.refuseMalformed(received.unreadable, now_s, received.command.writer);
  } else {
    gate_.submit(received.command, now_s);
  }
  noteReason();
}

bool SafetyGateCycle::step(double now_s) {
  const bool tick_due = now_s >= next_tick_s_;
  if (tick_due) {
    // A late wake-up does not make the ticks after it come in a burst: the next one is a period from now.
    next_tick_s_ += tick_s_;
    if (next_tick_s_ < now_s) next_tick_s_ = now_s + tick_s_;
    const bool was_holding[2] = {gate_.holding(kManipulator), gate_.holding(kCameraArm)};
    gate_.tick(now_s);
    for (int arm = 0; arm < 2; ++arm) {
      if (gate_.holding(arm) && !was_holding[arm] && !gate_.latched()) {
        notice(GateNotice::Level::kWarn, std::string(armKey(arm)) + ": no command sent within " +
                                             std::to_string(params_.gate.command_timeout_s).substr(0, 5) +
                                             " s: braking to a hold");
      }
    }
  } else {
    gate_.poll(now_s);
  }
  noteReason();
  for (GateOutput& out : gate_.takeOutputs()) {
    if (out.forwarded) ++forwarded_;
    outputs_.push_back(std::move(out));
  }
  return tick_due;
}

double SafetyGateCycle::nextWakeS() const {
  const double release_s = gate_.nextReleaseS();
  return std::isfinite(release_s) ? std::min(next_tick_s_, release_s) : next_tick_s_;
}

std::vector<GateOutput> SafetyGateCycle::takeOutputs() {
  std::vector<GateOutput> out;
  out.swap(outputs_);
  return out;
}

std::vector<GateNotice> SafetyGateCycle::takeNotices() {
  std::vector<GateNotice> out;
  out.swap(notices_);
  return out;
}

void SafetyGateCycle::noteReason() {
  const std::string& reason = gate_.lastReason();
  if (reason == said_reason_) return;
  notice(GateNotice::Level::kWarn, (gate_.latched() ? "LATCHED: " : "refused: ") + reason);
  said_reason_ = reason;
  status_dirty_ = true;
}

bool SafetyGateCycle::statusDue(double now_s) const {
  // The solver re-syncs on a changed state, hold or silence: those go out at once.
  const bool changed =
      gate_.state() != published_state_ || gate_.holding(kManipulator) != published_holding_[0] ||
      gate_.holding(kCameraArm) != published_holding_[1] || gate_.silent() != published_silent_;
  return status_dirty_ || changed || now_s - last_status_s_ >= kStatusPeriodS;
}

GateStatus SafetyGateCycle::publishStatus(double now_s) {
  published_state_ = gate_.state();
  published_holding_[0] = gate_.holding(kManipulator);
  published_holding_[1] = gate_.holding(kCameraArm);
  published_silent_ = gate_.silent();
  status_dirty_ = false;
  last_status_s_ = now_s;
  return status();
}

GateStatus SafetyGateCycle::status() const {
  GateStatus s;
  s.state = gate_.state();
  s.initialized = gate_.initialized();
  s.latched = gate_.latched();
  s.silent = gate_.silent();
  s.holding[0] = gate_.holding(kManipulator);
  s.holding[1] = gate_.holding(kCameraArm);
  s.forwarded = forwarded_;
  s.refused = gate_.violations();
  s.last_violation = gate_.lastViolation();
  s.last_reason = gate_.lastReason();
  for (int v = 0; v < static_cast<int>(Violation::kCount); ++v)
    s.refusals[v] = gate_.refusals(static_cast<Violation>(v));
  s.deferred = gate_.deferred();
  s.implausible_joint_states = gate_.implausibleJointStates();
  s.foreign_joint_states = gate_.foreignJointStates();
  s.brake_dead_stops = gate_.brakeDeadStops();
  s.waiting_for = gate_.initialized() ? std::string() : waiting_for_;
  s.dropped_before_start = dropped_before_start_;
  return s;
}

}  // namespace vpsc::safety
