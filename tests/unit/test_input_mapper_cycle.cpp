// vpsc-input-mapper's decisions around InputMapper (solver/include/vpsc/input_mapper_cycle.hpp), on an
// injected clock: its params file, the start at the measured manipulator pose, one operator at a time,
// operator input gone quiet, stale joint states, when the held goal is republished, and what the status says.
// The mapping itself is tested in test_input_mapping.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "vpsc/errors.hpp"
#include "vpsc/input_mapper_cycle.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {
namespace {

const std::string kParams = VPSC_PARAMS_DIR;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Rig {
  RobotPair pair = RobotPair::loadFile(kParams + "/pairs/ur5_sawyer.yaml");
  InputMapperNodeParams params;  // 125 Hz, input timeout 0.25 s, joint-state timeout 0.2 s
  Eigen::VectorXd theta = pair.startConfiguration();
  /// The tip's pose at theta.
  EeGoal tip() const {
    DualArmKinematics kin(pair);
    kin.update(theta);
    EeGoal g;
    g.position_W = kin.p_W_tip;
    g.orientation_W = Eigen::Quaterniond(kin.R_W_tip);
    return g;
  }
};

/// Both hands tracked, the manipulator hand at `x` m along the tracking frame's x, buttons as given.
OperatorSample hands(double x, unsigned buttons, std::uint64_t writer = 1, unsigned camera_buttons = 0) {
  OperatorSample s;
  for (ControllerSample& c : s.controllers) {
    c.tracking_valid = true;
    c.position_T = Eigen::Vector3d(0.2, 1.0, -0.3);
  }
  s.controllers[0].position_T.x() += x;
  s.controllers[0].buttons = buttons;
  s.controllers[1].buttons = camera_buttons;
  s.writer = writer;
  return s;
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(InputMapperCycle, TheShippedParamsFileLoadsAndBadValuesNameTheFileKeyAndValue) {
  const InputMapperNodeParams p =
      InputMapperNodeParams::fromYaml(YamlMap::loadFile(kParams + "/nodes/input-mapper.yaml"));
  EXPECT_DOUBLE_EQ(p.rate_hz, 125.0);
  EXPECT_DOUBLE_EQ(p.input_timeout_s, 0.25);
  EXPECT_DOUBLE_EQ(p.joint_state_timeout_s, 0.2);
  EXPECT_DOUBLE_EQ(p.mapping.max_hand_speed_m_s, 5.0);
  EXPECT_DOUBLE_EQ(p.mapping.nudge_full_scale_m, 0.15);

  auto expectRefused = [](const std::string& text, const std::string& name, const std::string& fragment) {
    const std::string path = writeTemp(name, text);
    try {
      InputMapperNodeParams::fromYaml(YamlMap::loadFile(path));
      ADD_FAILURE() << path << " was accepted";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  const std::string rest = "input_timeout_s: 0.25\njoint_state_timeout_s: 0.2\nmapping: {}\n";
  expectRefused("rate_hz: 0\n" + rest, "vpsc_mapper_rate.yaml",
                "rate_hz: value 0Hz is out of range; valid: [1, 1000]Hz");
  expectRefused("rate_hz: 125\ninput_timeout_s: -1\njoint_state_timeout_s: 0.2\nmapping: {}\n",
                "vpsc_mapper_timeout.yaml", "input_timeout_s: value -1s is out of range");
  expectRefused("rate_hz: 125\n" + rest + "republish: true\n", "vpsc_mapper_unknown.yaml",
                "republish: unknown key");
  expectRefused(
      "rate_hz: 125\ninput_timeout_s: 0.25\njoint_state_timeout_s: 0.2\nmapping: {nudge_deadband_m: 0.3}\n",
      "vpsc_mapper_nudge.yaml", "mapping.nudge_deadband_m: value 0.3m is out of range");
  expectRefused("rate_hz: 125\ninput_timeout_s: 0.25\nmapping: {}\n", "vpsc_mapper_missing.yaml",
                "joint_state_timeout_s: required key is missing");
}

TEST(InputMapperCycle, NothingIsMappedBeforeFreshJointStatesThenTheGoalStartsAtTheManipulator) {
  Rig r;
  InputMapperCycle cycle(r.pair, r.params);
  EXPECT_FALSE(cycle.observeJoints(r.theta, kInf));  // no joint states yet
  EXPECT_EQ(cycle.onOperatorSample(hands(0.0, kButtonClutch), 0.0), nullptr);
  MapperStepEnd end = cycle.endStep(0.0);
  EXPECT_TRUE(end.warn);
  EXPECT_EQ(end.status, "waiting for joint states of both arms");
  EXPECT_FALSE(end.republish);
  // Old joint states do not start it either.
  EXPECT_FALSE(cycle.observeJoints(r.theta, 0.21));
  EXPECT_EQ(cycle.endStep(0.5).republish, false);
  EXPECT_FALSE(cycle.started());
  // Fresh ones do: the goal starts at the tip's measured pose, and is republished (the timer is overdue).
  EXPECT_TRUE(cycle.observeJoints(r.theta, 0.01));
  EXPECT_FALSE(cycle.observeJoints(r.theta, 0.01)) << "it starts once";
  end = cycle.endStep(0.5);
  EXPECT_TRUE(end.republish);
  EXPECT_EQ(end.status, "no operator input: EE goal held");
  ASSERT_NE(cycle.onOperatorSample(hands(0.0, 0), 0.51), nullptr);
  end = cycle.endStep(0.51);
  EXPECT_FALSE(end.warn) << end.status;
  EXPECT_EQ(end.status, "clutch released");
  EXPECT_LT((cycle.output().goal.position_W - r.tip().position_W).norm(), 1e-12);
}

TEST(InputMapperCycle, ASecondOperatorWriterIsIgnoredUntilTheFirstIsSilent) {
  Rig r;
  InputMapperCycle cycle(r.pair, r.params);
  double t = 0.0;
  cycle.observeJoints(r.theta, 0.0);
  // Operator A engages and moves the hand 1 cm.
  ASSERT_NE(cycle.onOperatorSample(hands(0.0, kButtonClutch, 1), t), nullptr);
  cycle.endStep(t);
  t += 0.01;
  const MapperOutput* out = cycle.onOperatorSample(hands(0.01, kButtonClutch, 1), t);
  ASSERT_NE(out, nullptr);
  EXPECT_TRUE(out->engaged);
  const Eigen::Vector3d goal_a = out->goal.position_W;
  EXPECT_GT((goal_a - r.tip().position_W).norm(), 0.009);
  cycle.endStep(t);
  // Operator B, its hand elsewhere, while A is fresh: ignored, the goal does not move, and the status says
  // so.
  t += 0.005;
  EXPECT_EQ(cycle.onOperatorSample(hands(0.3, kButtonClutch, 2), t), nullptr);
  EXPECT_FALSE(cycle.takeWriterSwitch());
  MapperStepEnd end = cycle.endStep(t);
  EXPECT_TRUE(end.warn);
  EXPECT_EQ(end.status, "ignoring a second operator input writer");
  EXPECT_LT((cycle.output().goal.position_W - goal_a).norm(), 1e-12);
  // A goes on; B's samples keep being ignored.
  for (int k = 0; k < 20; ++k) {
    t += 0.01;
    cycle.observeJoints(r.theta, 0.0);
    ASSERT_NE(cycle.onOperatorSample(hands(0.01, kButtonClutch, 1), t), nullptr);
    EXPECT_EQ(cycle.onOperatorSample(hands(0.3 + 0.01 * k, kButtonClutch, 2), t + 0.001), nullptr);
    cycle.endStep(t + 0.001);
  }
  EXPECT_LT((cycle.output().goal.position_W - goal_a).norm(), 1e-12) << "B's hand moved the goal";
  // A stops. Within its timeout B is still ignored; after it, B is followed -- disengaged first (A's input
  // went quiet), so B must press the clutch anew.
  const double a_last = t;
  t = a_last + 0.2;
  EXPECT_EQ(cycle.onOperatorSample(hands(0.3, kButtonClutch, 2), t), nullptr);
  cycle.endStep(t);
  cycle.observeJoints(r.theta, 0.0);
  cycle.endStep(a_last + 0.255);  // the timer's step notices A's timeout
  t = a_last + 0.26;
  cycle.observeJoints(r.theta, 0.0);
  out = cycle.onOperatorSample(hands(0.3, kButtonClutch, 2), t);
  ASSERT_NE(out, nullptr);
  EXPECT_TRUE(cycle.takeWriterSwitch());
  EXPECT_FALSE(cycle.takeWriterSwitch()) << "said once";
  EXPECT_LT((out->goal.position_W - goal_a).norm(), 1e-12) << "taking up B moved the goal";
}

TEST(InputMapperCycle, OperatorInputGoneQuietHoldsTheGoalDisengagedUntilTheClutchIsPressedAgain) {
  Rig r;
  InputMapperCycle cycle(r.pair, r.params);
  double t = 0.0;
  for (int k = 0; k < 5; ++k, t += 0.01) {
    cycle.observeJoints(r.theta, 0.0);
    cycle.onOperatorSample(hands(0.002 * k, kButtonClutch), t);
    cycle.endStep(t);
  }
  ASSERT_TRUE(cycle.output().engaged);
  const Eigen::Vector3d held = cycle.output().goal.position_W;
  // The timer steps on without samples: still engaged at 0.25 s, disengaged after.
  const double last = t - 0.01;
  cycle.observeJoints(r.theta, 0.0);
  MapperStepEnd end = cycle.endStep(last + 0.25);
  EXPECT_TRUE(cycle.output().engaged);
  cycle.observeJoints(r.theta, 0.0);
  end = cycle.endStep(last + 0.251);
  EXPECT_FALSE(cycle.output().engaged);
  EXPECT_TRUE(end.warn);
  EXPECT_EQ(end.status, "no operator input: EE goal held");
  EXPECT_LT((cycle.output().goal.position_W - held).norm(), 1e-12);
  // Samples come back with the clutch still held: not engaged (no jump to wherever the hand is now) until
  // it is released and pressed again.
  t = last + 0.3;
  cycle.observeJoints(r.theta, 0.0);
  const MapperOutput* out = cycle.onOperatorSample(hands(0.2, kButtonClutch), t);
  ASSERT_NE(out, nullptr);
  EXPECT_FALSE(out->engaged);
  end = cycle.endStep(t);
  EXPECT_EQ(end.status, "release and press the clutch again to engage");
  cycle.observeJoints(r.theta, 0.0);
  EXPECT_FALSE(cycle.onOperatorSample(hands(0.2, 0), t + 0.01)->engaged);
  cycle.observeJoints(r.theta, 0.0);
  EXPECT_TRUE(cycle.onOperatorSample(hands(0.2, kButtonClutch), t + 0.02)->engaged);
  EXPECT_LT((cycle.output().goal.position_W - held).norm(), 1e-12);
}

TEST(InputMapperCycle, ASampleAfterTheInputTimeoutNeverMovesTheGoalEvenBeforeATimerStepNoticedIt) {
  // The timer's step, which disengages quiet input, comes up to a period after the timeout; a sample that
  // arrived in between was mapped on the old clutch state. Found writing these tests: the goal jumped by the
  // hand's whole motion during the gap (0.29 m for another operator's hand), within the 5 m/s glitch bound
  // because the gap is long.
  for (const std::uint64_t next_writer : {std::uint64_t{1}, std::uint64_t{2}}) {
    SCOPED_TRACE(next_writer == 1 ? "the same operator" : "a second operator");
    Rig r;
    InputMapperCycle cycle(r.pair, r.params);
    double t = 0.0;
    for (int k = 0; k < 3; ++k, t += 0.01) {
      cycle.observeJoints(r.theta, 0.0);
      ASSERT_NE(cycle.onOperatorSample(hands(0.0, kButtonClutch, 1), t), nullptr);
      cycle.endStep(t);
    }
    ASSERT_TRUE(cycle.output().engaged);
    const Eigen::Vector3d held = cycle.output().goal.position_W;
    // 0.26 s later (past the 0.25 s timeout, no step since), the clutch held, the hand 0.29 m away.
    t += 0.25;
    cycle.observeJoints(r.theta, 0.0);
    const MapperOutput* out = cycle.onOperatorSample(hands(0.29, kButtonClutch, next_writer), t);
    ASSERT_NE(out, nullptr);
    EXPECT_FALSE(out->engaged);
    EXPECT_LT((out->goal.position_W - held).norm(), 1e-12) << "the gap moved the goal";
    EXPECT_EQ(cycle.endStep(t).status, "release and press the clutch again to engage");
  }
}

TEST(InputMapperCycle, StaleJointStatesHoldTheGoalAndSaySo) {
  Rig r;
  InputMapperCycle cycle(r.pair, r.params);
  double t = 0.0;
  for (int k = 0; k < 3; ++k, t += 0.01) {
    cycle.observeJoints(r.theta, 0.0);
    cycle.onOperatorSample(hands(0.002 * k, kButtonClutch), t);
    cycle.endStep(t);
  }
  ASSERT_TRUE(cycle.output().engaged);
  const Eigen::Vector3d held = cycle.output().goal.position_W;
  // Joint states 0.21 s old: no camera frame to map the hand into -- the goal holds, disengaged.
  cycle.observeJoints(r.theta, 0.21);
  const MapperOutput* out = cycle.onOperatorSample(hands(0.05, kButtonClutch), t);
  ASSERT_NE(out, nullptr);
  EXPECT_FALSE(out->engaged);
  EXPECT_LT((out->goal.position_W - held).norm(), 1e-12);
  const MapperStepEnd end = cycle.endStep(t);
  EXPECT_TRUE(end.warn);
  EXPECT_EQ(end.status, "joint states stale: EE goal held");
}

TEST(InputMapperCycle, TheHeldGoalIsRepublishedOnlyAfterSamplesPauseForThreePeriods) {
  Rig r;
  InputMapperCycle cycle(r.pair, r.params, 0.0);  // 125 Hz: 8 ms
  cycle.observeJoints(r.theta, 0.0);
  EXPECT_NEAR(cycle.nextRepublishS(), 0.008, 1e-12);
  EXPECT_FALSE(cycle.endStep(0.004).republish);
  EXPECT_TRUE(cycle.endStep(0.008).republish);
  EXPECT_NEAR(cycle.nextRepublishS(), 0.016, 1e-12);
  // A sample at 0.010: published by the node at once; the timer waits three periods from it.
  cycle.observeJoints(r.theta, 0.0);
  ASSERT_NE(cycle.onOperatorSample(hands(0.0, 0), 0.010), nullptr);
  EXPECT_FALSE(cycle.endStep(0.010).republish);
  EXPECT_NEAR(cycle.nextRepublishS(), 0.034, 1e-12);
  cycle.observeJoints(r.theta, 0.0);
  EXPECT_FALSE(cycle.endStep(0.030).republish);
  cycle.observeJoints(r.theta, 0.0);
  EXPECT_TRUE(cycle.endStep(0.034).republish);
  EXPECT_NEAR(cycle.nextRepublishS(), 0.042, 1e-12);
  // A late timer (the process was descheduled): the missed periods are not made up one by one -- the next
  // is due at once, then a period later.
  cycle.observeJoints(r.theta, 0.0);
  EXPECT_TRUE(cycle.endStep(0.100).republish);
  EXPECT_NEAR(cycle.nextRepublishS(), 0.100, 1e-12);
  EXPECT_TRUE(cycle.endStep(0.1001).republish);
  EXPECT_NEAR(cycle.nextRepublishS(), 0.108, 1e-12);
  EXPECT_FALSE(cycle.endStep(0.104).republish);
}

TEST(InputMapperCycle, TheCameraHandsNudgeAndExplorationAreMappedWithTheClutchReleased) {
  Rig r;
  InputMapperCycle cycle(r.pair, r.params);
  cycle.observeJoints(r.theta, 0.0);
  ASSERT_NE(cycle.onOperatorSample(hands(0.0, 0, 1, kButtonNudge), 0.0), nullptr);
  OperatorSample moved = hands(0.0, 0, 1, kButtonNudge | kButtonExploration);
  moved.controllers[1].position_T.x() += 0.16;  // beyond full scale to the operator's right
  cycle.observeJoints(r.theta, 0.0);
  const MapperOutput* out = cycle.onOperatorSample(moved, 0.01);
  ASSERT_NE(out, nullptr);
  EXPECT_FALSE(out->engaged);
  EXPECT_NEAR(out->nudge_camera.x(), 1.0, 1e-9);  // the screen's right: optical x
  EXPECT_TRUE(out->exploration);
}

}  // namespace vpsc
