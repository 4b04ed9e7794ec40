// The input mapper's core: clutch-engaged relative motion in the camera view's frame, scaling, rotation,
// lost tracking and glitches (hold, re-clutch), the camera nudge and exploration steering.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "vpsc/errors.hpp"
#include "vpsc/input_mapping.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {
namespace {

EeGoal startGoal() {
  EeGoal g;
  g.position_W = Eigen::Vector3d(0.4, -0.3, 0.3);
  g.orientation_W = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  return g;
}

/// A camera at an arbitrary orientation (seeded), optical frame in the world.
Eigen::Matrix3d someCamera(unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

struct Operator {
  MapperInput in;
  double t = 0.0;
  Operator() {
    for (ControllerSample& c : in.controllers) {
      c.tracking_valid = true;
      c.position_T = Eigen::Vector3d(0.2, 1.0, -0.3);
    }
  }
  const MapperOutput& step(InputMapper& m, double dt = 0.01) {
    t += dt;
    in.time_s = t;
    return m.update(in);
  }
};

TEST(InputMapping, NothingMovesUntilTheClutchIsPressed) {
  InputMapper m({});
  m.reset(startGoal());
  Operator op;
  op.step(m);
  op.in.controllers[0].position_T += Eigen::Vector3d(0.1, 0.0, 0.0);
  const MapperOutput& out = op.step(m);
  EXPECT_FALSE(out.engaged);
  EXPECT_LT((out.goal.position_W - startGoal().position_W).norm(), 1e-12);
}

TEST(InputMapping, HandMotionMovesTheGoalInTheCameraViewsFrame) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    InputMappingParams p;
    p.translation_scale = 0.5;
    InputMapper m(p);
    m.reset(startGoal());
    Operator op;
    op.in.R_W_camera = someCamera(seed);
    op.step(m);
    op.in.controllers[0].buttons = kButtonClutch;
    op.step(m);  // engages: no motion yet
    // Right, up, towards the operator: 4 cm each, in 10 steps.
    for (int i = 0; i < 10; ++i) {
      op.in.controllers[0].position_T += Eigen::Vector3d(0.004, 0.004, 0.004);
      op.step(m);
    }
    const Eigen::Vector3d moved = m.output().goal.position_W - startGoal().position_W;
    const Eigen::Matrix3d& R = op.in.R_W_camera;
    // On the screen: right = optical x, up = -optical y, towards the operator = -optical z (out of the
    // screen).
    const Eigen::Vector3d expected = 0.5 * 0.04 * (R.col(0) - R.col(1) - R.col(2));
    EXPECT_LT((moved - expected).norm(), 1e-9) << "seed " << seed;
    EXPECT_TRUE(m.output().engaged);
  }
}

TEST(InputMapping, RotationIsMappedThroughTheSameFrameAndScaled) {
  InputMappingParams p;
  p.rotation_scale = 0.5;
  InputMapper m(p);
  m.reset(startGoal());
  Operator op;
  op.in.R_W_camera = someCamera(9);
  op.in.controllers[0].buttons = kButtonClutch;
  op.step(m);
  // Turn the hand 0.4 rad about its tracking-frame up axis (y).
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  op.in.controllers[0].orientation_T = turn;
  op.step(m);
  const Eigen::Quaterniond delta = m.output().goal.orientation_W * startGoal().orientation_W.inverse();
  const Eigen::AngleAxisd aa(delta);
  EXPECT_NEAR(aa.angle(), 0.2, 1e-9);
  // Screen up is -optical y in the world.
  const Eigen::Vector3d up_W = -op.in.R_W_camera.col(1);
  EXPECT_GT(std::abs(aa.axis().dot(up_W)), 1.0 - 1e-9);
  EXPECT_NEAR(m.output().goal.orientation_W.norm(), 1.0, 1e-12);
}

TEST(InputMapping, ReleasingFreezesTheGoalAndReclutchingContinuesWithoutAJump) {
  InputMapper m({});
  m.reset(startGoal());
  Operator op;
  op.in.controllers[0].buttons = kButtonClutch;
  op.step(m);
  op.in.controllers[0].position_T.x() += 0.03;
  op.step(m);
  const Eigen::Vector3d after_first = m.output().goal.position_W;
  op.in.controllers[0].buttons = 0;
  op.step(m);
  for (int i = 0; i < 10; ++i) {  // reposition the hand while released
    op.in.controllers[0].position_T.x() -= 0.03;
    op.step(m);
  }
  EXPECT_LT((m.output().goal.position_W - after_first).norm(), 1e-12);
  op.in.controllers[0].buttons = kButtonClutch;
  op.step(m);
  EXPECT_LT((m.output().goal.position_W - after_first).norm(), 1e-12) << "engaging must not jump";
  op.in.controllers[0].position_T.x() += 0.02;
  op.step(m);
  EXPECT_NEAR((m.output().goal.position_W - after_first).norm(), 0.02, 1e-9);
}

TEST(InputMapping, LostTrackingHoldsTheGoalAndNeedsAFreshClutchPress) {
  InputMapper m({});
  m.reset(startGoal());
  Operator op;
  op.in.controllers[0].buttons = kButtonClutch;
  op.step(m);
  op.in.controllers[0].tracking_valid = false;
  op.in.controllers[0].position_T.x() += 0.5;
  const MapperOutput& lost = op.step(m);
  EXPECT_FALSE(lost.engaged);
  EXPECT_NE(std::string(lost.status).find("not tracked"), std::string::npos);
  EXPECT_LT((lost.goal.position_W - startGoal().position_W).norm(), 1e-12);
  // Tracking returns with the clutch still held: nothing moves until the clutch is released and pressed.
  op.in.controllers[0].tracking_valid = true;
  op.step(m);
  op.in.controllers[0].position_T.x() += 0.02;
  const MapperOutput& back = op.step(m);
  EXPECT_FALSE(back.engaged);
  EXPECT_NE(std::string(back.status).find("release and press the clutch"), std::string::npos);
  EXPECT_LT((back.goal.position_W - startGoal().position_W).norm(), 1e-12);
  op.in.controllers[0].buttons = 0;
  op.step(m);
  op.in.controllers[0].buttons = kButtonClutch;
  op.step(m);
  op.in.controllers[0].position_T.x() += 0.01;
  EXPECT_TRUE(op.step(m).engaged);
  EXPECT_NEAR((m.output().goal.position_W - startGoal().position_W).norm(), 0.01, 1e-9);
}

TEST(InputMapping, InvalidPosesAndJumpsAreTreatedAsLostTrackingAndSayWhatWasWrong) {
  // Each held like lost tracking, and the status says which it was (a NaN pose is not "not tracked").
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::function<void(MapperInput&)>, std::string>> cases = {
      {[](MapperInput& in) { in.controllers[0].position_T.x() = std::nan(""); },
       "manipulator controller pose is not finite"},
      {[&](MapperInput& in) { in.controllers[0].orientation_T.coeffs()[3] = inf; },
       "manipulator controller pose is not finite"},
      {[](MapperInput& in) { in.controllers[0].orientation_T = Eigen::Quaterniond(2.0, 0.0, 0.0, 0.0); },
       "manipulator controller orientation is not a unit quaternion"},
      {[](MapperInput& in) { in.R_W_camera(1, 2) = std::nan(""); }, "camera orientation is not finite"},
      {[](MapperInput& in) { in.controllers[0].position_T.x() += 1.0; },  // 1 m in 10 ms: 100 m/s
       "controller jumped"},
      {[](MapperInput& in) { in.controllers[0].tracking_valid = false; },
       "manipulator controller not tracked"},
  };
  for (const auto& [spoil, expected] : cases) {
    InputMapper m({});
    m.reset(startGoal());
    Operator op;
    op.in.controllers[0].buttons = kButtonClutch;
    op.step(m);
    spoil(op.in);
    const MapperOutput& out = op.step(m);
    EXPECT_FALSE(out.engaged) << expected;
    EXPECT_TRUE(out.goal.position_W.allFinite());
    EXPECT_LT((out.goal.position_W - startGoal().position_W).norm(), 1e-12) << expected;
    EXPECT_NE(std::string(out.status).find(expected), std::string::npos)
        << "expected '" << expected << "' in '" << out.status << "'";
    EXPECT_NE(std::string(out.status).find("goal held, press the clutch again"), std::string::npos)
        << out.status;
  }
}

TEST(InputMapping, NudgeFollowsTheCameraHandFromWhereTheTriggerWasPressed) {
  InputMappingParams p;
  p.nudge_full_scale_m = 0.11;
  p.nudge_deadband_m = 0.01;
  InputMapper m(p);
  m.reset(startGoal());
  Operator op;
  op.in.controllers[1].buttons = kButtonNudge;
  op.step(m);
  EXPECT_LT(m.output().nudge_camera.norm(), 1e-12);
  // Towards the screen (-z tracking) by 6 cm: camera forward (+z optical), half strength.
  op.in.controllers[1].position_T.z() -= 0.06;
  const Eigen::Vector3d g = op.step(m).nudge_camera;
  EXPECT_LT((g - Eigen::Vector3d(0.0, 0.0, 0.5)).norm(), 1e-9) << g.transpose();
  op.in.controllers[1].position_T.z() -= 0.5;  // far: clamped to 1
  EXPECT_NEAR(op.step(m).nudge_camera.norm(), 1.0, 1e-12);
  op.in.controllers[1].position_T.x() += 0.004;  // within the deadband of nothing else: still clamped
  op.in.controllers[1].buttons = 0;
  EXPECT_LT(op.step(m).nudge_camera.norm(), 1e-12) << "released: no nudge";
  // Up on the screen is -y optical.
  op.in.controllers[1].buttons = kButtonNudge;
  op.step(m);
  op.in.controllers[1].position_T.y() += 0.11;
  EXPECT_LT((op.step(m).nudge_camera - Eigen::Vector3d(0.0, -1.0, 0.0)).norm(), 1e-9);
}

TEST(InputMapping, ExplorationTogglesOnEachPressAndTurningSteersTheLookAtPoint) {
  InputMappingParams p;
  p.exploration_full_scale_rad = 0.45;
  p.exploration_deadband_rad = 0.05;
  InputMapper m(p);
  m.reset(startGoal());
  Operator op;
  op.in.controllers[1].buttons = kButtonExploration;
  EXPECT_TRUE(op.step(m).exploration);
  EXPECT_TRUE(op.step(m).exploration) << "holding the button does not toggle again";
  op.in.controllers[1].buttons = 0;
  op.step(m);
  // Turn left (about tracking up, +y) by 0.25 rad: the point moves left on the screen (-x), half speed.
  op.in.controllers[1].orientation_T = Eigen::Quaterniond(Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitY()));
  Eigen::Vector3d v = op.step(m).exploration_velocity_camera;
  EXPECT_LT((v - Eigen::Vector3d(-0.5, 0.0, 0.0)).norm(), 1e-9) << v.transpose();
  // Tilt up (about tracking right, +x): up on the screen (-y).
  op.in.controllers[1].orientation_T = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitX()));
  v = op.step(m).exploration_velocity_camera;
  EXPECT_LT((v - Eigen::Vector3d(0.0, -1.0, 0.0)).norm(), 1e-9) << v.transpose();
  op.in.controllers[1].buttons = kButtonExploration;
  const MapperOutput& off = op.step(m);
  EXPECT_FALSE(off.exploration);
  EXPECT_LT(off.exploration_velocity_camera.norm(), 1e-12);
}

TEST(InputMapping, NothingHappensBeforeTheManipulatorPoseIsKnown) {
  InputMapper m({});
  Operator op;
  op.in.controllers[0].buttons = kButtonClutch;
  const MapperOutput& out = op.step(m);
  EXPECT_FALSE(out.engaged);
  EXPECT_NE(std::string(out.status).find("waiting"), std::string::npos);
}

TEST(InputMapping, ParamsAreCheckedWithTheKeyNamed) {
  const YAML::Node ok = YAML::Load("{translation_scale: 0.5, rotation_scale: 0}");
  const InputMappingParams p = InputMappingParams::fromYaml(YamlMap(ok, "f.yaml", "mapping"));
  EXPECT_DOUBLE_EQ(p.translation_scale, 0.5);
  EXPECT_DOUBLE_EQ(p.rotation_scale, 0.0);
  for (const char* bad :
       {"{translation_scale: 0}", "{speed: 1}", "{nudge_deadband_m: 0.2, nudge_full_scale_m: 0.1}"}) {
    try {
      InputMappingParams::fromYaml(YamlMap(YAML::Load(bad), "f.yaml", "mapping"));
      ADD_FAILURE() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("f.yaml: mapping."), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace vpsc
