// View recovery: the posture library (IK to free views, validity of every posture), the camera-arm planner
// (paths are collision-free when checked far more densely than the planner checks them), the joint history,
// and the arbiter following a recovery path.
#include <gtest/gtest.h>

#include <random>

#include "arbiter_input.hpp"
#include "test_support.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/recovery.hpp"
#include "vpsc/viewpoint_arbiter.hpp"

namespace vpsc {
namespace {

using test::paramsPath;

/// UR5 + Sawyer with the UR5 reaching into the refrigerator: the hardest shipped scene to find a view in.
struct FridgeFixture {
  FridgeFixture()
      : pair(RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"))),
        scene(Scene::loadFile(paramsPath("scenes/refrigerator.yaml"))),
        kin(pair),
        collision(kin, scene),
        checker(kin, scene),
        params(ViewpointParams::loadFile(paramsPath("viewpoint.yaml"))),
        theta(pair.dof()) {
    theta.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
    theta.tail(pair.cameraDof()) = pair.startConfiguration().tail(pair.cameraDof());
  }
  Eigen::VectorXd manipulator() const { return theta.head(pair.manipulatorDof()); }
  /// A camera-arm configuration with at least `clearance` from everything, like the evaluation's starts.
  Eigen::VectorXd randomFreeState(std::mt19937_64& rng, double clearance = 0.0) {
    Eigen::VectorXd t = theta;
    do {
      t.tail(pair.cameraDof()) = pair.camera_arm.model.sampleConfiguration(rng);
      kin.update(t);
    } while (collision.distances(kin).inCollision(clearance));
    return t;
  }
  RobotPair pair;
  Scene scene;
  DualArmKinematics kin;
  CollisionModel collision;
  VisibilityChecker checker;
  ViewpointParams params;
  Eigen::VectorXd theta;
};

TEST(PostureLibrary, EveryPostureSeesTheToolUprightAndCollisionFree) {
  FridgeFixture f;
  PostureLibrary library(f.pair, f.params.recovery.postures);
  std::mt19937_64 rng(3);
  library.build(f.manipulator(), f.collision, f.checker, rng);
  ASSERT_GE(library.size(), 5);
  Eigen::VectorXd t = f.theta;
  for (int i = 0; i < library.size(); ++i) {
    t.tail(f.pair.cameraDof()) = library.posture(i);
    f.pair.camera_arm.model.checkConfiguration(library.posture(i), "posture");  // within the limits
    f.kin.update(t);
    EXPECT_TRUE(f.checker.check(f.kin).visible) << i;
    EXPECT_LE(std::abs(f.kin.camera_side_W.z()), f.params.recovery.postures.max_upright_error + 1e-12) << i;
    EXPECT_FALSE(f.collision.distances(f.kin).inCollision(0.0)) << i;
    const CameraArmClearances c = cameraArmClearances(f.collision, f.kin, 1.0);
    EXPECT_GE(c.others_m, f.params.recovery.postures.clearance_m) << i;
    EXPECT_GE(c.self_m, f.params.recovery.postures.self_clearance_m) << i;
    for (int j = 0; j < i; ++j)
      EXPECT_GE((library.posture(i) - library.posture(j)).norm(),
                f.params.recovery.postures.min_separation_rad);
  }
}

TEST(CameraArmClearances, CountOnlyPairsWithTheCameraArm) {
  // In the light-bulb task the UR5's wrist is within 3 cm of its own flange: that pair does not limit the
  // camera arm's clearance, which is the smallest over pairs with a camera-arm capsule.
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene scene = Scene::loadFile(paramsPath("scenes/light_bulb.yaml"));
  DualArmKinematics kin(pair);
  const CollisionModel collision(kin, scene);
  Eigen::VectorXd theta = pair.startConfiguration();
  theta.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
  std::mt19937_64 rng(12);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    theta.tail(pair.cameraDof()) = pair.camera_arm.model.sampleConfiguration(rng);
    kin.update(theta);
    const CameraArmClearances c = cameraArmClearances(collision, kin, 1.0);
    const double got = std::min(c.others_m, c.self_m);
    EXPECT_LE(got, 1.0);
    EXPECT_GE(got, collision.distances(kin).minClearance() - 1e-12);  // never below the overall minimum
    // The scene and arm-arm minima of the full report are reached by camera-arm pairs whenever they are
    // not the manipulator's: the camera clearance never misses a camera pair.
    const DistanceReport d = collision.distances(kin);
    if (d.arm_scene_capsule >= 0 && kin.capsules[size_t(d.arm_scene_capsule)].arm == kCameraArm &&
        d.min_arm_scene_m < 1.0) {
      EXPECT_LE(c.others_m, d.min_arm_scene_m + 1e-12);
    }
    if (collision.distances(kin).minClearance() < 0.03 && got > 0.03) ++checked;
  }
  EXPECT_GT(checked, 0);  // some samples are limited only by the manipulator's own pair
}

TEST(PostureLibrary, InverseKinematicsFindsViewsRandomSamplingMisses) {
  // In the refrigerator a few per cent of directions see the tool; random joint samples almost never do.
  FridgeFixture f;
  PostureLibraryParams random_only = f.params.recovery.postures;
  random_only.view_directions = 0;
  PostureLibrary sampled(f.pair, random_only), with_ik(f.pair, f.params.recovery.postures);
  std::mt19937_64 rng_a(4), rng_b(4);
  sampled.build(f.manipulator(), f.collision, f.checker, rng_a);
  with_ik.build(f.manipulator(), f.collision, f.checker, rng_b);
  EXPECT_EQ(sampled.fromInverseKinematics(), 0);
  EXPECT_GT(with_ik.fromInverseKinematics(), 0);
  EXPECT_GT(with_ik.size(), sampled.size() + 3);
}

TEST(PostureLibrary, PosturesAddedFromTheArmAreDroppedForANewEpisode) {
  FridgeFixture f;
  PostureLibrary library(f.pair, f.params.recovery.postures);
  std::mt19937_64 rng(5);
  library.build(f.manipulator(), f.collision, f.checker, rng);
  const int built = library.size();
  int added = 0;
  for (int attempt = 0; attempt < 10 && added == 0; ++attempt)
    added = library.addFrom(f.randomFreeState(rng, 0.02), 2, 40, f.collision, f.checker);
  ASSERT_GT(added, 0);
  EXPECT_LE(added, 2);
  EXPECT_EQ(library.size(), built + added);
  library.dropAdded();
  EXPECT_EQ(library.size(), built);
}

/// Every configuration along the path, at 2 mm-equivalent joint steps (a tenth of the planner's own
/// resolution), is collision-free.
void expectPathCollisionFree(FridgeFixture& f, const std::vector<CameraPosture>& path) {
  Eigen::VectorXd t = f.theta;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const double span = (path[k + 1] - path[k]).cwiseAbs().maxCoeff();
    const int steps = std::max(1, static_cast<int>(std::ceil(span / 0.003)));
    for (int s = 0; s <= steps; ++s) {
      t.tail(f.pair.cameraDof()) = path[k] + (path[k + 1] - path[k]) * (double(s) / steps);
      f.kin.update(t);
      const DistanceReport d = f.collision.distances(f.kin);
      ASSERT_FALSE(d.inCollision(0.0))
          << "segment " << k << " step " << s << ": " << f.collision.describe(f.kin, d);
    }
  }
}

TEST(CameraArmPlanner, PathsFromRandomStartsReachAPostureWithoutCollision) {
  FridgeFixture f;
  ViewRecovery recovery(f.pair, f.collision, f.checker, f.params.recovery);
  std::mt19937_64 rng(6);
  recovery.build(f.manipulator(), rng);
  int planned = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::VectorXd start = f.randomFreeState(rng);
    RecoveryPlan plan;
    recovery.resetEpisode();
    if (!recovery.plan(start, 0, rng, &plan)) continue;
    ++planned;
    ASSERT_GE(plan.path.size(), 2u);
    EXPECT_TRUE(plan.path.front().isApprox(start.tail(f.pair.cameraDof())));
    ASSERT_GE(plan.posture_index, 0);
    EXPECT_TRUE(plan.path.back().isApprox(recovery.library().posture(plan.posture_index)));
    expectPathCollisionFree(f, plan.path);
  }
  EXPECT_GE(planned, 4);
}

TEST(CameraArmPlanner, DeterministicForASeedAndRefusesImpossibleRequests) {
  FridgeFixture f;
  ViewRecovery recovery(f.pair, f.collision, f.checker, f.params.recovery);
  std::mt19937_64 rng(7);
  recovery.build(f.manipulator(), rng);
  const Eigen::VectorXd start = f.randomFreeState(rng);
  RecoveryPlan a, b;
  std::mt19937_64 ra(11), rb(11);
  recovery.resetEpisode();
  const bool fa = recovery.plan(start, 0, ra, &a);
  recovery.resetEpisode();
  const bool fb = recovery.plan(start, 0, rb, &b);
  ASSERT_EQ(fa, fb);
  ASSERT_EQ(a.path.size(), b.path.size());
  for (size_t k = 0; k < a.path.size(); ++k) EXPECT_EQ(a.path[k], b.path[k]);

  // Every posture given up: nothing to plan to.
  RecoveryPlan none;
  recovery.resetEpisode();
  ViewRecoveryParams no_local = f.params.recovery;
  no_local.local_postures = 0;
  ViewRecovery library_only(f.pair, f.collision, f.checker, no_local);
  library_only.build(f.manipulator(), rng);
  EXPECT_FALSE(library_only.plan(start, ~0ull, rng, &none));
  EXPECT_EQ(none.posture_index, -1);
  EXPECT_TRUE(none.path.empty());

  // A start in collision: no plan (the planner never leads out of a collision it cannot verify).
  CameraArmPlanner planner(f.pair, f.collision, f.params.recovery.planner);
  Eigen::VectorXd in_collision = f.theta;
  do {
    in_collision.tail(f.pair.cameraDof()) = f.pair.camera_arm.model.sampleConfiguration(rng);
    f.kin.update(in_collision);
  } while (!f.collision.distances(f.kin).inCollision(-0.02));
  std::vector<CameraPosture> goals{library_only.library().posture(0)}, path;
  int reached = -1;
  EXPECT_FALSE(
      planner.plan(f.manipulator(), in_collision.tail(f.pair.cameraDof()), goals, rng, &path, &reached));
  EXPECT_TRUE(path.empty());
}

TEST(ViewRecovery, MorePlanAttemptsNeverGiveASlowerPath) {
  FridgeFixture f;
  ViewRecoveryParams one = f.params.recovery, several = f.params.recovery;
  one.attempts = 1;
  several.attempts = 5;
  ViewRecovery a(f.pair, f.collision, f.checker, one), b(f.pair, f.collision, f.checker, several);
  std::mt19937_64 build_a(13), build_b(13), rng(14);
  a.build(f.manipulator(), build_a);
  b.build(f.manipulator(), build_b);
  int compared = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::VectorXd start = f.randomFreeState(rng);
    RecoveryPlan pa, pb;
    std::mt19937_64 ra(100 + trial), rb(100 + trial);  // the first attempt of both is the same plan
    a.resetEpisode();
    b.resetEpisode();
    const bool fa = a.plan(start, 0, ra, &pa), fb = b.plan(start, 0, rb, &pb);
    ASSERT_EQ(fa, fb);
    if (!fa) continue;
    ++compared;
    EXPECT_LE(pathDuration(f.pair.camera_arm.model, pb.path),
              pathDuration(f.pair.camera_arm.model, pa.path) + 1e-12);
  }
  EXPECT_GE(compared, 4);
}

TEST(PathDuration, EachSegmentTakesItsSlowestJoint) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/jaco7_pair.yaml"));
  const RobotModel& jaco = pair.camera_arm.model;  // joints 0-3 at 0.628 rad/s, 4-6 at 0.838 rad/s
  std::vector<CameraPosture> path(3, CameraPosture::Zero(7));
  path[1][0] = 0.6283185307179586;  // 1 s for joint 0
  path[1][5] = 0.4188790204786391;  // 0.5 s for joint 5, in parallel
  path[2] = path[1];
  path[2][6] = 1.6755160819145563;  // then 2 s for joint 6
  EXPECT_NEAR(pathDuration(jaco, path), 3.0, 1e-9);
  EXPECT_EQ(pathDuration(jaco, {path[0]}), 0.0);
}

TEST(CameraArmPlanner, TheArmsHistoryJoinsTheStartTree) {
  // A random walk of small, checked steps; the plan back to its beginning, with no room for sampling (one
  // iteration), goes along the history or straight, and is collision-free either way.
  FridgeFixture f;
  CameraArmPlannerParams p = f.params.recovery.planner;
  p.max_iterations = 1;
  CameraArmPlanner planner(f.pair, f.collision, p);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> step(0.0, 0.08);
  std::vector<CameraPosture> walk;
  for (int start = 0; start < 20 && walk.size() < 60; ++start) {  // (a start may be near a singularity)
    walk.assign(1, f.randomFreeState(rng, 0.03).tail(f.pair.cameraDof()));
    for (int tries = 0; walk.size() < 60 && tries < 2000; ++tries) {
      CameraPosture next = walk.back();
      for (int j = 0; j < next.size(); ++j) next[j] += step(rng);
      if (planner.edgeClear(f.manipulator(), walk.back(), next, 0.03, 0.005)) walk.push_back(next);
    }
  }
  ASSERT_EQ(walk.size(), 60u);
  const std::vector<CameraPosture> goals{walk.front()};
  const std::vector<CameraPosture> history(walk.begin(), walk.end() - 1);
  std::vector<CameraPosture> path;
  int reached = -1;
  ASSERT_TRUE(planner.plan(f.manipulator(), walk.back(), goals, rng, &path, &reached, &history));
  EXPECT_EQ(planner.lastIterations(), 0);  // a direct edge, from the arm or from the history's oldest
  EXPECT_EQ(reached, 0);
  EXPECT_TRUE(path.front().isApprox(walk.back()));
  EXPECT_TRUE(path.back().isApprox(walk.front()));
  expectPathCollisionFree(f, path);
  // A history that does not fit the arm is not used.
  const std::vector<CameraPosture> wrong{CameraPosture::Zero(3)};
  EXPECT_TRUE(planner.plan(f.manipulator(), walk.back(), goals, rng, &path, &reached, &wrong) ||
              path.empty());
}

TEST(NearestEquivalent, MovesOnlyContinuousJointsByWholeTurns) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/jaco7_pair.yaml"));
  const RobotModel& jaco = pair.camera_arm.model;  // joints 0, 2, 4, 6 continuous; 1, 3, 5 limited
  CameraPosture q(7), near(7);
  q << 3.0, 2.0, -3.0, 2.0, 0.1, 2.0, 6.0;
  near << -3.0, 4.0, 3.0, 4.0, 6.5, 4.0, 0.0;
  const CameraPosture e = nearestEquivalent(jaco, q, near);
  EXPECT_NEAR(e[0], 3.0 - 2.0 * M_PI, 1e-12);  // 0.28 rad from -3 instead of 6
  EXPECT_NEAR(e[2], -3.0 + 2.0 * M_PI, 1e-12);
  EXPECT_NEAR(e[4], 0.1 + 2.0 * M_PI, 1e-12);
  EXPECT_NEAR(e[6], 6.0 - 2.0 * M_PI, 1e-12);
  for (int j : {1, 3, 5}) EXPECT_EQ(e[j], q[j]);  // limited joints are what they are
  for (int j = 0; j < 7; ++j) EXPECT_LE(std::abs(e[j] - near[j]), std::max(M_PI, std::abs(q[j] - near[j])));
}

TEST(JointHistory, KeepsAPoseEverySpacingAndThinsOutWhenFull) {
  JointHistory h(0.1, 8);
  CameraPosture q = CameraPosture::Zero(3);
  h.record(q);
  q[0] = 0.05;
  h.record(q);  // too close to the last kept one
  EXPECT_EQ(h.poses().size(), 1u);
  for (int i = 1; i <= 20; ++i) {
    q[0] = 0.1 * i;
    h.record(q);
  }
  EXPECT_LE(h.poses().size(), 8u);
  EXPECT_DOUBLE_EQ(h.poses().front()[0], 0.0);  // the oldest survives thinning
  for (size_t k = 1; k < h.poses().size(); ++k) EXPECT_GT(h.poses()[k][0], h.poses()[k - 1][0]);
  q[0] = NAN;
  const size_t n = h.poses().size();
  h.record(q);  // ignored
  EXPECT_EQ(h.poses().size(), n);
  h.reset();
  EXPECT_TRUE(h.poses().empty());
}

ArbiterInput hiddenInput(const CameraPosture& joints) {
  ArbiterInput in = test::arbiterInput(false);
  in.camera_joints = joints;
  return in;
}

TEST(Arbiter, RecoveryFollowsThePathWithItsOwnWeightsAndReplansWhenStuck) {
  ViewpointParams p = ViewpointParams::loadFile(paramsPath("viewpoint.yaml"));
  p.search_enabled = true;
  p.recovery_after_stalls = 0;  // only the hidden-time trigger
  ViewpointArbiter a(p);
  const CameraPosture q0 = CameraPosture::Zero(2);
  // Hidden, and every candidate request unanswered: the recovery is requested after after_hidden_s.
  int steps = 0;
  while (!a.update(hiddenInput(q0)).request_recovery) ASSERT_LT(++steps, 100000);
  EXPECT_NEAR((steps + 1) * 0.008, p.recovery_after_hidden_s, 0.02);
  EXPECT_FALSE(a.output().recovering);

  // An L-shaped path: 1 rad along joint 0, then 1 rad along joint 1.
  RecoveryPlan plan;
  plan.posture_index = 3;
  plan.path = {CameraPosture::Zero(2), CameraPosture::Zero(2), CameraPosture::Zero(2)};
  plan.path[1] << 1.0, 0.0;
  plan.path[2] << 1.0, 1.0;
  ArbiterInput in = hiddenInput(q0);
  in.recovery = &plan;
  const ArbiterOutput& o = a.update(in);
  EXPECT_TRUE(o.recovering);
  EXPECT_TRUE(o.weights_changed);
  EXPECT_EQ(o.weights, &a.params().recovery_weights);
  EXPECT_TRUE(o.goal.camera_posture_goal_active);
  EXPECT_NEAR(o.goal.camera_posture_goal[0], p.recovery_carrot_rad, 1e-12);  // carrot_rad along the path
  EXPECT_NEAR(o.goal.camera_posture_goal[1], 0.0, 1e-12);
  EXPECT_FALSE(o.request_candidate);  // the Cartesian search waits while the recovery runs
  // Near the corner the carrot turns it (and progress only moves forward).
  CameraPosture q(2);
  q << 0.9, 0.0;
  a.update(hiddenInput(q));
  EXPECT_FALSE(a.output().weights_changed);
  EXPECT_NEAR(a.output().goal.camera_posture_goal[0], 1.0, 1e-12);
  EXPECT_NEAR(a.output().goal.camera_posture_goal[1], p.recovery_carrot_rad - 0.1, 1e-12);
  q << 0.2, 0.0;  // pushed back: the carrot does not go back with it
  a.update(hiddenInput(q));
  EXPECT_NEAR(a.output().goal.camera_posture_goal[1], p.recovery_carrot_rad - 0.1, 1e-12);
  // Stuck there: after stall_s the posture is given up and a new plan requested.
  steps = 0;
  while (!a.update(hiddenInput(q)).request_recovery) ASSERT_LT(++steps, 100000);
  EXPECT_NEAR(steps * 0.008, p.search_stall_s, 0.02);
  EXPECT_EQ(a.output().avoided_postures, 1ull << 3);
  EXPECT_FALSE(a.output().goal.camera_posture_goal_active);
  EXPECT_FALSE(a.output().recovering);

  // A new plan; the end of the path is reached and the tool seen: released after hold_visible_s, and the
  // auto weights are back.
  plan.posture_index = 5;
  in = hiddenInput(q);
  in.recovery = &plan;
  a.update(in);
  EXPECT_TRUE(a.output().recovering);
  q << 1.0, 1.0;
  a.update(hiddenInput(q));
  EXPECT_TRUE(a.output().goal.camera_posture_goal == plan.path.back());
  steps = 0;
  ArbiterInput seen = hiddenInput(q);
  seen.ee_visible = true;
  while (a.update(seen).recovering) ASSERT_LT(++steps, 100000);
  EXPECT_NEAR(steps * 0.008, p.search_hold_visible_s, 0.02);
  EXPECT_TRUE(a.output().weights_changed);
  EXPECT_EQ(a.output().weights, &a.params().weights[static_cast<int>(ViewpointMode::kAuto)]);
  EXPECT_EQ(a.output().avoided_postures, 0ull);  // a new situation: what failed is forgotten
}

TEST(Arbiter, MalformedRecoveryPlansAreIgnored) {
  ViewpointArbiter a(ViewpointParams::loadFile(paramsPath("viewpoint.yaml")));
  const CameraPosture q0 = CameraPosture::Zero(2);
  RecoveryPlan plan;
  plan.posture_index = 0;
  plan.path = {CameraPosture::Zero(2), CameraPosture::Constant(2, NAN)};
  ArbiterInput in = hiddenInput(q0);
  in.recovery = &plan;
  a.update(in);
  EXPECT_FALSE(a.output().recovering);
  EXPECT_STREQ(a.output().input_warning, "non-finite recovery plan ignored");
  plan.path = {CameraPosture::Zero(3)};  // another arm's size
  a.update(in);
  EXPECT_FALSE(a.output().recovering);
  plan.path.clear();
  a.update(in);
  EXPECT_FALSE(a.output().recovering);
}

}  // namespace
}  // namespace vpsc
