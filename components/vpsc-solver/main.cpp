// vpsc-solver: the dual-arm viewpoint solver as a DDS component. EE goal (vpsc/ee_goal) + viewpoint goal
// (vpsc/viewpoint_goal) + joint states (vpsc/joint_states) -> joint commands for both arms
// (vpsc/joint_commands), the camera pose (vpsc/camera_pose) and a status per cycle (vpsc/solver_status).
// It starts from the measured joint states, re-syncs to them whenever the arms are not where it commanded
// them (an arm that held position, a restart), and holds position -- saying which input -- when an input is
// stale.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "arms.hpp"
#include "node.hpp"
#include "steps.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/solver.hpp"
#include "vpsc/viewpoint_arbiter.hpp"

namespace {

constexpr const char* kUsage =
    "usage: vpsc-solver --params FILE [--pair FILE] [--scene FILE] [--lockstep]\n"
    "  EE goal + viewpoint goal + joint states -> joint commands, camera pose, solver status.\n"
    "  --lockstep: run exactly the cycles vpsc-bag play --lockstep sends (deterministic replay of a\n"
    "  recording) instead of the timer/trigger; no wall-clock time budget per solve.\n"
    "  Params (params/nodes/solver.yaml): pair, scene, solver (objectives file), rate_hz (10-1000),\n"
    "  trigger (timer | ee_goal), ee_goal_timeout_s, viewpoint_goal_timeout_s, joint_state_timeout_s,\n"
    "  resync_tolerance_rad.\n";

struct Params {
  std::string solver_file;
  double rate_hz = 125.0;
  bool trigger_on_ee_goal = false;
  double ee_goal_timeout_s = 0.25, viewpoint_goal_timeout_s = 0.25, joint_state_timeout_s = 0.1;
  double resync_tolerance_rad = 0.1;
};

Params loadParams(const vpsc::node::ParamsFile& file) {
  const vpsc::YamlMap& m = file.map();
  m.allowOnly({"pair", "scene", "solver", "rate_hz", "trigger", "ee_goal_timeout_s",
               "viewpoint_goal_timeout_s", "joint_state_timeout_s", "resync_tolerance_rad"});
  Params p;
  p.solver_file = file.path("solver");
  p.rate_hz = m.number("rate_hz", 10.0, 1000.0, "Hz");
  const std::string trigger = m.string("trigger");
  if (trigger != "timer" && trigger != "ee_goal") {
    throw vpsc::ConfigError(m.where("trigger") +
                            ": expected 'timer' (cycles at rate_hz) or 'ee_goal' (a cycle "
                            "per new EE goal, at most rate_hz), got '" +
                            trigger + "'");
  }
  p.trigger_on_ee_goal = trigger == "ee_goal";
  p.ee_goal_timeout_s = m.number("ee_goal_timeout_s", 0.001, 10.0, "s");
  p.viewpoint_goal_timeout_s = m.number("viewpoint_goal_timeout_s", 0.001, 10.0, "s");
  p.joint_state_timeout_s = m.number("joint_state_timeout_s", 0.001, 10.0, "s");
  p.resync_tolerance_rad = m.number("resync_tolerance_rad", 0.001, 1.0, "rad");
  return p;
}

vpsc_msgs_SolverState stateOf(vpsc::SolveStatus s) {
  switch (s) {
    case vpsc::SolveStatus::kConverged:
      return vpsc_msgs_SOLVER_CONVERGED;
    case vpsc::SolveStatus::kBudgetExhausted:
      return vpsc_msgs_SOLVER_BUDGET_EXHAUSTED;
    case vpsc::SolveStatus::kInvalidGoal:
      return vpsc_msgs_SOLVER_INVALID_GOAL;
    case vpsc::SolveStatus::kOptimizerFailed:
      return vpsc_msgs_SOLVER_OPTIMIZER_FAILED;
    case vpsc::SolveStatus::kCollisionHeld:
      return vpsc_msgs_SOLVER_COLLISION_HELD;
    case vpsc::SolveStatus::kInCollision:
      return vpsc_msgs_SOLVER_IN_COLLISION;
    case vpsc::SolveStatus::kInputsStale:
      return vpsc_msgs_SOLVER_INPUTS_STALE;
  }
  return vpsc_msgs_SOLVER_OPTIMIZER_FAILED;
}

/// The arbiter's goal message -> the solver's goal; false (with *error) if it does not fit this pair.
bool goalFromMsg(const vpsc_msgs_ViewpointGoal& m, int camera_dof, vpsc::ViewpointGoal* g,
                 vpsc::WeightOverrides* weights, std::string* error) {
  g->target_W = vpsc::node::fromMsg(m.target);
  g->ee_blend = m.ee_blend;
  g->outer_cone_rad = m.outer_cone_rad;
  g->inner_cone_rad = m.inner_cone_rad;
  g->goal_distance_m = m.goal_distance_m;
  g->nudge_camera = vpsc::node::fromMsg(m.nudge);
  g->camera_position_goal_active = m.camera_position_goal_active;
  g->camera_position_goal_W = vpsc::node::fromMsg(m.camera_position_goal);
  g->camera_posture_goal_active = m.camera_posture_goal_active;
  if (m.camera_posture_goal_active) {
    if (static_cast<int>(m.camera_posture_goal._length) != camera_dof) {
      *error = "viewpoint goal: camera_posture_goal has " + std::to_string(m.camera_posture_goal._length) +
               " joints, the camera arm " + std::to_string(camera_dof);
      return false;
    }
    g->camera_posture_goal.resize(camera_dof);
    for (int i = 0; i < camera_dof; ++i) g->camera_posture_goal[i] = m.camera_posture_goal._buffer[i];
  }
  weights->clear();
  for (uint32_t i = 0; i < m.weights._length; ++i) {
    const double w = m.weights._buffer[i].weight;
    if (!std::isfinite(w) || w < 0.0) {
      *error = std::string("viewpoint goal: weight of '") + m.weights._buffer[i].name + "' must be >= 0";
      return false;
    }
    weights->emplace_back(m.weights._buffer[i].name, w);
  }
  return true;
}

int run(int argc, char** argv) {
  using namespace vpsc;
  using node::SteadyClock;
  bool lockstep = false;
  const node::ParamsFile file(node::parseCommonOptions(
      argc, argv, kUsage, node::kUsesPairAndScene,
      [&](const std::string& flag, const auto&) { return flag == "--lockstep" && (lockstep = true); }));
  const Params p = loadParams(file);
  const RobotPair pair = RobotPair::loadFile(file.pairFile());
  const Scene scene = Scene::loadFile(file.sceneFile());
  SolverParams solver_params = SolverParams::loadFile(p.solver_file);
  solver_params.update_rate_hz = p.rate_hz;  // the velocity clamp per cycle follows the node's rate
  // A replay must not depend on this machine's speed: evaluations alone bound each solve, and a solve the
  // recording's time budget cut is cut at the evaluation count the step records.
  if (lockstep) solver_params.time_budget_ms = 1000.0;
  DualArmSolver solver(pair, scene, solver_params);
  DualArmKinematics kin(pair);
  const int nm = pair.manipulatorDof(), nc = pair.cameraDof();

  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Reader<vpsc_msgs_JointState> joint_states(participant, dds::topics::kJointStates);
  dds::Reader<vpsc_msgs_EndEffectorGoal> ee_goals(participant, dds::topics::kEeGoal);
  dds::Reader<vpsc_msgs_ViewpointGoal> view_goals(participant, dds::topics::kViewpointGoal);
  // The safety gate's state: while it holds an arm (its start, a timeout, a refusal, a latch) the arms do not
  // follow these commands, and the gate takes only commands from where they are -- so re-sync at once.
  dds::Reader<vpsc_msgs_SafetyStatus> safety_status(participant, dds::topics::kSafetyStatus);
  bool gate_holding = false;
  // Held by the gate, the arms are where its hold commands put them (to round-off): any offset larger than
  // this from the solver's last command means the commands are not being followed.
  constexpr double kGateResyncToleranceRad = 0.002;
  dds::Writer<vpsc_msgs_JointCommand> commands(participant, dds::topics::kJointCommands);
  dds::Writer<vpsc_msgs_CameraPose> camera_pose(participant, dds::topics::kCameraPose);
  dds::Writer<vpsc_msgs_SolverStatus> solver_status(participant, dds::topics::kSolverStatus);
  node::StepLog steps(participant, "vpsc-solver", lockstep);
  dds::WaitSet waitset(participant);
  // Woken by EE goals (the trigger) and the cycle deadline only; joint states and viewpoint goals are read
  // at each cycle (fewer context switches on a small machine: lower latency).
  if (p.trigger_on_ee_goal || lockstep) waitset.attach(ee_goals.condition());
  if (lockstep) {
    waitset.attach(steps.condition());
    waitset.attach(joint_states.condition());
    waitset.attach(view_goals.condition());
  }
  node::JointMessageBuilder builders[2] = {{pair, kManipulator}, {pair, kCameraArm}};
  node::JointStateCache measured(pair);

  EeGoal ee_goal;
  ViewpointGoal view_goal;
  WeightOverrides weights, applied_weights;
  bool weights_applied = false;
  vpsc_msgs_Time source_stamp{}, ee_goal_stamp{}, last_cycle_ee_goal_stamp{};
  SteadyClock::time_point ee_goal_at = node::longAgo(), view_goal_at = ee_goal_at;
  bool synced = false, new_ee_goal = false;
  Eigen::VectorXd command = pair.startConfiguration();
  unsigned long long cycle = 0;
  std::vector<vpsc_msgs_ObjectiveValue> objective_values(solver_params.objectives.size());
  std::string input_error;

  const auto period =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / p.rate_hz));
  constexpr auto kMinSpacing = std::chrono::milliseconds(1);  // at most 1 kHz, whatever the goal rate
  double goal_interval_s = 0.0;                               // measured EE goal interval (ee_goal mode)
  auto last_cycle = SteadyClock::now();
  vpsc_msgs_Time cycle_stamp = node::nowStamp();
  auto last_goal_cycle = last_cycle - std::chrono::seconds(1);
  auto deadline = last_cycle + period;
  auto take_inputs = [&] {
    std::string error;
    if (!lockstep) {  // a replay takes the recorded re-syncs from the steps instead
      safety_status.take([&](const vpsc_msgs_SafetyStatus& m, const dds_sample_info_t&) {
        gate_holding = m.initialized && (m.latched || m.holding_manipulator || m.holding_camera_arm);
      });
    }
    joint_states.take([&](const vpsc_msgs_JointState& m, const dds_sample_info_t&) {
      if (!measured.add(m, &error)) input_error = error;
      steps.saw(dds::topics::kJointStates.name, m.arm, m.header.stamp);
    });
    ee_goals.take([&](const vpsc_msgs_EndEffectorGoal& m, const dds_sample_info_t&) {
      ee_goal.position_W = node::positionOf(m.pose);
      ee_goal.orientation_W = node::orientationOf(m.pose);  // the solver rejects non-unit ones (held)
      source_stamp = m.source_stamp;
      ee_goal_stamp = m.header.stamp;
      ee_goal_at = SteadyClock::now();
      new_ee_goal = true;
      steps.saw(dds::topics::kEeGoal.name, "", m.header.stamp);
    });
    view_goals.take([&](const vpsc_msgs_ViewpointGoal& m, const dds_sample_info_t&) {
      ViewpointGoal g;
      if (goalFromMsg(m, nc, &g, &weights, &error)) {
        view_goal = g;
        view_goal_at = SteadyClock::now();
        steps.saw(dds::topics::kViewpointGoal.name, "", m.header.stamp);
      } else {
        input_error = error;
      }
    });
  };
  const std::string manipulator_key = node::armKey(kManipulator), camera_key = node::armKey(kCameraArm);
  node::info("solving " + pair.name + " in scene '" + scene.name + "' at up to " +
             std::to_string(int(p.rate_hz)) + " Hz (" +
             (p.trigger_on_ee_goal ? "a cycle per EE goal" : "timer") + ") on DDS domain " +
             std::to_string(participant.domain()));

  for (;;) {
    double cycle_dt_s = 1.0 / p.rate_hz;
    if (lockstep) {
      if (!steps.next(waitset, take_inputs)) break;
      cycle_dt_s = steps.dtSeconds();
    } else {
      if (!waitset.waitUntil(deadline)) break;
      take_inputs();
      const auto now = SteadyClock::now();
      // Stamped with the same instant the cycle time is measured from: the command's step is the solver's
      // motion over its cycle time, and the safety gate checks it against the stamps' spacing (taken later,
      // a preempted or stopped process would stamp a step it did not time).
      cycle_stamp = node::nowStamp();
      // timer: cycles at rate_hz. ee_goal: a cycle as soon as a new EE goal arrives (at most 1 kHz), and on
      // the timer only when goals are overdue: half an interval late (their interval measured), or a period
      // without goals. Either way the velocity clamp uses the real time since the previous command.
      const bool due =
          now >= deadline || (p.trigger_on_ee_goal && new_ee_goal && now >= last_cycle + kMinSpacing);
      if (!due) {
        if (p.trigger_on_ee_goal && new_ee_goal) deadline = std::min(deadline, last_cycle + kMinSpacing);
        continue;
      }
      const double elapsed_s = std::chrono::duration<double>(now - last_cycle).count();
      if (p.trigger_on_ee_goal) cycle_dt_s = std::clamp(elapsed_s, 1e-3, 2.0 / p.rate_hz);
      if (p.trigger_on_ee_goal && new_ee_goal) {
        const double interval = std::chrono::duration<double>(now - last_goal_cycle).count();
        // Smoothed; a gap of 0.25 s or more (the first goal, a pause) restarts the estimate.
        goal_interval_s = interval >= 0.25        ? 0.0
                          : goal_interval_s > 0.0 ? 0.9 * goal_interval_s + 0.1 * interval
                                                  : interval;
        last_goal_cycle = now;
      }
      last_cycle = now;
      if (!p.trigger_on_ee_goal) {
        deadline = std::max(deadline + period, now);
      } else {
        const bool goals_flowing = node::secondsSince(last_goal_cycle) < 0.1;
        const double wait_s =
            goals_flowing ? std::max(1.0 / p.rate_hz, 1.5 * goal_interval_s) : 1.0 / p.rate_hz;
        deadline =
            now + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(wait_s));
      }
    }
    new_ee_goal = false;
    // Which inputs are fresh: on this process's clock, or (lockstep) as the recorded step says.
    bool joints_fresh, ee_fresh, view_fresh;
    if (lockstep) {
      joints_fresh = steps.listed(dds::topics::kJointStates.name, manipulator_key) &&
                     steps.listed(dds::topics::kJointStates.name, camera_key);
      ee_fresh = steps.listed(dds::topics::kEeGoal.name);
      view_fresh = steps.listed(dds::topics::kViewpointGoal.name);
      cycle = steps.index();
    } else {
      joints_fresh = measured.complete() && measured.ageSeconds() <= p.joint_state_timeout_s;
      ee_fresh = node::secondsSince(ee_goal_at) <= p.ee_goal_timeout_s;
      view_fresh = node::secondsSince(view_goal_at) <= p.viewpoint_goal_timeout_s;
      ++cycle;
    }
    const vpsc_msgs_Time stamp = lockstep ? steps.stamp() : cycle_stamp;
    if (!lockstep) {
      steps.begin(cycle, stamp, cycle_dt_s);
      if (joints_fresh) {
        steps.used(dds::topics::kJointStates.name, manipulator_key);
        steps.used(dds::topics::kJointStates.name, camera_key);
      }
      if (ee_fresh) steps.used(dds::topics::kEeGoal.name);
      if (view_fresh) steps.used(dds::topics::kViewpointGoal.name);
    }
    // The operator sample behind this cycle's goal, for latency tracing: only on the first cycle that uses
    // the goal (a cycle without a new goal has none).
    const bool goal_is_new = ee_fresh && (ee_goal_stamp.sec != last_cycle_ee_goal_stamp.sec ||
                                          ee_goal_stamp.nanosec != last_cycle_ee_goal_stamp.nanosec);
    if (ee_fresh) last_cycle_ee_goal_stamp = ee_goal_stamp;
    const vpsc_msgs_Time cycle_source = goal_is_new ? source_stamp : vpsc_msgs_Time{0, 0};
    status.countCycle();

    vpsc_msgs_SolverStatus st{};
    node::fillHeader(st.header, "world", stamp);
    st.cycle = cycle;
    st.source_stamp = cycle_source;
    std::string why;
    if (!measured.complete()) {
      why = "waiting for joint states of both arms";
      st.state = vpsc_msgs_SOLVER_WAITING;
    } else if (!joints_fresh) {
      why = "joint states stale (none within " + std::to_string(p.joint_state_timeout_s).substr(0, 5) + " s)";
    } else if (!ee_fresh) {
      why = "EE goal stale (none within " + std::to_string(p.ee_goal_timeout_s).substr(0, 5) + " s)";
    } else if (!view_fresh) {
      why = "viewpoint goal stale (none within " + std::to_string(p.viewpoint_goal_timeout_s).substr(0, 5) +
            " s)";
    }
    if (measured.complete()) {
      // Start, and re-start after the arms did not follow (held on a timeout, moved by hand, a restarted
      // solver): from where the arms are, so the first command is no jump.
      const double offset = (measured.theta() - command).cwiseAbs().maxCoeff();
      const bool resync =
          lockstep ? !synced || (steps.events() & vpsc_msgs_STEP_RESYNC) != 0
                   : !synced || (why.empty() && (offset > p.resync_tolerance_rad ||
                                                 (gate_holding && offset > kGateResyncToleranceRad)));
      if (resync) {
        if (!lockstep) steps.setEvents(vpsc_msgs_STEP_RESYNC);
        if (synced && offset > p.resync_tolerance_rad) {
          node::warn("arms are " + std::to_string(offset) + " rad from the last command: re-syncing");
        } else if (synced) {
          node::warn("the safety gate holds the arms " + std::to_string(offset) +
                     " rad from the last command: re-syncing");
        }
        solver.reset(measured.theta());
        command = measured.theta();
        synced = true;
        cycle_dt_s = 1.0 / p.rate_hz;  // no previous command: the first step is one period's worth
      }
    }
    if (!why.empty()) {
      if (st.state != vpsc_msgs_SOLVER_WAITING) st.state = vpsc_msgs_SOLVER_INPUTS_STALE;
      node::copyString(st.message, why + ": holding position");
      status.set(vpsc_msgs_STATUS_WARN, why + ": holding position");
      if (synced) {  // hold: brake within the acceleration bound, then repeat the stopped configuration
        solver.setCycleTime(cycle_dt_s);
        const SolveResult& r = solver.brakeToHold("inputs stale: braking to a hold");
        command = r.theta;
        const Eigen::VectorXd& velocity = solver.commandedVelocity();
        commands.write(
            builders[kManipulator].command(command.head(nm), velocity.head(nm), stamp, cycle_source, cycle));
        commands.write(
            builders[kCameraArm].command(command.tail(nc), velocity.tail(nc), stamp, cycle_source, cycle));
      }
      solver_status.write(st);
      steps.publish();
      status.tick();
      continue;
    }
    if (!weights_applied || weights != applied_weights) {
      solver.applyWeightOverrides(weights);
      applied_weights = weights;
      weights_applied = true;
    }
    solver.setCycleTime(cycle_dt_s);
    if (lockstep) solver.setEvaluationLimit(static_cast<int>(steps.evaluationLimit()));
    const SolveResult& r = solver.solve(ee_goal, view_goal);
    if (!lockstep && r.stopped_by_time) steps.setEvaluationLimit(static_cast<uint32_t>(r.evaluations));
    command = r.theta;
    const Eigen::VectorXd& velocity = solver.commandedVelocity();
    commands.write(
        builders[kManipulator].command(command.head(nm), velocity.head(nm), stamp, cycle_source, cycle));
    commands.write(
        builders[kCameraArm].command(command.tail(nc), velocity.tail(nc), stamp, cycle_source, cycle));

    kin.update(command);
    vpsc_msgs_CameraPose cp{};
    node::fillHeader(cp.header, "world", stamp);
    cp.pose = node::toMsg(kin.p_W_camera, Eigen::Quaterniond(kin.R_W_camera));
    camera_pose.write(cp);

    st.state = stateOf(r.status);
    node::copyString(st.message, r.message);
    st.solve_time_ms = r.solve_time_us / 1000.0;
    st.evaluations = static_cast<uint32_t>(r.evaluations);
    st.objective = r.objective;
    for (size_t i = 0; i < r.objectives.size() && i < objective_values.size(); ++i) {
      node::copyString(objective_values[i].name, *r.objectives[i].name);
      objective_values[i].chi = r.objectives[i].chi;
      objective_values[i].weighted = r.objectives[i].weighted;
    }
    st.objectives._buffer = objective_values.data();
    st.objectives._length = st.objectives._maximum =
        static_cast<uint32_t>(std::min<size_t>(r.objectives.size(), 24));
    st.objectives._release = false;
    st.ee_position_error_m = (kin.p_W_tip - ee_goal.position_W).norm();
    st.ee_orientation_error_rad =
        Eigen::Quaterniond(kin.R_W_tip).angularDistance(ee_goal.orientation_W.normalized());
    st.min_clearance_m = r.distances.minClearance();
    solver_status.write(st);
    steps.publish();
    if (!input_error.empty()) {
      status.set(vpsc_msgs_STATUS_WARN, "input ignored: " + input_error);
      input_error.clear();
    } else {
      status.set(r.held() ? vpsc_msgs_STATUS_WARN : vpsc_msgs_STATUS_OK,
                 r.held() ? std::string(solveStatusName(r.status)) + ": " + r.message : "solving");
    }
    status.tick();
  }
  node::info("stopped after " + std::to_string(cycle) + " cycles");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vpsc::node::runMain("vpsc-solver", kUsage, [&] { return run(argc, argv); });
}
