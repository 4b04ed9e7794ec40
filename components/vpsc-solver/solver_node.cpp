#include "solver_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace vpsc::solver_node {

namespace {

/// The node's monotonic clock, s: what SolverCycle's times are measured on.
double steadySeconds() {
  return std::chrono::duration<double>(node::SteadyClock::now().time_since_epoch()).count();
}
node::SteadyClock::time_point steadyTimePoint(double s) {
  return node::SteadyClock::time_point(
      std::chrono::duration_cast<node::SteadyClock::duration>(std::chrono::duration<double>(s)));
}

}  // namespace

bool viewpointGoalFromMsg(const vpsc_msgs_ViewpointGoal& m, int camera_dof, ViewpointGoal* goal,
                          WeightOverrides* weights, std::string* error) {
  ViewpointGoal g;
  g.target_W = node::fromMsg(m.target);
  g.ee_blend = m.ee_blend;
  g.outer_cone_rad = m.outer_cone_rad;
  g.inner_cone_rad = m.inner_cone_rad;
  g.goal_distance_m = m.goal_distance_m;
  g.nudge_camera = node::fromMsg(m.nudge);
  g.camera_position_goal_active = m.camera_position_goal_active;
  g.camera_position_goal_W = node::fromMsg(m.camera_position_goal);
  g.camera_posture_goal_active = m.camera_posture_goal_active;
  if (m.camera_posture_goal_active) {
    if (static_cast<int>(m.camera_posture_goal._length) != camera_dof) {
      *error = "viewpoint goal: camera_posture_goal has " + std::to_string(m.camera_posture_goal._length) +
               " joints, the camera arm " + std::to_string(camera_dof);
      return false;
    }
    g.camera_posture_goal.resize(camera_dof);
    for (int i = 0; i < camera_dof; ++i) g.camera_posture_goal[i] = m.camera_posture_goal._buffer[i];
  }
  for (uint32_t i = 0; i < m.weights._length; ++i) {
    const double w = m.weights._buffer[i].weight;
    if (!std::isfinite(w) || w < 0.0) {
      *error = std::string("viewpoint goal: weight of '") + m.weights._buffer[i].name + "' must be >= 0";
      return false;
    }
  }
  weights->clear();
  for (uint32_t i = 0; i < m.weights._length; ++i)
    weights->emplace_back(m.weights._buffer[i].name, m.weights._buffer[i].weight);
  *goal = g;
  return true;
}

vpsc_msgs_SolverState stateOf(SolveStatus s) {
  switch (s) {
    case SolveStatus::kConverged:
      return vpsc_msgs_SOLVER_CONVERGED;
    case SolveStatus::kBudgetExhausted:
      return vpsc_msgs_SOLVER_BUDGET_EXHAUSTED;
    case SolveStatus::kInvalidGoal:
      return vpsc_msgs_SOLVER_INVALID_GOAL;
    case SolveStatus::kOptimizerFailed:
      return vpsc_msgs_SOLVER_OPTIMIZER_FAILED;
    case SolveStatus::kCollisionHeld:
      return vpsc_msgs_SOLVER_COLLISION_HELD;
    case SolveStatus::kInCollision:
      return vpsc_msgs_SOLVER_IN_COLLISION;
    case SolveStatus::kInputsStale:
      return vpsc_msgs_SOLVER_INPUTS_STALE;
  }
  return vpsc_msgs_SOLVER_OPTIMIZER_FAILED;
}

SolverDecisions recordedDecisions(const node::StepLog& steps) {
  SolverDecisions d;
  d.cycle = steps.index();
  d.stamp = fromMsg(steps.stamp());
  d.dt_s = steps.dtSeconds();
  d.joint_states_fresh = steps.listed(dds::topics::kJointStates.name, node::armKey(kManipulator)) &&
                         steps.listed(dds::topics::kJointStates.name, node::armKey(kCameraArm));
  d.ee_goal_fresh = steps.listed(dds::topics::kEeGoal.name);
  d.viewpoint_goal_fresh = steps.listed(dds::topics::kViewpointGoal.name);
  d.resync = (steps.events() & vpsc_msgs_STEP_RESYNC) != 0;
  d.evaluation_limit = steps.evaluationLimit();
  return d;
}

SolverNode::SolverNode(const RobotPair& pair, const Scene& scene, SolverParams solver_params,
                       const SolverNodeParams& params, bool lockstep)
    : pair_(pair),
      scene_(scene),
      lockstep_(lockstep),
      cycle_(pair, scene, std::move(solver_params), params, /*replay=*/lockstep),
      nm_(pair.manipulatorDof()),
      nc_(pair.cameraDof()),
      status_(participant_),
      joint_states_(participant_, dds::topics::kJointStates),
      ee_goals_(participant_, dds::topics::kEeGoal),
      view_goals_(participant_, dds::topics::kViewpointGoal),
      safety_status_(participant_, dds::topics::kSafetyStatus),
      commands_(participant_, dds::topics::kJointCommands),
      camera_pose_(participant_, dds::topics::kCameraPose),
      solver_status_(participant_, dds::topics::kSolverStatus),
      steps_(participant_, "vpsc-solver", lockstep),
      waitset_(participant_),
      builders_{{pair, kManipulator}, {pair, kCameraArm}},
      objective_values_(cycle_.solver().params().objectives.size()) {
  // Woken by EE goals (the trigger) and the cycle deadline only; joint states and viewpoint goals are read
  // at each cycle (fewer context switches on a small machine: lower latency).
  if (params.trigger == SolverNodeParams::Trigger::kEeGoal || lockstep)
    waitset_.attach(ee_goals_.condition());
  if (lockstep) {
    waitset_.attach(steps_.condition());
    waitset_.attach(joint_states_.condition());
    waitset_.attach(view_goals_.condition());
  }
}

void SolverNode::takeInputs() {
  std::string error;
  if (!lockstep_) {  // a replay takes the recorded re-syncs from the steps instead
    safety_status_.take([&](const vpsc_msgs_SafetyStatus& m, const dds_sample_info_t&) {
      cycle_.takeSafetyStatus({m.initialized, m.latched, m.holding_manipulator, m.holding_camera_arm});
    });
  }
  joint_states_.take([&](const vpsc_msgs_JointState& m, const dds_sample_info_t&) {
    const int arm = node::armFromKey(m.arm);
    if (arm < 0) {
      input_error_ =
          std::string("joint state for unknown arm '") + m.arm + "' (expected manipulator or camera_arm)";
    } else if (!node::readJoints(pair_, arm, m.name, m.position, &q_, &error)) {
      input_error_ = error;
    } else {
      cycle_.takeJointState(arm, q_, steadySeconds());
    }
    steps_.saw(dds::topics::kJointStates.name, m.arm, m.header.stamp);
  });
  ee_goals_.take([&](const vpsc_msgs_EndEffectorGoal& m, const dds_sample_info_t&) {
    EeGoal goal;
    goal.position_W = node::positionOf(m.pose);
    goal.orientation_W = node::orientationOf(m.pose);  // the solver rejects non-unit ones (held)
    cycle_.takeEeGoal(goal, fromMsg(m.header.stamp), fromMsg(m.source_stamp), steadySeconds());
    steps_.saw(dds::topics::kEeGoal.name, "", m.header.stamp);
  });
  view_goals_.take([&](const vpsc_msgs_ViewpointGoal& m, const dds_sample_info_t&) {
    if (viewpointGoalFromMsg(m, nc_, &view_goal_, &weights_, &error)) {
      cycle_.takeViewpointGoal(view_goal_, weights_, steadySeconds());
      steps_.saw(dds::topics::kViewpointGoal.name, "", m.header.stamp);
    } else {
      input_error_ = error;
    }
  });
}

void SolverNode::publish(const SolverDecisions& d, const SolverCycleOutput& out) {
  const vpsc_msgs_Time stamp = toMsg(d.stamp), source = toMsg(out.source_stamp);
  if (out.has_commands) {
    commands_.write(builders_[kManipulator].command(out.command_rad.head(nm_), out.velocity_rad_s.head(nm_),
                                                    stamp, source, d.cycle));
    commands_.write(builders_[kCameraArm].command(out.command_rad.tail(nc_), out.velocity_rad_s.tail(nc_),
                                                  stamp, source, d.cycle));
  }
  if (out.has_camera_pose) {
    vpsc_msgs_CameraPose cp{};
    node::fillHeader(cp.header, "world", stamp);
    cp.pose = node::toMsg(out.p_W_camera, out.q_W_camera);
    camera_pose_.write(cp);
  }
  vpsc_msgs_SolverStatus st{};
  node::fillHeader(st.header, "world", stamp);
  st.cycle = d.cycle;
  st.source_stamp = source;
  node::copyString(st.message, out.message);
  if (out.hold == SolverHold::kWaitingForJointStates) {
    st.state = vpsc_msgs_SOLVER_WAITING;
  } else if (out.hold != SolverHold::kNone) {
    st.state = vpsc_msgs_SOLVER_INPUTS_STALE;
  } else {
    const SolveResult& r = *out.result;
    st.state = stateOf(r.status);
    st.solve_time_ms = r.solve_time_us / 1000.0;
    st.evaluations = static_cast<uint32_t>(r.evaluations);
    st.objective = r.objective;
    for (size_t i = 0; i < r.objectives.size() && i < objective_values_.size(); ++i) {
      node::copyString(objective_values_[i].name, *r.objectives[i].name);
      objective_values_[i].chi = r.objectives[i].chi;
      objective_values_[i].weighted = r.objectives[i].weighted;
    }
    st.objectives._buffer = objective_values_.data();
    st.objectives._length = st.objectives._maximum = static_cast<uint32_t>(
        std::min<size_t>({r.objectives.size(), objective_values_.size(), vpsc_msgs_MAX_OBJECTIVES}));
    st.objectives._release = false;
    st.ee_position_error_m = out.ee_position_error_m;
    st.ee_orientation_error_rad = out.ee_orientation_error_rad;
    st.min_clearance_m = r.distances.minClearance();
  }
  solver_status_.write(st);
  steps_.publish();
  if (out.hold != SolverHold::kNone) {
    status_.set(vpsc_msgs_STATUS_WARN, out.message);
  } else if (!input_error_.empty()) {
    status_.set(vpsc_msgs_STATUS_WARN, "input ignored: " + input_error_);
    input_error_.clear();
  } else {
    const SolveResult& r = *out.result;
    status_.set(r.held() ? vpsc_msgs_STATUS_WARN : vpsc_msgs_STATUS_OK,
                r.held() ? std::string(solveStatusName(r.status)) + ": " + r.message : "solving");
  }
  status_.tick();
}

int SolverNode::run() {
  const SolverNodeParams& p = cycle_.params();
  node::info("solving " + pair_.name + " in scene '" + scene_.name + "' at up to " +
             std::to_string(int(p.rate_hz)) + " Hz (" +
             (p.trigger == SolverNodeParams::Trigger::kEeGoal ? "a cycle per EE goal" : "timer") +
             ") on DDS domain " + std::to_string(participant_.domain()));
  cycle_.start(steadySeconds());
  for (;;) {
    std::optional<SolverDecisions> decisions;
    if (lockstep_) {
      if (!steps_.next(waitset_, [&] { takeInputs(); })) break;
      decisions = recordedDecisions(steps_);
    } else {
      if (!waitset_.waitUntil(steadyTimePoint(cycle_.deadline_s()))) break;
      takeInputs();
      // Stamped with the same instant the cycle time is measured from: the command's step is the solver's
      // motion over its cycle time, and the safety gate checks it against the stamps' spacing (taken later,
      // a preempted or stopped process would stamp a step it did not time).
      const double now_s = steadySeconds();
      decisions = cycle_.decide(now_s, fromMsg(node::nowStamp()));
      if (!decisions) continue;
      steps_.begin(decisions->cycle, toMsg(decisions->stamp), decisions->dt_s);
      if (decisions->joint_states_fresh) {
        steps_.used(dds::topics::kJointStates.name, node::armKey(kManipulator));
        steps_.used(dds::topics::kJointStates.name, node::armKey(kCameraArm));
      }
      if (decisions->ee_goal_fresh) steps_.used(dds::topics::kEeGoal.name);
      if (decisions->viewpoint_goal_fresh) steps_.used(dds::topics::kViewpointGoal.name);
    }
    status_.countCycle();
    const SolverCycleOutput& out = cycle_.run(*decisions);
    if (out.resync != SolverResync::kNone) {
      if (!lockstep_) steps_.setEvents(vpsc_msgs_STEP_RESYNC);
      if (out.resync == SolverResync::kOffset) {
        node::warn("arms are " + std::to_string(out.resync_offset_rad) +
                   " rad from the last command: re-syncing");
      } else if (out.resync != SolverResync::kStart) {
        node::warn("the safety gate holds the arms " + std::to_string(out.resync_offset_rad) +
                   " rad from the last command: re-syncing");
      }
    }
    if (!lockstep_ && out.evaluation_limit > 0) steps_.setEvaluationLimit(out.evaluation_limit);
    publish(*decisions, out);
  }
  node::info("stopped after " + std::to_string(cycle_.cycles()) + " cycles");
  return 0;
}

}  // namespace vpsc::solver_node
