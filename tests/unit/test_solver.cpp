// Solver behaviour and the safety of what it returns: joint limits, velocity clamp, invalid goals,
// collisions, singularities, continuous joints, tracking accuracy.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "test_support.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/solver.hpp"

namespace vpsc {
namespace {

using test::paramsPath;

struct World {
  explicit World(const char* pair_file = "pairs/ur5_sawyer.yaml",
                 SolverParams p = SolverParams::loadFile(paramsPath("solver.yaml")))
      : pair(RobotPair::loadFile(paramsPath(pair_file))),
        scene(Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"))),
        params(std::move(p)) {
    // Tests must not depend on the machine's speed: a loaded CI machine would otherwise cut solves short at
    // the 2 ms wall-clock budget and change the results. Evaluation counts still bound every solve.
    params.time_budget_ms = 10000.0;
  }
  RobotPair pair;
  Scene scene;
  SolverParams params;
};

EeGoal currentEe(const DualArmSolver& s) {
  DualArmKinematics k(s.pair());
  k.update(s.history().theta1);
  return EeGoal{k.p_W_tip, Eigen::Quaterniond(k.R_W_tip)};
}

double eeError(const DualArmSolver& s, const EeGoal& g) {
  DualArmKinematics k(s.pair());
  k.update(s.history().theta1);
  return (k.p_W_tip - g.position_W).norm();
}

/// Every accepted result is inside the joint limits, within the velocity clamp of the previous one, finite,
/// and collision-free.
void expectSafe(const DualArmSolver& s, const Eigen::VectorXd& previous, const SolveResult& r) {
  ASSERT_TRUE(r.theta.allFinite());
  int k = 0;
  for (const RobotModel* m : {&s.pair().manipulator.model, &s.pair().camera_arm.model}) {
    for (const JointInfo& j : m->joints()) {
      EXPECT_GE(r.theta[k], j.lower) << j.name;
      EXPECT_LE(r.theta[k], j.upper) << j.name;
      EXPECT_LE(std::abs(r.theta[k] - previous[k]), j.max_velocity * s.cycleTime() * (1 + 1e-12)) << j.name;
      ++k;
    }
  }
  if (r.status != SolveStatus::kInCollision) {
    EXPECT_GE(r.distances.minClearance(), s.params().collision_clearance_m)
        << solveStatusName(r.status) << ": " << s.collision().describe(s.kinematics(), r.distances);
  }
}

/// The commanded velocity changed by at most the acceleration bound -- except a hold whose braking step would
/// have collided, which stops at once (theta unchanged).
void expectAccelerationBound(const DualArmSolver& s, const Eigen::VectorXd& previous,
                             const Eigen::VectorXd& v_before, const SolveResult& r) {
  if (r.held() && r.theta == previous) return;
  const Eigen::VectorXd dv = s.commandedVelocity() - v_before;
  EXPECT_LE(dv.cwiseAbs().maxCoeff(), s.params().max_joint_acceleration_rad_s2 * s.cycleTime() * (1 + 1e-9))
      << solveStatusName(r.status);
}

/// One update towards `goal`, checked with expectSafe and expectAccelerationBound against the update before.
const SolveResult& solveSafely(DualArmSolver& s, const EeGoal& goal) {
  const Eigen::VectorXd previous = s.history().theta1;
  const Eigen::VectorXd v_before = s.commandedVelocity();
  const SolveResult& r = s.solve(goal, ViewpointGoal());
  expectSafe(s, previous, r);
  expectAccelerationBound(s, previous, v_before, r);
  return r;
}

TEST(Solver, TracksAReachableGoalToSubMillimetre) {
  for (const char* pair : {"pairs/ur5_sawyer.yaml", "pairs/jaco7_pair.yaml"}) {
    World setup(pair);
    DualArmSolver s(setup.pair, setup.scene, setup.params);
    EeGoal goal = currentEe(s);
    goal.position_W += Eigen::Vector3d(0.04, 0.03, -0.03);
    goal.orientation_W =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())) * goal.orientation_W;
    for (int i = 0; i < 300; ++i) s.solve(goal, ViewpointGoal());
    EXPECT_LT(eeError(s, goal), 1e-3) << pair;
  }
}

TEST(Solver, FeedforwardRemovesTheLagBehindAMovingGoal) {
  // A goal moving at 5 cm/s along x: with the paper's smoothness terms the arm trails it; with the
  // feed-forward it keeps up.
  double lag_mm[2];
  for (int with_ff = 0; with_ff < 2; ++with_ff) {
    World setup;
    setup.params.feedforward_max_speed_m_s = with_ff ? 0.5 : 0.0;
    DualArmSolver s(setup.pair, setup.scene, setup.params);
    EeGoal goal = currentEe(s);
    for (int i = 0; i < 250; ++i) {
      goal.position_W.x() += 0.05 * setup.params.dt();
      s.solve(goal, ViewpointGoal());
    }
    lag_mm[with_ff] = 1000 * eeError(s, goal);
  }
  std::printf("lag without feed-forward %.3f mm, with %.3f mm\n", lag_mm[0], lag_mm[1]);
  EXPECT_GT(lag_mm[0], 1.0);
  EXPECT_LT(lag_mm[1], 0.2);
  EXPECT_LT(lag_mm[1], 0.1 * lag_mm[0]);
}

TEST(Solver, RandomGoalsNeverBreakLimitsClampOrCollisions) {
  World setup;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const EeGoal home = currentEe(s);
  EeGoal goal = home;
  int held = 0;
  for (int i = 0; i < 600; ++i) {
    if (i % 60 == 0) {  // jump the goal, sometimes far out of reach or into the table and the occluder
      goal.position_W = home.position_W + Eigen::Vector3d(0.6 * u(rng), 0.6 * u(rng), 0.4 * u(rng));
      goal.orientation_W = test::randomRotation(rng);
    }
    const SolveResult& r = solveSafely(s, goal);
    if (r.held()) ++held;
  }
  EXPECT_LT(held, 600);
}

TEST(Solver, InvalidGoalsAreRejectedAndThePreviousSolutionHeld) {
  World setup;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  const EeGoal good = currentEe(s);
  s.solve(good, ViewpointGoal());
  // A hold brakes within the acceleration bound: bring the arms to rest first, so that a hold is no motion.
  for (int i = 0; i < 100 && !s.commandedVelocity().isZero(); ++i) s.brakeToHold("test");
  ASSERT_TRUE(s.commandedVelocity().isZero());
  struct Case {
    EeGoal ee;
    ViewpointGoal view;
    const char* expect;
  };
  std::vector<Case> cases;
  EeGoal nan_pos = good;
  nan_pos.position_W.x() = std::nan("");
  cases.push_back({nan_pos, ViewpointGoal(), "position is not finite"});
  EeGoal inf_q = good;
  inf_q.orientation_W.w() = INFINITY;
  cases.push_back({inf_q, ViewpointGoal(), "orientation is not finite"});
  EeGoal unnormalised = good;
  unnormalised.orientation_W.coeffs() *= 1.1;
  cases.push_back({unnormalised, ViewpointGoal(), "not normalised"});
  ViewpointGoal bad_cone;
  bad_cone.outer_cone_rad = 0.1;  // below the inner cone
  cases.push_back({good, bad_cone, "outer cone"});
  ViewpointGoal bad_distance;
  bad_distance.goal_distance_m = -1;
  cases.push_back({good, bad_distance, "distance"});
  ViewpointGoal nan_target;
  nan_target.target_W.y() = std::nan("");
  cases.push_back({good, nan_target, "visual target"});
  ViewpointGoal inf_posture;
  inf_posture.camera_posture_goal_active = true;
  inf_posture.camera_posture_goal = setup.pair.camera_arm.start_configuration;
  inf_posture.camera_posture_goal[4] = INFINITY;
  const std::string inf_posture_expected = "camera posture goal: camera arm joint 4 '" +
                                           setup.pair.camera_arm.model.joints()[4].name +
                                           "' = inf is not finite";
  cases.push_back({good, inf_posture, inf_posture_expected.c_str()});
  ViewpointGoal short_posture;
  short_posture.camera_posture_goal_active = true;
  short_posture.camera_posture_goal = Eigen::VectorXd::Zero(3);
  const std::string short_posture_expected =
      "camera posture goal has 3 joint values, the camera arm " + std::to_string(setup.pair.cameraDof());
  cases.push_back({good, short_posture, short_posture_expected.c_str()});
  for (const Case& c : cases) {
    const Eigen::VectorXd before = s.history().theta1;
    const SolveResult& r = s.solve(c.ee, c.view);
    EXPECT_EQ(r.status, SolveStatus::kInvalidGoal) << c.expect;
    EXPECT_NE(std::string(r.message).find(c.expect), std::string::npos) << r.message;
    EXPECT_EQ(r.theta, before);
    EXPECT_TRUE(r.held());
  }
  // A good goal afterwards is solved normally.
  EXPECT_FALSE(s.solve(good, ViewpointGoal()).held());
}

TEST(Solver, CommandsKeepTheAccelerationBoundAndHoldsBrakeWithinIt) {
  for (const char* pair : {"pairs/ur5_sawyer.yaml", "pairs/jaco7_pair.yaml"}) {
    World setup(pair);
    setup.params.max_joint_acceleration_rad_s2 = 10.0;
    DualArmSolver s(setup.pair, setup.scene, setup.params);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const EeGoal home = currentEe(s);
    EeGoal goal = home;
    double fastest = 0.0;
    for (int i = 0; i < 300; ++i) {
      if (i % 50 == 0)
        goal.position_W = home.position_W + Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng));
      solveSafely(s, goal);
      fastest = std::max(fastest, s.commandedVelocity().cwiseAbs().maxCoeff());
    }
    EXPECT_GT(fastest, 0.2) << pair << ": the goal jumps should have made the arms move";
    // Goals stop: the arms brake at the bound -- every joint's speed falls by exactly a dt per update until
    // it is zero -- and then stay.
    s.solve(goal, ViewpointGoal());
    const double dv = s.params().max_joint_acceleration_rad_s2 * s.cycleTime();
    int updates = 0;
    while (!s.commandedVelocity().isZero() && updates < 1000) {
      const Eigen::VectorXd before = s.commandedVelocity(), previous = s.history().theta1;
      const SolveResult& r = s.brakeToHold("test: inputs stale");
      ASSERT_EQ(r.status, SolveStatus::kInputsStale);
      expectSafe(s, previous, r);
      for (Eigen::Index j = 0; j < before.size(); ++j) {
        EXPECT_NEAR(std::abs(s.commandedVelocity()[j]), std::max(0.0, std::abs(before[j]) - dv), 1e-9);
      }
      ++updates;
    }
    EXPECT_LT(updates, 1000);
    const Eigen::VectorXd rest = s.history().theta1;
    s.brakeToHold("test: inputs stale");
    EXPECT_EQ(s.history().theta1, rest);
  }
}

TEST(Solver, JointsApproachTheirLimitsNoFasterThanTheyCanStop) {
  // The posture term pulls the camera arm's first joint right onto its upper limit, 1 rad away: with a low
  // acceleration bound the joint must start braking early enough to stop at the limit without a jolt.
  World setup;
  setup.params.max_joint_acceleration_rad_s2 = 2.0;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  const int nm = setup.pair.manipulatorDof(), nc = setup.pair.cameraDof();
  const JointInfo& joint = setup.pair.camera_arm.model.joints()[0];
  Eigen::VectorXd theta = setup.pair.startConfiguration();
  theta[nm] = joint.upper - 1.0;
  s.reset(theta);
  ViewpointGoal view;
  view.camera_posture_goal_active = true;
  view.camera_posture_goal = theta.tail(nc);
  view.camera_posture_goal[0] = joint.upper;
  const EeGoal ee = currentEe(s);
  double fastest = 0.0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::VectorXd v_before = s.commandedVelocity(), previous = s.history().theta1;
    const SolveResult& r = s.solve(ee, view);
    expectSafe(s, previous, r);
    expectAccelerationBound(s, previous, v_before, r);
    const double room = joint.upper - s.history().theta1[nm], v = s.commandedVelocity()[nm];
    fastest = std::max(fastest, v);
    if (v > 0) {
      ASSERT_LE(v * v / (2 * setup.params.max_joint_acceleration_rad_s2), room + 1e-9) << i;
    }
  }
  EXPECT_GT(fastest, 0.3);
  EXPECT_LT(joint.upper - s.history().theta1[nm], 0.2) << "the joint should have come close to its goal";
}

TEST(Solver, WouldBeCollisionsAreHeldNotCommanded) {
  // With the collision objective switched off nothing steers around the occluder: the safety check must stop
  // the arm at the surface instead of commanding a penetrating configuration.
  World setup;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  s.setObjectiveWeight("collision", 0.0);
  EeGoal goal = currentEe(s);
  goal.position_W = setup.scene.objects[1].X_W_shape.translation();  // the occluder's centre
  int collision_held = 0;
  for (int i = 0; i < 400; ++i) {
    const SolveResult& r = solveSafely(s, goal);
    if (r.status == SolveStatus::kCollisionHeld) ++collision_held;
  }
  EXPECT_GT(collision_held, 0);
}

TEST(Solver, StartingInCollisionOnlyEverReducesPenetration) {
  World setup;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  // Lower the UR5's shoulder until the arm is in the table.
  Eigen::VectorXd theta = setup.pair.startConfiguration();
  DualArmKinematics k(setup.pair);
  double penetration = 0.0;
  for (int i = 0; i < 300 && penetration < 0.08; ++i) {
    theta[1] += 0.01;
    k.update(theta);
    penetration = s.collision().distances(k).total_penetration_m;
  }
  ASSERT_GE(penetration, 0.08) << "no colliding configuration found";
  s.reset(theta);
  const EeGoal goal = currentEe(s);  // the operator keeps asking for the pose inside the table
  int in_collision = 0;
  for (int i = 0; i < 300; ++i) {
    const SolveResult& r = solveSafely(s, goal);
    if (r.status == SolveStatus::kInCollision) ++in_collision;
    EXPECT_LE(r.distances.total_penetration_m, penetration + 1e-9) << "update " << i;
    penetration = r.distances.total_penetration_m;
  }
  EXPECT_GT(in_collision, 0);
  EXPECT_LT(penetration, 1e-3);  // the collision term got it out, although the goal stays inside
}

TEST(Solver, AFrozenArmDoesNotMove) {
  World setup;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  s.setArmFrozen(kManipulator, true);
  EXPECT_TRUE(s.armFrozen(kManipulator));
  const Eigen::VectorXd start = setup.pair.startConfiguration();
  EeGoal moved = currentEe(s);
  moved.position_W += Eigen::Vector3d(0.05, 0.0, 0.0);  // it would follow this if it could
  ViewpointGoal view;
  view.target_W = Eigen::Vector3d(0.4, -0.2, 0.3);
  view.ee_blend = 0.0;  // look somewhere else, so the camera arm has work to do
  Eigen::VectorXd last = start;
  for (int i = 0; i < 50; ++i) last = s.solve(moved, view).theta;
  const int m = setup.pair.manipulatorDof();
  EXPECT_EQ((last.head(m) - start.head(m)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((last.tail(setup.pair.cameraDof()) - start.tail(setup.pair.cameraDof())).norm(), 1e-3);
  s.setArmFrozen(kManipulator, false);
  for (int i = 0; i < 50; ++i) last = s.solve(moved, view).theta;
  EXPECT_GT((last.head(m) - start.head(m)).norm(), 1e-3);
}

TEST(Solver, TheCycleTimeSetsTheVelocityClampOfEachSolve) {
  // The event-driven solver node sets the real time since its previous command: a short cycle may move
  // each joint only that much further, a long one more, and every result stays safe.
  World setup;
  setup.params.max_joint_acceleration_rad_s2 = 1e5;  // the velocity clamp alone (no ramp-up to it)
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  EXPECT_DOUBLE_EQ(s.cycleTime(), setup.params.dt());
  EeGoal far = currentEe(s);
  far.position_W += Eigen::Vector3d(0.0, 0.25, 0.1);  // out of reach within one cycle
  int at_clamp = 0;
  for (const double dt : {0.002, 0.0125, 0.004, 0.008}) {
    s.setCycleTime(dt);
    EXPECT_DOUBLE_EQ(s.cycleTime(), dt);
    for (int i = 0; i < 5; ++i) at_clamp += solveSafely(s, far).joints_at_velocity_clamp > 0;
  }
  EXPECT_GT(at_clamp, 10) << "the goal should pull some joint to its clamp in most updates";
  for (const double bad : {0.0, -0.01, 1.5, std::nan("")}) EXPECT_THROW(s.setCycleTime(bad), ConfigError);
  EXPECT_DOUBLE_EQ(s.cycleTime(), 0.008);
}

TEST(Solver, AnEvaluationLimitReproducesASolveCutByItsTimeBudget) {
  // Lockstep replay re-runs a solve that the wall-clock budget cut at n evaluations by capping it at n:
  // the same configuration, bit for bit, whatever the machine's speed.
  World setup;
  SolverParams rushed = setup.params;
  rushed.time_budget_ms = 1e-4;  // 0.1 us: cut after the first evaluation(s)
  DualArmSolver cut(setup.pair, setup.scene, rushed);
  DualArmSolver replay(setup.pair, setup.scene, setup.params);  // 10 s budget: never cut by time
  EeGoal far = currentEe(cut);
  far.position_W += Eigen::Vector3d(0.0, 0.1, 0.05);
  int cut_by_time = 0;
  for (int i = 0; i < 20; ++i) {
    const SolveResult& a = cut.solve(far, ViewpointGoal());
    replay.setEvaluationLimit(a.stopped_by_time ? a.evaluations : 0);
    const SolveResult& b = replay.solve(far, ViewpointGoal());
    cut_by_time += a.stopped_by_time;
    EXPECT_EQ(a.evaluations, b.evaluations) << "update " << i;
    EXPECT_EQ((a.theta - b.theta).cwiseAbs().maxCoeff(), 0.0) << "update " << i;
  }
  EXPECT_GT(cut_by_time, 10) << "the 0.1 us budget should cut most solves";
  // Without a limit the replaying solver uses more evaluations again.
  replay.setEvaluationLimit(0);
  EXPECT_GT(replay.solve(far, ViewpointGoal()).evaluations, 1);
}

TEST(Solver, StaysAboveTheManipulabilityFloor) {
  // The floor is an SLSQP constraint of each update; an arm at speed under the acceleration bound needs its
  // braking distance to stop, so the floor holds exactly only with a bound high enough to stop in one update
  // (with 20 rad/s^2 this out-of-reach goal takes the arm to 0.031 before it stops).
  World setup;
  setup.params.max_joint_acceleration_rad_s2 = 1e5;
  setup.params.manipulability_min_manipulator = 0.05;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  ASSERT_GT(s.solve(currentEe(s), ViewpointGoal()).manipulability[0], 0.05);
  EeGoal far = currentEe(s);
  far.position_W = Eigen::Vector3d(1.5, 0.2, 0.4);  // out of reach: the arm would stretch into a singularity
  double lowest = 1e9;
  for (int i = 0; i < 400; ++i) lowest = std::min(lowest, s.solve(far, ViewpointGoal()).manipulability[0]);
  EXPECT_GT(lowest, 0.05 - 1e-3);
  // Without the floor the same goal drives it lower.
  setup.params.manipulability_min_manipulator = 0.0;
  DualArmSolver free_solver(setup.pair, setup.scene, setup.params);
  double free_lowest = 1e9;
  for (int i = 0; i < 400; ++i)
    free_lowest = std::min(free_lowest, free_solver.solve(far, ViewpointGoal()).manipulability[0]);
  EXPECT_LT(free_lowest, 0.05);
}

TEST(Solver, AStartBelowTheManipulabilityFloorMayNotGetWorseButMoves) {
  // A random start of the Jaco camera arm 3 mm above the table at manipulability 0.0076 (floor 0.01): a
  // hard floor made SLSQP spend every update restoring it -- each time into the table, each result held, the
  // arm frozen for good. Now the floor for an update is min(floor, where the arm is).
  World setup("pairs/jaco7_pair.yaml");
  const Scene fridge = Scene::loadFile(paramsPath("scenes/refrigerator.yaml"));
  DualArmSolver s(setup.pair, fridge, setup.params);
  Eigen::VectorXd start(setup.pair.dof());
  start.head(setup.pair.manipulatorDof()) = fridge.manipulatorConfiguration(setup.pair);
  start.tail(setup.pair.cameraDof()) << -1.02028, 1.38286, -2.19203, 0.559664, -1.84854, 3.29985, 2.88248;
  s.reset(start);
  ViewpointGoal view;
  view.camera_posture_goal_active = true;  // somewhere else: the arm has to move
  view.camera_posture_goal = start.tail(setup.pair.cameraDof());
  view.camera_posture_goal[1] += 0.8;
  view.camera_posture_goal[3] += 0.8;
  const EeGoal ee = currentEe(s);
  double lowest = 1e9, first = -1.0;
  int held = 0;
  for (int i = 0; i < 250; ++i) {
    const SolveResult& r = s.solve(ee, view);
    if (first < 0.0) first = r.manipulability[1];
    lowest = std::min(lowest, r.manipulability[1]);
    held += r.status == SolveStatus::kCollisionHeld;
    ASSERT_FALSE(r.distances.inCollision(0.0));
  }
  EXPECT_LT(first, 0.01);
  EXPECT_GT(lowest, first - 1e-4);  // never worse than the start
  EXPECT_LT(held, 25);
  EXPECT_GT((s.history().theta1.tail(setup.pair.cameraDof()) - start.tail(setup.pair.cameraDof())).norm(),
            0.5);
}

TEST(Solver, ContinuousJointsAreNotWrapped) {
  World setup("pairs/jaco7_pair.yaml");
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  Eigen::VectorXd theta = setup.pair.startConfiguration();
  theta[0] += 4 * M_PI;  // joint 1 of the manipulator, continuous, unwrapped
  theta[6] -= 2 * M_PI;
  s.reset(theta);
  EeGoal goal = currentEe(s);
  goal.position_W += Eigen::Vector3d(0.02, 0.0, 0.02);
  for (int i = 0; i < 400; ++i) {
    solveSafely(s, goal);
  }
  // Still near the unwrapped values (no jump to the wrapped equivalent), and the goal is reached.
  EXPECT_NEAR(s.history().theta1[0], theta[0], 0.5);
  EXPECT_NEAR(s.history().theta1[6], theta[6], 0.5);
  EXPECT_LT(eeError(s, goal), 1e-3);
}

TEST(Solver, ResetAndWeightsValidateTheirInputs) {
  World setup;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  EXPECT_THROW(s.reset(Eigen::VectorXd::Zero(3)), ConfigError);
  Eigen::VectorXd bad = setup.pair.startConfiguration();
  bad[2] = 4.0;  // UR5 elbow beyond +-pi
  EXPECT_THROW(s.reset(bad), ConfigError);
  EXPECT_THROW(s.setObjectiveWeight("no_such_term", 1.0), ConfigError);
  EXPECT_THROW(s.setObjectiveWeight("look_at", -1.0), ConfigError);
  s.setObjectiveWeight("look_at", 0.0);
  const SolveResult& r = s.solve(currentEe(s), ViewpointGoal());
  for (const ObjectiveValue& v : r.objectives) {
    if (*v.name == "look_at") {
      EXPECT_EQ(v.weighted, 0.0);
    }
  }
}

TEST(Solver, AnObjectiveSetIsJustAListInTheParamsFile) {
  // Keep only the manipulator's pose and smoothness terms: a different objective set, no code change.
  std::ifstream in(paramsPath("solver.yaml"));
  std::stringstream text;
  std::string line;
  bool in_objectives = false;
  while (std::getline(in, line)) {
    if (line.rfind("objectives:", 0) == 0) in_objectives = true;
    const bool keep = !in_objectives || line.rfind("objectives:", 0) == 0 ||
                      line.find("ee_position:") != std::string::npos ||
                      line.find("ee_orientation:") != std::string::npos ||
                      line.find("joint_velocity:") != std::string::npos;
    if (keep) text << line << "\n";
  }
  const std::string path =
      ::testing::TempDir() + "vpsc_three_objectives_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text.str();
  World setup("pairs/ur5_sawyer.yaml", SolverParams::loadFile(path));
  std::remove(path.c_str());
  ASSERT_EQ(setup.params.objectives.size(), 3u);
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  EeGoal goal = currentEe(s);
  goal.position_W += Eigen::Vector3d(0.03, 0.0, 0.02);
  for (int i = 0; i < 200; ++i) s.solve(goal, ViewpointGoal());
  EXPECT_LT(eeError(s, goal), 1e-3);
  EXPECT_EQ(s.solve(goal, ViewpointGoal()).objectives.size(), 3u);
  EXPECT_THROW(s.setObjectiveWeight("look_at", 1.0), ConfigError);  // not in this set
}

TEST(Solver, ReportsEvaluationsTimeAndPerObjectiveValues) {
  World setup;
  DualArmSolver s(setup.pair, setup.scene, setup.params);
  const SolveResult& r = s.solve(currentEe(s), ViewpointGoal());
  EXPECT_GT(r.evaluations, 0);
  EXPECT_LE(r.evaluations, setup.params.max_evaluations);
  EXPECT_GT(r.solve_time_us, 0.0);
  ASSERT_EQ(r.objectives.size(), setup.params.objectives.size());
  double total = 0;
  for (const ObjectiveValue& v : r.objectives) total += v.weighted;
  EXPECT_NEAR(total, r.objective, 1e-9);
}

}  // namespace
}  // namespace vpsc
