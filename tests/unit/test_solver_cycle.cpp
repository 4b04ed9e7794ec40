// SolverCycle (solver/include/vpsc/solver_cycle.hpp), the solver node's decisions without DDS, on an
// injected clock: what the docs promise when an input is missing (stale EE goal, viewpoint goal or joint
// states: brake to a hold and say which), re-sync (a restarted solver, the safety gate holding), the ee_goal
// trigger's timing, the "goal is new" source stamp; SolverNodeParams' loading; and the node's conversion of
// a viewpoint goal message.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "params_variant.hpp"
#include "solver_node.hpp"
#include "test_support.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/solver_cycle.hpp"

namespace vpsc {
namespace {

using test::paramsPath;

struct Rig {
  RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  Scene scene = Scene::loadFile(paramsPath("scenes/box.yaml"));
  SolverNodeParams params = SolverNodeParams::loadFile(paramsPath("nodes/solver.yaml"));
  EeGoal ee_goal;
  int nm = pair.manipulatorDof();
  int stamp_ns = 0;  // the stamps of the goals sent, 1 ms apart

  explicit Rig(SolverNodeParams::Trigger trigger = SolverNodeParams::Trigger::kTimer) {
    params.trigger = trigger;
    DualArmKinematics kin(pair);
    kin.update(pair.startConfiguration());
    ee_goal.position_W = kin.p_W_tip;  // where the tip is: the solver holds it there
    ee_goal.orientation_W = Eigen::Quaterniond(kin.R_W_tip);
  }
  SolverCycle cycle() const {
    return SolverCycle(pair, scene, SolverParams::loadFile(params.solver_file), params);
  }
  void joints(SolverCycle& c, const Eigen::VectorXd& theta, double t) const {
    c.takeJointState(kManipulator, theta.head(nm), t);
    c.takeJointState(kCameraArm, theta.tail(pair.cameraDof()), t);
  }
  void eeGoal(SolverCycle& c, double t) {
    stamp_ns += 1000000;
    c.takeEeGoal(ee_goal, Stamp{100, static_cast<uint32_t>(stamp_ns)},
                 Stamp{99, static_cast<uint32_t>(stamp_ns)}, t);
  }
  void viewGoal(SolverCycle& c, double t) const { c.takeViewpointGoal(ViewpointGoal(), {}, t); }
  /// Every input fresh at t, the arms where the cycle commanded them.
  void all(SolverCycle& c, const Eigen::VectorXd& theta, double t) {
    joints(c, theta, t);
    eeGoal(c, t);
    viewGoal(c, t);
  }
};

/// A cycle at t, which must be due.
const SolverCycleOutput& cycleAt(SolverCycle& c, double t, SolverDecisions* decided = nullptr) {
  const std::optional<SolverDecisions> d = c.decide(t, Stamp{static_cast<int32_t>(t), 0});
  EXPECT_TRUE(d.has_value()) << "no cycle due at t = " << t;
  static SolverDecisions none;
  if (decided) *decided = d ? *d : none;
  return c.run(d ? *d : none);
}

TEST(SolverNodeParams, ShippedFileLoads) {
  const SolverNodeParams p = SolverNodeParams::loadFile(paramsPath("nodes/solver.yaml"));
  EXPECT_EQ(p.solver_file, paramsPath("solver.yaml"));
  EXPECT_EQ(p.rate_hz, 125.0);
  EXPECT_EQ(p.trigger, SolverNodeParams::Trigger::kEeGoal);
  EXPECT_EQ(p.ee_goal_timeout_s, 0.25);
  EXPECT_EQ(p.viewpoint_goal_timeout_s, 0.25);
  EXPECT_EQ(p.joint_state_timeout_s, 0.1);
  EXPECT_EQ(p.resync_tolerance_rad, 0.1);
}

TEST(SolverNodeParams, BadValuesAreRefusedNamingFileKeyValueAndRange) {
  auto load = [](const std::string& path) { SolverNodeParams::loadFile(path); };
  const std::string file = "nodes/solver.yaml";
  test::expectError(file, "rate_hz: 125", "rate_hz: 5", load, {"rate_hz", "value 5", "[10, 1000]"});
  test::expectError(file, "rate_hz: 125", "rate_hz: fast", load,
                    {"rate_hz", "expected a finite number", "'fast'"});
  test::expectError(file, "trigger: ee_goal", "trigger: goal", load,
                    {"trigger", "expected 'timer'", "'ee_goal'", "got 'goal'"});
  test::expectError(file, "ee_goal_timeout_s: 0.25", "ee_goal_timeout_s: 0", load,
                    {"ee_goal_timeout_s", "value 0", "[0.001, 10]"});
  test::expectError(file, "viewpoint_goal_timeout_s: 0.25", "viewpoint_goal_timeout_s: 11", load,
                    {"viewpoint_goal_timeout_s", "value 11", "[0.001, 10]"});
  test::expectError(file, "joint_state_timeout_s: 0.1", "joint_state_timeout_s: -1", load,
                    {"joint_state_timeout_s", "value -1", "[0.001, 10]"});
  test::expectError(file, "resync_tolerance_rad: 0.1", "resync_tolerance_rad: 2", load,
                    {"resync_tolerance_rad", "value 2", "[0.001, 1]"});
  test::expectError(file, "resync_tolerance_rad: 0.1", "resync_tolerance: 0.1", load,
                    {"resync_tolerance", "unknown key", "resync_tolerance_rad"});
  test::expectError(file, "joint_state_timeout_s: 0.1", "", load,
                    {"joint_state_timeout_s", "required key is missing"});
}

TEST(SolverCycle, StaleEeGoalBrakesToAHoldAndSaysWhich) {
  Rig rig;
  SolverCycle c = rig.cycle();
  Eigen::VectorXd theta = rig.pair.startConfiguration();
  double t = 0.0;
  // A moving goal: the arms are moving when the goals stop.
  for (int k = 0; k < 30; ++k) {
    t += 0.008;
    rig.ee_goal.position_W.x() += 0.002;
    rig.all(c, theta, t - 0.001);
    const SolverCycleOutput& out = cycleAt(c, t);
    ASSERT_EQ(out.hold, SolverHold::kNone) << out.message;
    theta = out.command_rad;
  }
  EXPECT_GT(c.solver().commandedVelocity().norm(), 0.05);
  // The EE goals stop; joint states and viewpoint goals keep coming.
  const double last_goal_s = t - 0.001;
  double previous_speed = c.solver().commandedVelocity().norm();
  bool held = false;
  for (int k = 0; k < 100; ++k) {
    t += 0.008;
    rig.joints(c, theta, t - 0.001);
    rig.viewGoal(c, t - 0.001);
    SolverDecisions d;
    const SolverCycleOutput& out = cycleAt(c, t, &d);
    EXPECT_EQ(d.ee_goal_fresh, t - last_goal_s <= 0.25);
    if (d.ee_goal_fresh) {
      EXPECT_EQ(out.hold, SolverHold::kNone);
      theta = out.command_rad;
      // The braking starts from the last speed commanded before the hold, not from the speed when the goals
      // stopped: the solver goes on converging (on a wall-clock budget, so differently on a busy machine).
      previous_speed = out.velocity_rad_s.norm();
      continue;
    }
    held = true;
    EXPECT_EQ(out.hold, SolverHold::kEeGoalStale);
    EXPECT_EQ(out.status, SolveStatus::kInputsStale);
    EXPECT_EQ(out.message, "EE goal stale (none within 0.250 s): holding position");
    EXPECT_TRUE(out.has_commands);  // the hold is commanded: braking, then the stopped configuration
    EXPECT_FALSE(out.has_camera_pose);
    EXPECT_EQ(out.result, nullptr);
    EXPECT_EQ(out.resync, SolverResync::kNone);  // holding is no reason to re-sync
    const double speed = out.velocity_rad_s.norm();
    EXPECT_LE(speed, previous_speed + 1e-12);  // braking: never faster
    previous_speed = speed;
    theta = out.command_rad;
  }
  EXPECT_TRUE(held);
  EXPECT_EQ(previous_speed, 0.0);  // stopped
}

TEST(SolverCycle, StaleViewpointGoalOrJointStatesHoldAndSayWhich) {
  for (const SolverHold which : {SolverHold::kViewpointGoalStale, SolverHold::kJointStatesStale}) {
    Rig rig;
    SolverCycle c = rig.cycle();
    Eigen::VectorXd theta = rig.pair.startConfiguration();
    double t = 0.0, last_fed_s = 0.0;
    bool held = false;
    for (int k = 0; k < 80; ++k) {
      t += 0.008;
      const bool feed = k < 10;  // then the input stops
      if (feed) last_fed_s = t - 0.001;
      if (feed || which != SolverHold::kJointStatesStale) rig.joints(c, theta, t - 0.001);
      if (feed || which != SolverHold::kViewpointGoalStale) rig.viewGoal(c, t - 0.001);
      rig.eeGoal(c, t - 0.001);
      SolverDecisions d;
      const SolverCycleOutput& out = cycleAt(c, t, &d);
      const double timeout = which == SolverHold::kJointStatesStale ? rig.params.joint_state_timeout_s
                                                                    : rig.params.viewpoint_goal_timeout_s;
      const bool stale = t - last_fed_s > timeout;
      EXPECT_EQ(which == SolverHold::kJointStatesStale ? !d.joint_states_fresh : !d.viewpoint_goal_fresh,
                stale);
      if (!stale) {
        EXPECT_EQ(out.hold, SolverHold::kNone) << out.message;
      } else {
        held = true;
        EXPECT_EQ(out.hold, which);
        EXPECT_EQ(out.message, which == SolverHold::kJointStatesStale
                                   ? "joint states stale (none within 0.100 s): holding position"
                                   : "viewpoint goal stale (none within 0.250 s): holding position");
        EXPECT_TRUE(out.has_commands);
        EXPECT_FALSE(out.has_camera_pose);
      }
      theta = out.command_rad;
    }
    EXPECT_TRUE(held);
  }
}

TEST(SolverCycle, WaitsForTheJointStatesOfBothArms) {
  Rig rig;
  SolverCycle c = rig.cycle();
  rig.eeGoal(c, 0.001);
  rig.viewGoal(c, 0.001);
  c.takeJointState(kManipulator, rig.pair.startConfiguration().head(rig.nm), 0.001);
  SolverDecisions d;
  const SolverCycleOutput& out = cycleAt(c, 0.008, &d);
  EXPECT_FALSE(d.joint_states_fresh);
  EXPECT_FALSE(d.resync);
  EXPECT_EQ(out.hold, SolverHold::kWaitingForJointStates);
  EXPECT_EQ(out.message, "waiting for joint states of both arms: holding position");
  EXPECT_FALSE(out.has_commands);  // nothing to hold yet
}

TEST(SolverCycle, RestartedSolverResyncsToTheArmsWithoutAJump) {
  Rig rig;
  // The arms are where a previous solver left them, away from the start configuration.
  Eigen::VectorXd arms = rig.pair.startConfiguration();
  arms[1] += 0.3;
  arms[rig.nm + 2] -= 0.3;
  SolverCycle c = rig.cycle();
  rig.all(c, arms, 0.007);
  SolverDecisions d;
  const SolverCycleOutput& first = cycleAt(c, 0.008, &d);
  EXPECT_TRUE(d.resync);
  EXPECT_EQ(first.resync, SolverResync::kStart);
  ASSERT_EQ(first.hold, SolverHold::kNone) << first.message;
  // From where the arms are: one cycle's motion at most, not 0.3 rad.
  EXPECT_LT((first.command_rad - arms).cwiseAbs().maxCoeff(), 0.05);
  Eigen::VectorXd theta = first.command_rad;
  // Running, then the arms do not follow (held, moved by hand): more than resync_tolerance_rad away.
  double t = 0.008;  // the timer's deadlines, summed as the cycle sums them
  for (int k = 2; k <= 5; ++k) {
    t += 0.008;
    rig.all(c, theta, t - 0.001);
    const SolverCycleOutput& out = cycleAt(c, t, &d);
    EXPECT_FALSE(d.resync);
    EXPECT_EQ(out.resync, SolverResync::kNone);
    theta = out.command_rad;
  }
  Eigen::VectorXd moved = theta;
  moved[0] += 0.15;
  t += 0.008;
  rig.all(c, moved, t - 0.001);
  const SolverCycleOutput& out = cycleAt(c, t, &d);
  EXPECT_TRUE(d.resync);
  EXPECT_EQ(out.resync, SolverResync::kOffset);
  EXPECT_NEAR(out.resync_offset_rad, 0.15, 1e-9);
  EXPECT_LT((out.command_rad - moved).cwiseAbs().maxCoeff(), 0.05);
}

TEST(SolverCycle, TheGateHoldsWhenStartedAndLatchedOrHoldingAnArm) {
  Rig rig;
  SolverCycle c = rig.cycle();
  using Gate = SolverCycle::GateState;
  c.takeSafetyStatus(Gate{false, true, true, true});
  EXPECT_FALSE(c.gateHolding()) << "a gate that has not started holds nothing yet";
  c.takeSafetyStatus(Gate{true, false, false, false});
  EXPECT_FALSE(c.gateHolding());
  c.takeSafetyStatus(Gate{true, true, false, false});
  EXPECT_TRUE(c.gateHolding()) << "latched";
  c.takeSafetyStatus(Gate{true, false, true, false});
  EXPECT_TRUE(c.gateHolding()) << "holding the manipulator";
  c.takeSafetyStatus(Gate{true, false, false, true});
  EXPECT_TRUE(c.gateHolding()) << "holding the camera arm";
}

TEST(SolverCycle, GateHoldingResyncsAtTheTighterTolerance) {
  for (const bool gate_holding : {false, true}) {
    Rig rig;
    SolverCycle c = rig.cycle();
    Eigen::VectorXd theta = rig.pair.startConfiguration();
    double t = 0.0;
    for (int k = 1; k <= 3; ++k) {
      t += 0.008;
      rig.all(c, theta, t - 0.001);
      theta = cycleAt(c, t).command_rad;
    }
    // The arms 0.01 rad from the command: within resync_tolerance_rad, beyond the gate's tolerance.
    Eigen::VectorXd arms = theta;
    arms[3] += 0.01;
    c.takeSafetyStatus({true, false, gate_holding, false});
    t += 0.008;
    rig.all(c, arms, t - 0.001);
    SolverDecisions d;
    const SolverCycleOutput& out = cycleAt(c, t, &d);
    EXPECT_EQ(d.resync, gate_holding);
    EXPECT_EQ(out.resync, gate_holding ? SolverResync::kGateHolding : SolverResync::kNone);
    if (gate_holding) {
      EXPECT_LT((out.command_rad - arms).cwiseAbs().maxCoeff(), 0.05);
    }
  }
  // Within the gate's tolerance (its hold to round-off): no re-sync even while it holds.
  Rig rig;
  SolverCycle c = rig.cycle();
  Eigen::VectorXd theta = rig.pair.startConfiguration();
  double t = 0.0;
  for (int k = 1; k <= 3; ++k) {
    t += 0.008;
    rig.all(c, theta, t - 0.001);
    theta = cycleAt(c, t).command_rad;
  }
  theta[3] += 0.001;
  c.takeSafetyStatus({true, false, true, false});
  t += 0.008;
  rig.all(c, theta, t - 0.001);
  EXPECT_EQ(cycleAt(c, t).resync, SolverResync::kNone);
}

TEST(SolverCycle, EeGoalTriggerSpacingAndOverdueTimer) {
  Rig rig(SolverNodeParams::Trigger::kEeGoal);
  SolverCycle c = rig.cycle();
  const Eigen::VectorXd theta = rig.pair.startConfiguration();
  c.start(10.0);
  EXPECT_DOUBLE_EQ(c.deadline_s(), 10.008);  // a period without goals
  rig.joints(c, theta, 10.0);
  rig.viewGoal(c, 10.0);
  // A goal 0.2 ms after the last cycle: not before the 1 ms spacing, then at once.
  rig.eeGoal(c, 10.0002);
  EXPECT_FALSE(c.decide(10.0002, Stamp{}).has_value());
  EXPECT_DOUBLE_EQ(c.deadline_s(), 10.001);
  std::optional<SolverDecisions> d = c.decide(10.001, Stamp{});
  ASSERT_TRUE(d.has_value());
  EXPECT_DOUBLE_EQ(d->dt_s, 0.001);  // the real time since the previous cycle, at least 1 ms
  c.run(*d);
  // Goals every 10 ms: a cycle per goal; the timer waits 1.5 measured intervals for the next one.
  double t = 10.001;
  for (int k = 0; k < 5; ++k) {
    EXPECT_FALSE(c.decide(t + 0.005, Stamp{}).has_value());  // no goal, not overdue
    t += 0.010;
    rig.joints(c, theta, t);
    rig.viewGoal(c, t);
    rig.eeGoal(c, t);
    d = c.decide(t, Stamp{});
    ASSERT_TRUE(d.has_value());
    EXPECT_NEAR(d->dt_s, 0.010, 1e-9);
    c.run(*d);
    if (k > 0) {
      EXPECT_NEAR(c.deadline_s(), t + 0.015, 1e-9);
    }
  }
  // The goals stop: the overdue timer, 1.5 intervals after the last goal ...
  EXPECT_FALSE(c.decide(t + 0.014, Stamp{}).has_value());
  d = c.decide(t + 0.015, Stamp{});
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(d->dt_s, 0.015, 1e-9);
  c.run(*d);
  // ... and once goals are no longer flowing (0.1 s), a cycle per period, its dt clamped to two periods.
  double now = t + 0.015;
  for (int k = 0; k < 12; ++k) {
    now = c.deadline_s();
    d = c.decide(now, Stamp{});
    ASSERT_TRUE(d.has_value());
    EXPECT_LE(d->dt_s, 2.0 / rig.params.rate_hz);
    c.run(*d);
  }
  EXPECT_NEAR(c.deadline_s() - now, 1.0 / rig.params.rate_hz, 1e-9);
  // A long pause, then a goal: the first cycle's dt is two periods, not the pause.
  rig.all(c, theta, now + 0.5);
  d = c.decide(now + 0.5, Stamp{});
  ASSERT_TRUE(d.has_value());
  EXPECT_DOUBLE_EQ(d->dt_s, 2.0 / rig.params.rate_hz);
}

TEST(SolverCycle, TimerTriggerIgnoresGoalsBetweenPeriods) {
  Rig rig(SolverNodeParams::Trigger::kTimer);
  SolverCycle c = rig.cycle();
  c.start(0.0);
  rig.all(c, rig.pair.startConfiguration(), 0.002);
  EXPECT_FALSE(c.decide(0.003, Stamp{}).has_value());  // a new goal does not start a cycle
  EXPECT_DOUBLE_EQ(c.deadline_s(), 0.008);
  std::optional<SolverDecisions> d = c.decide(0.008, Stamp{});
  ASSERT_TRUE(d.has_value());
  EXPECT_DOUBLE_EQ(d->dt_s, 0.008);  // one period, whatever the time
  c.run(*d);
  EXPECT_DOUBLE_EQ(c.deadline_s(), 0.016);
  // Late (a preempted process): the next deadline is not in the past.
  d = c.decide(0.050, Stamp{});
  ASSERT_TRUE(d.has_value());
  EXPECT_DOUBLE_EQ(c.deadline_s(), 0.050);
}

TEST(SolverCycle, SourceStampOnlyOnTheFirstCycleUsingAGoal) {
  Rig rig;
  SolverCycle c = rig.cycle();
  const Eigen::VectorXd theta = rig.pair.startConfiguration();
  double t = 0.008;
  rig.all(c, theta, t - 0.001);
  const SolverCycleOutput& first = cycleAt(c, t);
  EXPECT_EQ(first.source_stamp, (Stamp{99, static_cast<uint32_t>(rig.stamp_ns)}));
  // The same goal, still fresh, on the next cycle: no source stamp.
  t += 0.008;
  rig.joints(c, first.command_rad, t - 0.001);
  rig.viewGoal(c, t - 0.001);
  EXPECT_EQ(cycleAt(c, t).source_stamp, Stamp{});
  // A new goal: its source stamp, once.
  t += 0.008;
  rig.all(c, theta, t - 0.001);
  EXPECT_EQ(cycleAt(c, t).source_stamp, (Stamp{99, static_cast<uint32_t>(rig.stamp_ns)}));
  t += 0.008;
  rig.joints(c, theta, t - 0.001);
  rig.viewGoal(c, t - 0.001);
  EXPECT_EQ(cycleAt(c, t).source_stamp, Stamp{});
}

TEST(SolverCycle, ReplayedDecisionsAreRunAsRecorded) {
  // What lockstep does: the recorded decisions, not the clock's. A recorded re-sync is taken even within
  // the tolerance; a recorded evaluation limit cuts the solve there.
  Rig rig;
  SolverCycle c(rig.pair, rig.scene, SolverParams::loadFile(rig.params.solver_file), rig.params,
                /*replay=*/true);
  Eigen::VectorXd theta = rig.pair.startConfiguration();
  rig.all(c, theta, 0.0);
  SolverDecisions d;
  d.cycle = 7;
  d.dt_s = 0.004;
  d.joint_states_fresh = d.ee_goal_fresh = d.viewpoint_goal_fresh = true;
  EXPECT_EQ(c.run(d).resync, SolverResync::kStart);
  theta = c.run(SolverDecisions(d)).command_rad;
  rig.ee_goal.position_W.z() += 0.05;
  rig.all(c, theta, 100.0);  // receive times do not matter
  d.cycle = 9;
  d.resync = true;
  d.evaluation_limit = 3;
  const SolverCycleOutput& out = c.run(d);
  EXPECT_EQ(out.resync, SolverResync::kRecorded);
  ASSERT_NE(out.result, nullptr);
  EXPECT_LE(out.result->evaluations, 3);
  EXPECT_EQ(c.cycles(), 9u);
}

// ---- the node's conversion of the arbiter's goal message ----

TEST(SolverNodeConversion, ViewpointGoalOfAnotherPostureLengthIsRefused) {
  const int camera_dof = 7;
  double posture[12] = {0.1, 0.2, 0.3};
  vpsc_msgs_ObjectiveWeight weight{};
  node::copyString(weight.name, "camera_nudge");
  weight.weight = 2.0;
  vpsc_msgs_ViewpointGoal m{};
  m.goal_distance_m = 0.7;
  m.camera_posture_goal_active = true;
  m.camera_posture_goal._buffer = posture;
  m.camera_posture_goal._length = 3;
  m.weights._buffer = &weight;
  m.weights._length = 1;
  ViewpointGoal goal;
  goal.goal_distance_m = 0.5;
  WeightOverrides weights{{"ee_position", 1.0}};
  std::string error;
  EXPECT_FALSE(solver_node::viewpointGoalFromMsg(m, camera_dof, &goal, &weights, &error));
  EXPECT_EQ(error, "viewpoint goal: camera_posture_goal has 3 joints, the camera arm 7");
  EXPECT_EQ(goal.goal_distance_m, 0.5);  // untouched
  ASSERT_EQ(weights.size(), 1u);
  EXPECT_EQ(weights[0].first, "ee_position");

  m.camera_posture_goal._length = 7;
  ASSERT_TRUE(solver_node::viewpointGoalFromMsg(m, camera_dof, &goal, &weights, &error)) << error;
  EXPECT_EQ(goal.goal_distance_m, 0.7);
  ASSERT_EQ(goal.camera_posture_goal.size(), 7);
  EXPECT_EQ(goal.camera_posture_goal[2], 0.3);
  ASSERT_EQ(weights.size(), 1u);
  EXPECT_EQ(weights[0], (std::pair<std::string, double>("camera_nudge", 2.0)));
}

TEST(SolverNodeConversion, ANegativeWeightRefusesTheWholeGoal) {
  // Before, the weights before the bad one replaced the applied ones although the goal was refused.
  vpsc_msgs_ObjectiveWeight w[2]{};
  node::copyString(w[0].name, "camera_nudge");
  w[0].weight = 3.0;
  node::copyString(w[1].name, "cone_outer");
  w[1].weight = -1.0;
  vpsc_msgs_ViewpointGoal m{};
  m.weights._buffer = w;
  m.weights._length = 2;
  ViewpointGoal goal;
  WeightOverrides weights{{"ee_position", 1.0}};
  std::string error;
  EXPECT_FALSE(solver_node::viewpointGoalFromMsg(m, 7, &goal, &weights, &error));
  EXPECT_EQ(error, "viewpoint goal: weight of 'cone_outer' must be >= 0");
  ASSERT_EQ(weights.size(), 1u);
  EXPECT_EQ(weights[0].first, "ee_position");
  w[1].weight = std::nan("");
  EXPECT_FALSE(solver_node::viewpointGoalFromMsg(m, 7, &goal, &weights, &error));
  EXPECT_EQ(weights.size(), 1u);
}

}  // namespace
}  // namespace vpsc
