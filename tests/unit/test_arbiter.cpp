// The viewpoint arbiter's state machine through every transition, its params validation, and the simulated
// arms.
#include <gtest/gtest.h>

#include "arbiter_input.hpp"
#include "params_variant.hpp"
#include "test_support.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/simulated_arms.hpp"
#include "vpsc/solver.hpp"
#include "vpsc/viewpoint_arbiter.hpp"

namespace vpsc {
namespace {

using test::paramsPath;

ViewpointParams shipped() {
  return ViewpointParams::loadFile(paramsPath("viewpoint.yaml"));
}

ArbiterInput input(bool visible) {
  return test::arbiterInput(visible);
}

TEST(Arbiter, AutoVisibleGrowsTheOuterConeToItsMaximum) {
  const ViewpointParams p = shipped();
  ViewpointArbiter a(p);
  const ArbiterOutput& first = a.update(input(true));
  EXPECT_EQ(first.mode, ViewpointMode::kAuto);
  EXPECT_TRUE(first.weights_changed);  // the first update after reset applies auto's weights
  EXPECT_NEAR(first.goal.outer_cone_rad, p.outer_cone_default_rad + p.outer_cone_grow_rate_rad_s * 0.008,
              1e-12);
  for (int i = 0; i < 2000; ++i) a.update(input(true));
  EXPECT_DOUBLE_EQ(a.output().goal.outer_cone_rad, p.outer_cone_max_rad);
  EXPECT_FALSE(a.output().weights_changed);
  EXPECT_DOUBLE_EQ(a.output().goal.goal_distance_m, p.distance_default_m);
  EXPECT_DOUBLE_EQ(a.output().goal.ee_blend, 1.0);
  EXPECT_FALSE(a.output().request_candidate);
}

TEST(Arbiter, HiddenShrinksTheConeToTheInnerOneThenMovesCloserThenRelaxes) {
  ViewpointParams p = shipped();
  p.search_enabled = false;  // the paper's search alone
  ViewpointArbiter a(p);
  double previous = p.outer_cone_default_rad;
  int steps_to_inner = 0;
  while (a.update(input(false)).goal.outer_cone_rad > p.inner_cone_rad) {
    EXPECT_LT(a.output().goal.outer_cone_rad, previous);
    EXPECT_DOUBLE_EQ(a.output().goal.goal_distance_m, p.distance_default_m);  // d waits for r_o = r_i
    previous = a.output().goal.outer_cone_rad;
    ASSERT_LT(++steps_to_inner, 10000);
  }
  EXPECT_NEAR(steps_to_inner * 0.008,
              (p.outer_cone_default_rad - p.inner_cone_rad) / p.outer_cone_shrink_rate_rad_s, 0.02);
  a.update(input(false));
  EXPECT_NEAR(a.output().goal.goal_distance_m, p.distance_default_m - p.distance_shrink_rate_m_s * 0.008,
              1e-12);
  for (int i = 0; i < 2000; ++i) a.update(input(false));
  EXPECT_DOUBLE_EQ(a.output().goal.goal_distance_m, p.distance_min_m);
  EXPECT_DOUBLE_EQ(a.output().goal.outer_cone_rad, p.inner_cone_rad);
  // Visible again: r_o grows and d relaxes back to its default.
  for (int i = 0; i < 2000; ++i) a.update(input(true));
  EXPECT_DOUBLE_EQ(a.output().goal.goal_distance_m, p.distance_default_m);
  EXPECT_DOUBLE_EQ(a.output().goal.outer_cone_rad, p.outer_cone_max_rad);
}

TEST(Arbiter, NudgeOverridesTheSearchAndAutoResumesAfterRelease) {
  const ViewpointParams p = shipped();
  ViewpointArbiter a(p);
  a.update(input(false));
  ArbiterInput in = input(false);
  in.nudge_camera = Eigen::Vector3d(3.0, 0.0, 4.0);  // |g| = 5: scaled down to max_norm
  const ArbiterOutput& o = a.update(in);
  EXPECT_EQ(o.mode, ViewpointMode::kNudge);
  EXPECT_TRUE(o.weights_changed);
  EXPECT_NEAR(o.goal.nudge_camera.norm(), p.nudge_max_norm, 1e-12);
  EXPECT_NEAR(o.goal.nudge_camera.x() / o.goal.nudge_camera.z(), 0.75, 1e-12);
  EXPECT_NEAR(o.goal.goal_distance_m, 0.7, 1e-12);  // d follows the camera's distance while nudging
  EXPECT_FALSE(o.goal.camera_position_goal_active);
  const double r_o = o.goal.outer_cone_rad;
  a.update(in);
  EXPECT_NEAR(a.output().goal.outer_cone_rad, r_o + p.nudge_outer_cone_rate_rad_s * 0.008, 1e-12);  // slack
  // Released: still nudge for release_s, then auto again with g = 0.
  int steps = 0;
  while (a.update(input(false)).mode == ViewpointMode::kNudge) ASSERT_LT(++steps, 1000);
  EXPECT_NEAR(steps * 0.008, p.nudge_release_s, 0.009);
  EXPECT_EQ(a.output().mode, ViewpointMode::kAuto);
  EXPECT_TRUE(a.output().weights_changed);
  EXPECT_TRUE(a.output().goal.nudge_camera.isZero());
  EXPECT_EQ(a.output().weights, &a.params().weights[0]);
}

TEST(Arbiter, ExplorationMovesTheLookAtPointAndReturnsWithoutAJump) {
  const ViewpointParams p = shipped();
  ViewpointArbiter a(p);
  for (int i = 0; i < 10; ++i) a.update(input(true));
  Eigen::Vector3d last = a.output().visual_target_W;
  EXPECT_TRUE(last.isApprox(input(true).ee_visual_target_W));
  ArbiterInput in = input(true);
  in.exploration_requested = true;
  in.exploration_input_camera = Eigen::Vector3d(1, 0, 0);  // towards image right
  const double max_step = p.exploration_target_speed_m_s * 0.008 + 1e-12;
  for (int i = 0; i < 250; ++i) {  // 2 s at 0.4 m/s
    const ArbiterOutput& o = a.update(in);
    EXPECT_EQ(o.mode, ViewpointMode::kExploration);
    EXPECT_DOUBLE_EQ(o.goal.ee_blend, 0.0);
    EXPECT_LE((o.visual_target_W - last).norm(), max_step) << "update " << i;  // no jump on entry either
    last = o.visual_target_W;
  }
  const Eigen::Vector3d expected =
      in.ee_visual_target_W + in.camera_rotation_W.col(0) * (250 * 0.008 * p.exploration_target_speed_m_s);
  EXPECT_TRUE(last.isApprox(expected, 1e-12)) << last.transpose() << " vs " << expected.transpose();
  // The look-at point never leaves max_target_distance_m of the end effector.
  for (int i = 0; i < 2000; ++i) a.update(in);
  EXPECT_NEAR((a.output().visual_target_W - in.ee_visual_target_W).norm(),
              p.exploration_max_target_distance_m, 1e-9);
  // Exit: back to auto, t blends back to the end effector over exit_duration_s, smoothly.
  last = a.output().visual_target_W;
  const double span = (last - in.ee_visual_target_W).norm();
  double biggest_step = 0.0;
  int steps = 0;
  do {
    const ArbiterOutput& o = a.update(input(true));
    EXPECT_EQ(o.mode, ViewpointMode::kAuto);
    biggest_step = std::max(biggest_step, (o.visual_target_W - last).norm());
    last = o.visual_target_W;
    ASSERT_LT(++steps, 10000);
  } while (a.output().returning);
  EXPECT_NEAR(steps * 0.008, p.exploration_exit_duration_s, 0.009);
  EXPECT_TRUE(last.isApprox(input(true).ee_visual_target_W, 1e-12));
  EXPECT_DOUBLE_EQ(a.output().goal.ee_blend, 1.0);
  // Smoothstep: the largest per-update step is 1.5x the average one, and the first and last are tiny.
  EXPECT_LT(biggest_step, 1.5 * span / steps + 1e-9);
  EXPECT_GT(biggest_step, 1.4 * span / steps);
}

TEST(Arbiter, ViewpointSearchRequestsUsesReleasesAndGivesUpCandidates) {
  const ViewpointParams p = shipped();
  ViewpointArbiter a(p);
  EXPECT_TRUE(a.update(input(false)).request_candidate);  // hidden: ask at once
  ArbiterInput in = input(false);
  in.candidate.found = true;
  in.candidate.position_W = Eigen::Vector3d(0.2, -0.3, 0.7);
  in.candidate.waypoint_W = Eigen::Vector3d(0.3, -0.3, 0.8);  // the way there (CameraPathPlanner::carrot)
  in.candidate.path_length_m = 0.5;
  in.candidate.angle_from_approach_rad = 1.0;
  in.candidate.distance_m = 0.6;
  const ArbiterOutput& o = a.update(in);
  EXPECT_TRUE(o.goal.camera_position_goal_active);
  EXPECT_TRUE(o.goal.camera_position_goal_W.isApprox(in.candidate.waypoint_W));  // led along the path
  EXPECT_DOUBLE_EQ(o.goal.goal_distance_m, 0.6);
  EXPECT_GE(o.goal.outer_cone_rad, 1.0 + p.search_cone_margin_rad - 1e-12);  // the cones admit it
  EXPECT_LE(o.goal.inner_cone_rad, p.inner_cone_rad);
  EXPECT_FALSE(o.request_candidate);
  // The camera does not get closer: after stall_s the candidate is given up, avoided, and a new search asked.
  int steps = 0;
  while (a.output().goal.camera_position_goal_active) {
    a.update(input(false));
    ASSERT_LT(++steps, 10000);
  }
  EXPECT_NEAR(steps * 0.008, p.search_stall_s, 0.02);
  EXPECT_EQ(a.output().num_avoid, 1);
  EXPECT_TRUE(a.output().avoid_W[0].isApprox(in.candidate.position_W));
  EXPECT_TRUE(a.output().request_candidate);
  // A new candidate, then the end effector is visible: released after hold_visible_s, and the avoid list
  // clears.
  a.update(in);
  steps = 0;
  while (a.output().goal.camera_position_goal_active) {
    a.update(input(true));
    ASSERT_LT(++steps, 10000);
  }
  EXPECT_NEAR(steps * 0.008, p.search_hold_visible_s, 0.02);
  EXPECT_EQ(a.output().num_avoid, 0);
  EXPECT_DOUBLE_EQ(a.output().goal.inner_cone_rad, p.inner_cone_rad);
}

TEST(Arbiter, ModeWeightsReplaceTheParamsWeightsAndAreUndone) {
  const ViewpointParams p = shipped();
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene scene = Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"));
  DualArmSolver solver(pair, scene, SolverParams::loadFile(paramsPath("solver.yaml")));
  solver.applyWeightOverrides(p.weights[static_cast<int>(ViewpointMode::kExploration)]);
  EXPECT_DOUBLE_EQ(solver.objectiveWeight("look_at"), 2.0);
  EXPECT_DOUBLE_EQ(solver.objectiveWeight("cone_outer"), 0.0);
  EXPECT_DOUBLE_EQ(solver.objectiveWeight("ee_position"), 15.0);  // not named: the params' weight
  solver.applyWeightOverrides(p.weights[static_cast<int>(ViewpointMode::kAuto)]);
  EXPECT_DOUBLE_EQ(solver.objectiveWeight("look_at"), 10.0);
  EXPECT_DOUBLE_EQ(solver.objectiveWeight("cone_outer"), 2.0);
  EXPECT_DOUBLE_EQ(solver.objectiveWeight("camera_nudge"), 0.0);
  // A set without some of the named terms (the ADC baseline has no cones) takes the rest.
  DualArmSolver adc(pair, scene, SolverParams::loadFile(paramsPath("adc.yaml")));
  adc.applyWeightOverrides(p.weights[static_cast<int>(ViewpointMode::kExploration)]);
  EXPECT_DOUBLE_EQ(adc.objectiveWeight("look_at"), 2.0);
  EXPECT_DOUBLE_EQ(adc.objectiveWeight("keep_apart"), 2.0);
}

TEST(Arbiter, NonFiniteInputsAreIgnored) {
  ViewpointArbiter a(shipped());
  a.update(input(true));
  const ViewpointGoal before = a.output().goal;
  ArbiterInput in = input(true);
  in.nudge_camera = Eigen::Vector3d(NAN, 0, 0);
  a.update(in);
  EXPECT_STREQ(a.output().input_warning, "non-finite nudge ignored");
  EXPECT_EQ(a.output().mode, ViewpointMode::kAuto);
  in = input(true);
  in.camera_position_W.x() = INFINITY;
  a.update(in);
  EXPECT_STREQ(a.output().input_warning, "non-finite pose input: goal held");
  EXPECT_TRUE(a.output().goal.target_W.allFinite());
  EXPECT_GE(a.output().goal.outer_cone_rad, before.outer_cone_rad);
}

TEST(ViewpointParamsFile, BadValuesAreNamed) {
  auto load = [](const std::string& p) { ViewpointParams::loadFile(p); };
  const char* vp = "viewpoint.yaml";
  test::expectError(vp, "max_rad: 1.3", "max_rad: 4.0", load, {"outer_cone.max_rad"});
  test::expectError(vp, "default_m: 0.8", "default_m: 2.0", load, {"goal_distance.default_m"});
  test::expectError(vp, "  release_s: 0.1", "  release_s: 0.1\n  relase: 1", load, {"relase"});
  test::expectError(vp, "auto: {camera_nudge: 0.0}", "auto: {camera_nugde: 0.0}", load, {"camera_nugde"});
  test::expectError(vp, "radii_m: [0.45, 0.6, 0.8]", "radii_m: [0.45, 3.0]", load,
                    {"radius 3.000000 m is outside goal_distance"});
  test::expectError(vp, "  enabled: true", "  enabled: yes please", load, {"enabled"});
  test::expectError(vp, "      max: 32 ", "      max: 65 ", load, {"recovery.postures.max"});
  test::expectError(vp, "view_radii_m: [0.35, 0.45, 0.6, 0.8]", "view_radii_m: [0.35, -1]", load,
                    {"radius -1.000000 m is outside (0, 5]"});
  test::expectError(vp, "resolution_rad: 0.03", "resolution_rad: 0.5", load,
                    {"recovery.planner.resolution_rad"});
  test::expectError(vp, "    goals: 32", "    goals: 32\n    goal: 3", load, {"goal"});
  test::expectError(vp, "  recovery: {camera_posture: 20.0,", "  recovery: {camera_postur: 20.0,", load,
                    {"camera_postur"});
}

TEST(SimulatedArms, TrackWithinVelocityAndPositionLimits) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  SimulatedArms sim(pair);
  const Eigen::VectorXd start = pair.startConfiguration();
  EXPECT_TRUE(sim.state().isApprox(start));
  Eigen::VectorXd command = start;
  command[0] += 1.0;   // far: velocity-limited
  command[7] += 1e-4;  // near: reached in one step
  command[2] = 100.0;  // beyond the limit: clamped into it
  const double dt = 0.008;
  const int short_of = sim.step(command, dt);
  EXPECT_EQ(short_of, 2);
  const double v0 = pair.manipulator.model.joints()[0].max_velocity;
  EXPECT_NEAR(sim.state()[0] - start[0], v0 * dt, 1e-12);
  EXPECT_NEAR(sim.state()[7], command[7], 1e-15);
  for (int i = 0; i < 10000; ++i) sim.step(command, dt);
  EXPECT_DOUBLE_EQ(sim.state()[2], pair.manipulator.model.joints()[2].upper);
  EXPECT_NEAR(sim.state()[0], command[0], 1e-12);
  command[3] = NAN;  // a bad entry holds that joint
  const double held = sim.state()[3];
  sim.step(command, dt);
  EXPECT_DOUBLE_EQ(sim.state()[3], held);
  EXPECT_NEAR(sim.time_s(), 10002 * dt, 1e-9);
  Eigen::VectorXd bad = start;
  bad[1] = 10.0;
  EXPECT_THROW(sim.reset(bad), ConfigError);
  EXPECT_THROW(sim.reset(Eigen::VectorXd::Zero(3)), ConfigError);
}

TEST(SimulatedArms, ABadResetNamesTheArmTheJointAndTheValue) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  SimulatedArms sim(pair);
  const Eigen::VectorXd start = pair.startConfiguration();
  auto expectRefused = [&](int index, double value, const std::string& expected) {
    Eigen::VectorXd bad = start;
    bad[index] = value;
    try {
      sim.reset(bad);
      ADD_FAILURE() << "reset to " << value << " at " << index << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    EXPECT_TRUE(sim.state().isApprox(start)) << "a refused reset changed the state";
  };
  const int nm = pair.manipulatorDof();
  expectRefused(1, INFINITY, "manipulator: joint 1 'shoulder_lift_joint' = inf is not finite");
  expectRefused(
      1, 10.0,
      "manipulator: joint 1 'shoulder_lift_joint' = 10 is outside its limits [-6.283185, 6.283185] by "
      "3.7 rad");
  const JointInfo& camera_joint = pair.camera_arm.model.joints()[3];
  expectRefused(nm + 3, camera_joint.upper + 1.2e-7, "camera arm: joint 3 '" + camera_joint.name + "' = ");
  expectRefused(nm + 3, camera_joint.upper + 1.2e-7, " by 1.2e-07 rad");
  expectRefused(nm + 3, -INFINITY, "camera arm: joint 3 '" + camera_joint.name + "' = -inf is not finite");
}

}  // namespace
}  // namespace vpsc
