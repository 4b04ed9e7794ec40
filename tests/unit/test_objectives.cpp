// Every objective's gradient, the total objective's gradient and the manipulability constraint's gradient
// against central differences, for both robot pairs, at seeded random states.
#include <gtest/gtest.h>

#include <random>

#include "test_support.hpp"
#include "vpsc/groove.hpp"
#include "vpsc/solver.hpp"

namespace vpsc {
namespace {

using test::centralDifference;
using test::paramsPath;

TEST(Groove, DerivativeMatchesCentralDifferences) {
  const GrooveParams shapes[] = {
      {0, 2, 0.1, 10, 2}, {0, 2, 1.1, 0.4, 2}, {-3, 60, 1e14, 1e-5, 10}, {0.2, 4, 0.3, 2, 3}};
  for (const GrooveParams& p : shapes) {
    for (double x = -2.9; x < 1.5; x += 0.173) {
      double d = 0;
      groove(x, p, &d);
      constexpr double h = 1e-6;
      const double fd = (groove(x + h, p, nullptr) - groove(x - h, p, nullptr)) / (2 * h);
      EXPECT_NEAR(d, fd, 1e-5 * std::max(1.0, std::abs(fd))) << "x " << x << " d " << p.d << " g " << p.g;
    }
  }
  // Value -1 at the target for the default shape, and the general g f (x - t)^(g - 1) term for g != 2.
  EXPECT_DOUBLE_EQ(groove(0.0, GrooveParams{}, nullptr), -1.0);
  double d = 0;
  groove(2.0, GrooveParams{0, 2, 1e-3, 1.0, 3}, &d);
  EXPECT_NEAR(d, 3.0 * 4.0, 1e-12);
}

/// (pair file, viewpoint_moves_manipulator): both couplings of the viewpoint terms have their own gradients.
/// The file name is a std::string, not a const char*: ctest's names print the parameter, and a pointer
/// printed as its address gave the cases a new name on every build.
class ObjectiveGradients : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(ObjectiveGradients, EveryTermMatchesCentralDifferences) {
  const RobotPair pair = RobotPair::loadFile(paramsPath(std::get<0>(GetParam())));
  const Scene scene = Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"));
  SolverParams params = SolverParams::loadFile(paramsPath("solver.yaml"));
  // Wide margins so the collision term is active.
  params.terms.collision.margins = CollisionMargins{0.3, 0.1, 0.3};
  params.manipulability_min_manipulator = params.manipulability_min_camera_arm = 0.0;
  params.terms.viewpoint.moves_manipulator = std::get<1>(GetParam());
  // Both couplings of the collision term too.
  params.terms.collision.arm_collision_moves_manipulator = std::get<1>(GetParam());
  ObjectiveSettings keep_apart;  // the ADC baseline's term (params/adc.yaml), not in solver.yaml's set
  keep_apart.name = "keep_apart";
  keep_apart.weight = 2.0;
  params.objectives.push_back(keep_apart);
  ObjectiveSettings
      scene_occlusion;  // in solver.yaml only once it is part of the set; tested here either way
  scene_occlusion.name = "scene_occlusion";
  scene_occlusion.weight = 1.0;
  params.terms.occlusion.scene_margin_m =
      0.3;  // wide, so that the lines of sight of the random states pass near objects
  params.objectives.push_back(scene_occlusion);
  DualArmSolver solver(pair, scene, params);
  std::mt19937_64 rng(21);
  std::normal_distribution<double> noise(0.0, 0.15);

  // A non-trivial history: three solves towards a moving goal.
  const Eigen::VectorXd start = pair.startConfiguration();
  EeGoal ee;
  ViewpointGoal view;
  view.target_W = Eigen::Vector3d(0.6, -0.3, 0.2);
  view.ee_blend = 0.6;
  view.outer_cone_rad = 0.5;
  view.inner_cone_rad = 0.25;
  view.goal_distance_m = 0.7;
  view.nudge_camera = Eigen::Vector3d(0.3, -0.2, 0.5);
  view.camera_position_goal_active = true;
  view.camera_position_goal_W = Eigen::Vector3d(0.3, -0.5, 0.7);
  view.camera_posture_goal_active = true;
  view.camera_posture_goal = pair.camera_arm.start_configuration;
  view.camera_posture_goal[0] += 0.3;
  for (int i = 0; i < 3; ++i) {
    DualArmKinematics k(pair);
    k.update(start);
    ee.position_W = k.p_W_tip + Eigen::Vector3d(0.02 * i, -0.01, 0.015 * i);
    ee.orientation_W = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitX()) *
                                          Eigen::Quaterniond(k.R_W_tip));
    solver.solve(ee, view);
  }
  ASSERT_TRUE(solver.setGoals(ee, view));

  std::vector<int> nonzero(params.objectives.size(), 0);
  for (int trial = 0; trial < 25; ++trial) {
    Eigen::VectorXd theta = start;
    for (Eigen::Index i = 0; i < theta.size(); ++i) theta[i] += noise(rng);
    for (int i = 0; i < pair.manipulatorDof(); ++i) {
      const auto& j = pair.manipulator.model.joints()[i];
      theta[i] = std::min(j.upper, std::max(j.lower, theta[i]));
    }
    for (int i = 0; i < pair.cameraDof(); ++i) {
      const auto& j = pair.camera_arm.model.joints()[i];
      theta[pair.manipulatorDof() + i] =
          std::min(j.upper, std::max(j.lower, theta[pair.manipulatorDof() + i]));
    }
    DualArmKinematics k(pair);
    k.update(theta);
    // Penetrating states sit on kinks of the signed distance (medial axes); gradients are checked where the
    // distance is smooth, which is every state the solver is allowed to return.
    const bool penetrating = solver.collision().distances(k).minClearance() < 1e-3;
    for (size_t o = 0; o < params.objectives.size(); ++o) {
      const std::string& name = params.objectives[o].name;
      if (name == "collision" && penetrating) continue;
      Eigen::VectorXd grad;
      const double chi = solver.evaluateChi(static_cast<int>(o), theta, &grad);
      if (std::abs(chi) > 1e-9) ++nonzero[o];
      const Eigen::VectorXd fd = centralDifference(
          [&](const Eigen::VectorXd& t) { return solver.evaluateChi(static_cast<int>(o), t, nullptr); },
          theta);
      EXPECT_LT((grad - fd).norm(), 2e-6 * std::max(1.0, fd.norm())) << name << " trial " << trial << "\n"
                                                                     << grad.transpose() << "\n"
                                                                     << fd.transpose();
    }
    Eigen::VectorXd total_grad(theta.size());
    solver.evaluate(theta, &total_grad);
    const Eigen::VectorXd total_fd =
        centralDifference([&](const Eigen::VectorXd& t) { return solver.evaluate(t, nullptr); }, theta);
    if (!penetrating) {
      EXPECT_LT((total_grad - total_fd).norm(), 1e-5 * std::max(1.0, total_fd.norm()))
          << "total, trial " << trial;
    }
    for (int arm = 0; arm < 2; ++arm) {
      Eigen::VectorXd mg;
      solver.evaluateManipulability(arm, theta, &mg);
      const Eigen::VectorXd mfd = centralDifference(
          [&](const Eigen::VectorXd& t) { return solver.evaluateManipulability(arm, t, nullptr); }, theta);
      EXPECT_LT((mg - mfd).norm(), 1e-6 * std::max(1.0, mfd.norm())) << "manipulability arm " << arm;
    }
  }
  // Every term was exercised away from a trivial zero at least once (the collision term included).
  for (size_t o = 0; o < params.objectives.size(); ++o) EXPECT_GT(nonzero[o], 0) << params.objectives[o].name;
}

TEST(Objectives, LookAtTurnsACameraThatFacesAway) {
  // The paper's eq. (5) is flat in the camera's orientation while the target is behind the camera; vpsc's
  // extension there must be continuous, have the right gradient, and prefer facing the target.
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene scene = Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"));
  SolverParams params = SolverParams::loadFile(paramsPath("solver.yaml"));
  DualArmSolver solver(pair, scene, params);
  int look_at = -1;
  for (size_t o = 0; o < params.objectives.size(); ++o) {
    if (params.objectives[o].name == "look_at") look_at = static_cast<int>(o);
  }
  ASSERT_GE(look_at, 0);
  DualArmKinematics kin(pair);
  EeGoal ee;
  ViewpointGoal view;
  std::mt19937_64 rng(8);
  int behind = 0;
  for (int i = 0; i < 200 && behind < 5; ++i) {
    Eigen::VectorXd theta = pair.startConfiguration();
    theta.tail(pair.cameraDof()) = pair.camera_arm.model.sampleConfiguration(rng);
    kin.update(theta);
    const Eigen::Vector3d r = kin.p_W_visual_target - kin.p_W_camera;
    if (r.dot(kin.camera_forward_W) > -0.3 * r.norm()) continue;  // only clearly-behind targets
    ++behind;
    solver.reset(theta);
    ee.position_W = kin.p_W_tip;
    ee.orientation_W = Eigen::Quaterniond(kin.R_W_tip);
    ASSERT_TRUE(solver.setGoals(ee, view));
    Eigen::VectorXd grad;
    const double chi = solver.evaluateChi(look_at, theta, &grad);
    EXPECT_GT(chi, r.norm());  // more than the paper's flat |t - c|
    EXPECT_LE(chi, 2.0 * r.norm() + 1e-12);
    const Eigen::VectorXd fd = test::centralDifference(
        [&](const Eigen::VectorXd& x) { return solver.evaluateChi(look_at, x, nullptr); }, theta);
    EXPECT_LT((grad - fd).norm(), 1e-6 * std::max(1.0, fd.norm())) << "state " << i;
    EXPECT_GT(grad.tail(pair.cameraDof()).norm(), 1e-3);  // there is a way to turn
  }
  EXPECT_EQ(behind, 5);
}

INSTANTIATE_TEST_SUITE_P(BothPairsBothCouplings, ObjectiveGradients,
                         ::testing::Combine(::testing::Values(std::string("pairs/ur5_sawyer.yaml"),
                                                              std::string("pairs/jaco7_pair.yaml")),
                                            ::testing::Bool()));

/// The viewpoint terms' dependence on the manipulator joints is exactly what viewpoint_moves_manipulator
/// says.
TEST(Objectives, ViewpointTermsMoveTheManipulatorOnlyWhenCoupled) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene scene = Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"));
  for (bool coupled : {false, true}) {
    SolverParams params = SolverParams::loadFile(paramsPath("solver.yaml"));
    params.terms.viewpoint.moves_manipulator = coupled;
    DualArmSolver solver(pair, scene, params);
    ViewpointGoal view;
    view.outer_cone_rad = 0.3;  // make the cone term active
    Eigen::VectorXd theta = pair.startConfiguration();
    DualArmKinematics k(pair);
    k.update(theta);
    ASSERT_TRUE(solver.setGoals(EeGoal{k.p_W_tip, Eigen::Quaterniond(k.R_W_tip)}, view));
    theta[1] += 0.1;  // move the manipulator away from where the history has it
    theta[9] += 0.1;
    for (size_t o = 0; o < params.objectives.size(); ++o) {
      const std::string& name = params.objectives[o].name;
      if (name != "look_at" && name != "cone_outer" && name != "camera_distance" &&
          name != "manipulator_occlusion") {
        continue;
      }
      Eigen::VectorXd grad;
      solver.evaluateChi(static_cast<int>(o), theta, &grad);
      const double manipulator_part = grad.head(pair.manipulatorDof()).norm();
      if (coupled) {
        EXPECT_GT(manipulator_part, 1e-6) << name;
      } else {
        EXPECT_EQ(manipulator_part, 0.0) << name;
      }
      EXPECT_GT(grad.tail(pair.cameraDof()).norm(), 1e-6) << name;
    }
  }
}

/// With the feed-forward off, the smoothness terms are exactly the paper's finite differences.
TEST(Objectives, SmoothnessTermsAreThePapersWithoutFeedforward) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene scene = Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"));
  SolverParams params = SolverParams::loadFile(paramsPath("solver.yaml"));
  params.feedforward_max_speed_m_s = 0.0;
  DualArmSolver solver(pair, scene, params);
  DualArmKinematics k(pair);
  k.update(pair.startConfiguration());
  for (int i = 0; i < 3; ++i) {
    solver.solve(EeGoal{k.p_W_tip + Eigen::Vector3d(0.01 * (i + 1), 0, 0), Eigen::Quaterniond(k.R_W_tip)},
                 ViewpointGoal());
  }
  const SolveHistory& h = solver.history();
  Eigen::VectorXd theta = h.theta1;
  theta[0] += 0.01;
  theta[7] -= 0.02;
  const double expected[3] = {(theta - h.theta1).norm(), (theta - 2 * h.theta1 + h.theta2).norm(),
                              (theta - 3 * h.theta1 + 3 * h.theta2 - h.theta3).norm()};
  EXPECT_NEAR(solver.evaluateChi(2, theta, nullptr), expected[0], 1e-15);
  EXPECT_NEAR(solver.evaluateChi(3, theta, nullptr), expected[1], 1e-15);
  EXPECT_NEAR(solver.evaluateChi(4, theta, nullptr), expected[2], 1e-15);
}

TEST(Objectives, CentralDifferenceModeAgreesWithAnalytic) {
  const RobotPair pair = RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"));
  const Scene scene = Scene::loadFile(paramsPath("scenes/tabletop_occluder.yaml"));
  SolverParams params = SolverParams::loadFile(paramsPath("solver.yaml"));
  DualArmSolver analytic(pair, scene, params);
  params.gradient_mode = GradientMode::kCentralDifference;
  DualArmSolver numeric(pair, scene, params);
  Eigen::VectorXd theta = pair.startConfiguration();
  theta[1] += 0.05;
  theta[8] -= 0.05;
  Eigen::VectorXd g1(theta.size()), g2(theta.size());
  EXPECT_NEAR(analytic.evaluate(theta, &g1), numeric.evaluate(theta, &g2), 1e-12);
  EXPECT_LT((g1 - g2).norm(), 1e-5 * std::max(1.0, g1.norm()));
}

}  // namespace
}  // namespace vpsc
