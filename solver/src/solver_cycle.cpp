#include "vpsc/solver_cycle.hpp"

#include <algorithm>
#include <cmath>

#include "vpsc/errors.hpp"

namespace vpsc {

SolverNodeParams SolverNodeParams::load(const YamlMap& m) {
  m.allowOnly({"pair", "scene", "solver", "rate_hz", "trigger", "ee_goal_timeout_s",
               "viewpoint_goal_timeout_s", "joint_state_timeout_s", "resync_tolerance_rad"});
  SolverNodeParams p;
  p.file = m.file();
  p.solver_file = resolveRelativeTo(m.file(), m.string("solver"));
  p.rate_hz = m.number("rate_hz", 10.0, 1000.0, "Hz");
  const std::string trigger = m.string("trigger");
  if (trigger != "timer" && trigger != "ee_goal") {
    throw ConfigError(m.where("trigger") +
                      ": expected 'timer' (cycles at rate_hz) or 'ee_goal' (a cycle "
                      "per new EE goal, at most rate_hz), got '" +
                      trigger + "'");
  }
  p.trigger = trigger == "ee_goal" ? Trigger::kEeGoal : Trigger::kTimer;
  p.ee_goal_timeout_s = m.number("ee_goal_timeout_s", 0.001, 10.0, "s");
  p.viewpoint_goal_timeout_s = m.number("viewpoint_goal_timeout_s", 0.001, 10.0, "s");
  p.joint_state_timeout_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  p.resync_tolerance_rad = m.number("resync_tolerance_rad", 0.001, 1.0, "rad");
  return p;
}

namespace {

std::string staleMessage(const char* input, double timeout_s) {
  return std::string(input) + " stale (none within " + std::to_string(timeout_s).substr(0, 5) +
         " s): holding position";
}

}  // namespace

SolverParams SolverCycle::withNodeRate(SolverParams p, bool replay) const {
  p.update_rate_hz = params_.rate_hz;  // the velocity clamp per cycle follows the node's rate
  if (replay) p.time_budget_ms = kReplayTimeBudgetMs;
  return p;
}

SolverCycle::SolverCycle(const RobotPair& pair, const Scene& scene, SolverParams solver_params,
                         SolverNodeParams params, bool replay)
    : params_(std::move(params)),
      pair_(pair),
      solver_(pair, scene, withNodeRate(std::move(solver_params), replay)),
      kin_(pair),
      nm_(pair.manipulatorDof()),
      nc_(pair.cameraDof()),
      period_s_(1.0 / params_.rate_hz),
      theta_measured_(pair.startConfiguration()),
      command_(pair.startConfiguration()) {
  stale_messages_[0] = staleMessage("joint states", params_.joint_state_timeout_s);
  stale_messages_[1] = staleMessage("EE goal", params_.ee_goal_timeout_s);
  stale_messages_[2] = staleMessage("viewpoint goal", params_.viewpoint_goal_timeout_s);
  out_.command_rad = command_;
  out_.velocity_rad_s = Eigen::VectorXd::Zero(command_.size());
  start(0.0);
}

void SolverCycle::start(double now_s) {
  last_cycle_s_ = now_s;
  last_goal_cycle_s_ = now_s - 1.0;  // no goal cycle yet: well beyond kGoalsFlowingS
  deadline_s_ = now_s + period_s_;
}

void SolverCycle::takeJointState(int arm, const Eigen::VectorXd& q_rad, double received_s) {
  const int offset = arm == kManipulator ? 0 : nm_;
  theta_measured_.segment(offset, q_rad.size()) = q_rad;
  received_[arm] = true;
  joint_state_received_s_[arm] = received_s;
}

void SolverCycle::takeEeGoal(const EeGoal& goal, const Stamp& stamp, const Stamp& source_stamp,
                             double received_s) {
  ee_goal_ = goal;
  ee_goal_stamp_ = stamp;
  ee_goal_source_stamp_ = source_stamp;
  ee_goal_received_s_ = received_s;
  new_ee_goal_ = true;
}

void SolverCycle::takeViewpointGoal(const ViewpointGoal& goal, const WeightOverrides& weights,
                                    double received_s) {
  viewpoint_goal_ = goal;
  weights_ = weights;
  viewpoint_goal_received_s_ = received_s;
}

std::optional<SolverDecisions> SolverCycle::decide(double now_s, const Stamp& stamp) {
  const bool on_goals = params_.trigger == SolverNodeParams::Trigger::kEeGoal;
  // timer: cycles at rate_hz. ee_goal: a cycle as soon as a new EE goal arrives (at most 1 kHz), and on the
  // timer only when goals are overdue: half an interval late (their interval measured), or a period without
  // goals. Either way the velocity clamp uses the real time since the previous command.
  const bool due =
      now_s >= deadline_s_ || (on_goals && new_ee_goal_ && now_s >= last_cycle_s_ + kMinCycleSpacingS);
  if (!due) {
    if (on_goals && new_ee_goal_) deadline_s_ = std::min(deadline_s_, last_cycle_s_ + kMinCycleSpacingS);
    return std::nullopt;
  }
  SolverDecisions d;
  d.stamp = stamp;
  d.dt_s = period_s_;
  if (on_goals) d.dt_s = std::clamp(now_s - last_cycle_s_, kMinCycleTimeS, kMaxCycleTimePeriods * period_s_);
  if (on_goals && new_ee_goal_) {
    const double interval = now_s - last_goal_cycle_s_;
    if (interval >= kGoalIntervalRestartS) {
      goal_interval_s_ = 0.0;
    } else if (goal_interval_s_ > 0.0) {
      goal_interval_s_ =
          (1.0 - kGoalIntervalSmoothing) * goal_interval_s_ + kGoalIntervalSmoothing * interval;
    } else {
      goal_interval_s_ = interval;
    }
    last_goal_cycle_s_ = now_s;
  }
  last_cycle_s_ = now_s;
  if (!on_goals) {
    deadline_s_ = std::max(deadline_s_ + period_s_, now_s);
  } else {
    const bool goals_flowing = now_s - last_goal_cycle_s_ < kGoalsFlowingS;
    deadline_s_ =
        now_s + (goals_flowing ? std::max(period_s_, kOverdueGoalIntervals * goal_interval_s_) : period_s_);
  }
  // Which inputs are fresh, on the caller's clock.
  d.cycle = cycle_ + 1;
  const bool complete = jointStatesComplete();
  d.joint_states_fresh =
      complete && std::max(now_s - joint_state_received_s_[0], now_s - joint_state_received_s_[1]) <=
                      params_.joint_state_timeout_s;
  d.ee_goal_fresh = now_s - ee_goal_received_s_ <= params_.ee_goal_timeout_s;
  d.viewpoint_goal_fresh = now_s - viewpoint_goal_received_s_ <= params_.viewpoint_goal_timeout_s;
  // Start, and re-start after the arms did not follow (held on a timeout, moved by hand, a restarted
  // solver): from where the arms are, so the first command is no jump. Only while every input is fresh:
  // holding, the arms brake from the last command.
  if (complete) {
    const double offset = (theta_measured_ - command_).cwiseAbs().maxCoeff();
    const bool all_fresh = d.joint_states_fresh && d.ee_goal_fresh && d.viewpoint_goal_fresh;
    d.resync = !synced_ || (all_fresh && (offset > params_.resync_tolerance_rad ||
                                          (gate_holding_ && offset > kGateResyncToleranceRad)));
  }
  return d;
}

const SolverCycleOutput& SolverCycle::run(const SolverDecisions& d) {
  new_ee_goal_ = false;
  cycle_ = d.cycle;
  out_.hold = SolverHold::kNone;
  out_.has_commands = false;
  out_.has_camera_pose = false;
  out_.result = nullptr;
  out_.resync = SolverResync::kNone;
  out_.resync_offset_rad = 0.0;
  out_.evaluation_limit = 0;
  out_.status = SolveStatus::kInputsStale;
  // The operator sample behind this cycle's goal, for latency tracing: only on the first cycle that uses the
  // goal (a cycle without a new goal has none).
  const bool goal_is_new = d.ee_goal_fresh && ee_goal_stamp_ != last_cycle_ee_goal_stamp_;
  if (d.ee_goal_fresh) last_cycle_ee_goal_stamp_ = ee_goal_stamp_;
  out_.source_stamp = goal_is_new ? ee_goal_source_stamp_ : Stamp{};

  const bool complete = jointStatesComplete();
  if (!complete) {
    out_.hold = SolverHold::kWaitingForJointStates;
  } else if (!d.joint_states_fresh) {
    out_.hold = SolverHold::kJointStatesStale;
  } else if (!d.ee_goal_fresh) {
    out_.hold = SolverHold::kEeGoalStale;
  } else if (!d.viewpoint_goal_fresh) {
    out_.hold = SolverHold::kViewpointGoalStale;
  }
  double dt_s = d.dt_s;
  if (complete && (!synced_ || d.resync)) {
    const double offset = (theta_measured_ - command_).cwiseAbs().maxCoeff();
    out_.resync = !synced_                                            ? SolverResync::kStart
                  : offset > params_.resync_tolerance_rad             ? SolverResync::kOffset
                  : gate_holding_ && offset > kGateResyncToleranceRad ? SolverResync::kGateHolding
                                                                      : SolverResync::kRecorded;
    out_.resync_offset_rad = offset;
    solver_.reset(theta_measured_);
    command_ = theta_measured_;
    synced_ = true;
    dt_s = period_s_;  // no previous command: the first step is one period's worth
  }
  if (out_.hold != SolverHold::kNone) {
    switch (out_.hold) {
      case SolverHold::kWaitingForJointStates:
        out_.message = "waiting for joint states of both arms: holding position";
        break;
      case SolverHold::kJointStatesStale:
        out_.message = stale_messages_[0];
        break;
      case SolverHold::kEeGoalStale:
        out_.message = stale_messages_[1];
        break;
      default:
        out_.message = stale_messages_[2];
        break;
    }
    if (synced_) {  // hold: brake within the acceleration bound, then repeat the stopped configuration
      solver_.setCycleTime(dt_s);
      const SolveResult& r = solver_.brakeToHold("inputs stale: braking to a hold");
      command_ = r.theta;
      out_.command_rad = command_;
      out_.velocity_rad_s = solver_.commandedVelocity();
      out_.has_commands = true;
    }
    return out_;
  }
  if (!weights_applied_ || weights_ != applied_weights_) {
    solver_.applyWeightOverrides(weights_);
    applied_weights_ = weights_;
    weights_applied_ = true;
  }
  solver_.setCycleTime(dt_s);
  solver_.setEvaluationLimit(static_cast<int>(d.evaluation_limit));  // 0: the params' max_evaluations
  const SolveResult& r = solver_.solve(ee_goal_, viewpoint_goal_);
  if (r.stopped_by_time) out_.evaluation_limit = static_cast<uint32_t>(r.evaluations);
  command_ = r.theta;
  out_.command_rad = command_;
  out_.velocity_rad_s = solver_.commandedVelocity();
  out_.has_commands = true;
  out_.status = r.status;
  out_.message = r.message;
  out_.result = &r;

  kin_.update(command_);
  out_.has_camera_pose = true;
  out_.p_W_camera = kin_.p_W_camera;
  out_.q_W_camera = Eigen::Quaterniond(kin_.R_W_camera);
  out_.ee_position_error_m = (kin_.p_W_tip - ee_goal_.position_W).norm();
  out_.ee_orientation_error_rad =
      Eigen::Quaterniond(kin_.R_W_tip).angularDistance(ee_goal_.orientation_W.normalized());
  return out_;
}

}  // namespace vpsc
