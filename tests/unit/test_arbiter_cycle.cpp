// ArbiterCycle, vpsc-arbiter's decisions, with an injected clock (s): what the node does when an input is
// stale or missing (docs/components/arbiter.md#when-something-is-missing: no joint states -> no
// viewpoint goal; no visibility reports -> the tool is assumed visible and the search pauses; nudge /
// exploration older than the timeout -> none), the mode changes an operator causes, the search's request and
// answer across updates, a replay's recorded search events, and ArbiterNodeParams.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "test_support.hpp"
#include "vpsc/arbiter_cycle.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {
namespace {

using test::paramsPath;
using Job = ViewSearchWorker::Job;

constexpr double kPeriod = 0.008;

/// The tool in the box, the camera arm at the pair's start: the UR5's own wrist hides the tool.
struct Box {
  Box()
      : pair(RobotPair::loadFile(paramsPath("pairs/ur5_sawyer.yaml"))),
        scene(Scene::loadFile(paramsPath("scenes/box.yaml"))),
        viewpoint(ViewpointParams::loadFile(paramsPath("viewpoint.yaml"))),
        theta(pair.startConfiguration()) {
    theta.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
  }
  ArbiterCycle cycle(SearchTiming timing = SearchTiming::kSynchronous) const {
    return ArbiterCycle(pair, scene, viewpoint, timeouts, 1, timing, kPeriod);
  }
  RobotPair pair;
  Scene scene;
  ViewpointParams viewpoint;
  ArbiterTimeouts timeouts;  // 0.25 s visibility and operator, 0.2 s joint states
  Eigen::VectorXd theta;
};

TEST(ArbiterCycle, NoJointStatesPublishesNothingAndSaysItIsWaiting) {
  Box b;
  ArbiterCycle c = b.cycle();
  c.takeVisibility(false, 0.0);
  const ArbiterStep& waiting = c.update(c.decide(0.01));
  EXPECT_FALSE(waiting.decisions.joints_fresh);
  EXPECT_FALSE(waiting.joints_complete);
  EXPECT_FALSE(waiting.goal_published);
  EXPECT_EQ(waiting.output, nullptr);

  c.takeJointStates(b.theta, 0.02);
  const ArbiterStep& fresh = c.update(c.decide(0.03));
  EXPECT_TRUE(fresh.decisions.joints_fresh);
  EXPECT_TRUE(fresh.goal_published);
  ASSERT_NE(fresh.output, nullptr);

  // No joint state for longer than the timeout (0.2 s): stale, nothing published, no longer "waiting".
  const ArbiterStep& stale = c.update(c.decide(0.02 + b.timeouts.joint_state_s + 0.001));
  EXPECT_FALSE(stale.decisions.joints_fresh);
  EXPECT_TRUE(stale.joints_complete);
  EXPECT_FALSE(stale.goal_published);
  EXPECT_FALSE(stale.search.started);
}

TEST(ArbiterCycle, JointStatesOfTheWrongSizeAreRefused) {
  Box b;
  ArbiterCycle c = b.cycle();
  EXPECT_THROW(c.takeJointStates(b.theta.head(3), 0.0), std::invalid_argument);
  EXPECT_FALSE(c.update(c.decide(0.01)).joints_complete);
}

TEST(ArbiterCycle, AFreshHiddenReportStartsASearchAndItsAnswerIsTakenInTheNextUpdate) {
  Box b;
  ArbiterCycle c = b.cycle();
  c.takeJointStates(b.theta, 0.0);
  c.takeVisibility(false, 0.0);
  const ArbiterStep& first = c.update(c.decide(0.01));
  EXPECT_TRUE(first.decisions.visibility_fresh);
  EXPECT_TRUE(first.search.started) << "hidden in auto mode: a candidate is asked for at once";
  EXPECT_FALSE(first.search.answer_taken);
  EXPECT_EQ(c.searchesStarted(), 1);
  EXPECT_FALSE(first.output->goal.camera_position_goal_active);

  c.takeJointStates(b.theta, 0.01);
  c.takeVisibility(false, 0.01);
  const ArbiterStep& second = c.update(c.decide(0.01 + kPeriod));
  EXPECT_TRUE(second.search.answer_taken);
  ASSERT_NE(second.answer, nullptr);
  EXPECT_EQ(second.answer->kind, Job::kCandidate);
  EXPECT_TRUE(second.answer->error.empty()) << second.answer->error;
  ASSERT_TRUE(second.answer->candidate.found);
  EXPECT_TRUE(second.output->goal.camera_position_goal_active) << "the camera is led to the candidate";
  EXPECT_TRUE(second.output->goal.camera_position_goal_W.isApprox(second.answer->candidate.waypoint_W));
}

TEST(ArbiterCycle, StaleVisibilityAssumesTheToolVisibleAndSearchesNothing) {
  Box b;
  ArbiterCycle c = b.cycle();
  c.takeVisibility(false, 0.0);  // hidden, but the last report is older than the timeout at the update
  c.takeJointStates(b.theta, 0.3);
  const ArbiterStep& s = c.update(c.decide(0.3));
  EXPECT_FALSE(s.decisions.visibility_fresh);
  ASSERT_TRUE(s.goal_published) << "the paper's cone terms still aim the camera";
  EXPECT_FALSE(s.search.started);
  EXPECT_EQ(c.searchesStarted(), 0);
  EXPECT_EQ(c.pendingJob(), Job::kNone);

  // Never any visibility report: the same.
  ArbiterCycle never = b.cycle();
  never.takeJointStates(b.theta, 0.0);
  const ArbiterStep& n = never.update(never.decide(0.01));
  EXPECT_FALSE(n.decisions.visibility_fresh);
  EXPECT_TRUE(n.goal_published);
  EXPECT_FALSE(n.search.started);
}

TEST(ArbiterCycle, ANudgeSwitchesToNudgeModeAndAStaleOneIsIgnored) {
  Box b;
  ArbiterCycle c = b.cycle();
  c.takeVisibility(true, 0.0);
  c.takeJointStates(b.theta, 0.0);
  const ArbiterStep& start = c.update(c.decide(0.0));
  EXPECT_EQ(start.output->mode, ViewpointMode::kAuto);
  EXPECT_TRUE(start.mode_changed) << "the first update publishes the mode";
  EXPECT_FALSE(c.update(c.decide(kPeriod)).mode_changed);

  c.takeNudge(Eigen::Vector3d(1, 0, 0), 2 * kPeriod);
  c.takeVisibility(true, 2 * kPeriod);
  c.takeJointStates(b.theta, 2 * kPeriod);
  const ArbiterStep& nudged = c.update(c.decide(2 * kPeriod));
  EXPECT_TRUE(nudged.decisions.nudge_fresh);
  EXPECT_EQ(nudged.output->mode, ViewpointMode::kNudge);
  EXPECT_TRUE(nudged.mode_changed);
  EXPECT_TRUE(nudged.output->goal.nudge_camera.isApprox(Eigen::Vector3d(1, 0, 0)));

  // The same nudge, not repeated for longer than the operator timeout: none (the arbiter then leaves nudge
  // mode once no nudge has come for nudge_release_s).
  const double later = 2 * kPeriod + b.timeouts.operator_s + 0.01;
  c.takeVisibility(true, later);
  c.takeJointStates(b.theta, later);
  const ArbiterStep& stale = c.update(c.decide(later));
  EXPECT_FALSE(stale.decisions.nudge_fresh);
  EXPECT_TRUE(stale.output->goal.nudge_camera.isZero());
  const double released = later + b.viewpoint.nudge_release_s;
  c.takeVisibility(true, released);
  c.takeJointStates(b.theta, released);
  const ArbiterStep& back = c.update(c.decide(released));
  EXPECT_EQ(back.output->mode, ViewpointMode::kAuto);
  EXPECT_TRUE(back.mode_changed);
}

TEST(ArbiterCycle, ExplorationOnAndOffChangesTheModeAndAStaleCommandEndsIt) {
  Box b;
  ArbiterCycle c = b.cycle();
  double t = 0.0;
  auto step = [&](double at) -> const ArbiterStep& {
    c.takeVisibility(true, at);
    c.takeJointStates(b.theta, at);
    return c.update(c.decide(at));
  };
  EXPECT_EQ(step(t).output->mode, ViewpointMode::kAuto);
  t += kPeriod;
  c.takeExploration(true, Eigen::Vector3d(0, 0.5, 0), t);
  const ArbiterStep& on = step(t);
  EXPECT_TRUE(on.decisions.exploration_fresh);
  EXPECT_EQ(on.output->mode, ViewpointMode::kExploration);
  EXPECT_TRUE(on.mode_changed);

  t += kPeriod;
  c.takeExploration(false, Eigen::Vector3d::Zero(), t);
  const ArbiterStep& off = step(t);
  EXPECT_EQ(off.output->mode, ViewpointMode::kAuto);
  EXPECT_TRUE(off.output->returning) << "the look-at point blends back to the end effector";
  EXPECT_TRUE(off.mode_changed);

  // Held on, then the operator goes silent: after the timeout the command counts as none.
  t += kPeriod;
  c.takeExploration(true, Eigen::Vector3d::Zero(), t);
  EXPECT_EQ(step(t).output->mode, ViewpointMode::kExploration);
  const ArbiterStep& silent = step(t + b.timeouts.operator_s + 0.01);
  EXPECT_FALSE(silent.decisions.exploration_fresh);
  EXPECT_EQ(silent.output->mode, ViewpointMode::kAuto);
}

TEST(ArbiterCycle, DtIsOnePeriodFirstThenTheClocksStepCappedAfterAStall) {
  Box b;
  ArbiterCycle c = b.cycle();
  EXPECT_DOUBLE_EQ(c.decide(5.0).dt_s, kPeriod);
  EXPECT_DOUBLE_EQ(c.decide(5.01).dt_s, 5.01 - 5.0);
  EXPECT_DOUBLE_EQ(c.decide(9.0).dt_s, ArbiterCycle::kMaxDtS);
  EXPECT_EQ(c.decide(9.1).update, 4u);
}

TEST(ArbiterCycle, ARecordedStepTakesTheAnswerOnlyWhereTheRecordingDid) {
  Box b;
  ArbiterCycle c = b.cycle();
  c.takeJointStates(b.theta, 0.0);
  c.takeVisibility(false, 0.0);
  ArbiterDecisions d = c.decide(0.0);
  d.recorded_search = SearchEvents{true, false};
  const ArbiterStep& started = c.update(d);
  EXPECT_TRUE(started.search.started);
  EXPECT_FALSE(started.replay_diverged);

  // The recording took no answer in the next update: the ready answer waits.
  d = c.decide(kPeriod);
  d.recorded_search = SearchEvents{false, false};
  const ArbiterStep& waited = c.update(d);
  EXPECT_FALSE(waited.search.answer_taken);
  EXPECT_FALSE(waited.output->goal.camera_position_goal_active);

  d = c.decide(2 * kPeriod);
  d.recorded_search = SearchEvents{false, true};
  const ArbiterStep& taken = c.update(d);
  EXPECT_TRUE(taken.search.answer_taken);
  EXPECT_TRUE(taken.output->goal.camera_position_goal_active);
}

TEST(ArbiterCycle, ARecordedSearchTheArbiterDoesNotAskForIsADivergence) {
  Box b;
  ArbiterCycle c = b.cycle();
  c.takeJointStates(b.theta, 0.0);
  c.takeVisibility(true, 0.0);  // visible: no search wanted
  ArbiterDecisions d = c.decide(0.0);
  d.recorded_search = SearchEvents{true, false};
  const ArbiterStep& s = c.update(d);
  EXPECT_TRUE(s.replay_diverged);
  EXPECT_FALSE(s.search.started);
}

TEST(ArbiterCycle, AtNextUpdateRunsTheRequestAtTheStartOfTheNextUpdateOnItsArms) {
  Box b;
  ArbiterCycle c = b.cycle(SearchTiming::kAtNextUpdate);
  c.takeJointStates(b.theta, 0.0);
  c.takeVisibility(false, 0.0);
  const ArbiterStep& first = c.update(c.decide(0.0));
  EXPECT_FALSE(first.search.started) << "the request waits for the next update";
  EXPECT_EQ(c.pendingJob(), Job::kCandidate);

  // The arms have moved by the next update: the search runs on where they are then.
  Eigen::VectorXd moved = b.theta;
  moved.tail(b.pair.cameraDof()).array() += 0.05;
  c.takeJointStates(moved, kPeriod);
  c.takeVisibility(false, kPeriod);
  const ArbiterStep& second = c.update(c.decide(kPeriod));
  EXPECT_TRUE(second.search.started);
  EXPECT_TRUE(second.search.answer_taken);
  ASSERT_NE(second.answer, nullptr);

  ViewSearch direct(b.pair, b.scene, b.viewpoint);
  const ViewpointCandidate expected = direct.candidate(moved, nullptr, 0, b.viewpoint.path_enabled);
  ASSERT_EQ(second.answer->candidate.found, expected.found);
  EXPECT_EQ(second.answer->candidate.position_W, expected.position_W);
  EXPECT_EQ(c.pendingJob(), Job::kNone);
}

TEST(ArbiterCycle, ResetIsRefusedWhileASearchMayRunInTheBackground) {
  Box b;
  ArbiterCycle c = b.cycle(SearchTiming::kBackground);
  EXPECT_THROW(c.reset(1), std::logic_error);
}

// ---- ArbiterNodeParams ----

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

const char* kGoodParams =
    "pair: pairs/ur5_sawyer.yaml\n"
    "scene: scenes/box.yaml\n"
    "viewpoint: viewpoint.yaml\n"
    "rate_hz: 125\n"
    "visibility_timeout_s: 0.25\n"
    "operator_timeout_s: 0.25\n"
    "joint_state_timeout_s: 0.2\n"
    "seed: 1\n";

TEST(ArbiterNodeParams, TheProjectsFileLoadsWithItsPathsResolvedRelativeToIt) {
  const ArbiterNodeParams p = ArbiterNodeParams::loadFile(paramsPath("nodes/arbiter.yaml"));
  EXPECT_DOUBLE_EQ(p.rate_hz, 125.0);
  EXPECT_DOUBLE_EQ(p.timeouts.visibility_s, 0.25);
  EXPECT_DOUBLE_EQ(p.timeouts.operator_s, 0.25);
  EXPECT_DOUBLE_EQ(p.timeouts.joint_state_s, 0.2);
  EXPECT_EQ(p.seed, 1u);
  EXPECT_EQ(p.pair_file, resolveRelativeTo(paramsPath("nodes/arbiter.yaml"), "../pairs/ur5_sawyer.yaml"));
  // The files it names load.
  EXPECT_NO_THROW(RobotPair::loadFile(p.pair_file));
  EXPECT_NO_THROW(Scene::loadFile(p.scene_file));
  EXPECT_NO_THROW(ViewpointParams::loadFile(p.viewpoint_file));
}

/// The message of loading `text` (kGoodParams with one line replaced), or "" if it loaded.
std::string loadError(const std::string& from, const std::string& to) {
  std::string text = kGoodParams;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const std::string path = writeTemp("arbiter_params.yaml", text);
  try {
    ArbiterNodeParams::loadFile(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ArbiterNodeParams, BadValuesAreRefusedNamingTheFileKeyAndValue) {
  EXPECT_EQ(loadError("seed: 1", "seed: 1"), "") << "the unchanged text loads";
  const struct {
    const char* from;
    const char* to;
    const char* key;
    const char* value;
  } cases[] = {
      {"rate_hz: 125", "rate_hz: 0", "rate_hz", "0"},
      {"rate_hz: 125", "rate_hz: 5000", "rate_hz", "5000"},
      {"visibility_timeout_s: 0.25", "visibility_timeout_s: -1", "visibility_timeout_s", "-1"},
      {"operator_timeout_s: 0.25", "operator_timeout_s: fast", "operator_timeout_s", "fast"},
      {"joint_state_timeout_s: 0.2", "joint_state_timeout_s: 11", "joint_state_timeout_s", "11"},
      {"seed: 1", "seed: -3", "seed", "-3"},
      {"seed: 1", "seed: 1\nrate: 3", "rate", "rate"},  // unknown key
  };
  for (const auto& c : cases) {
    const std::string e = loadError(c.from, c.to);
    EXPECT_NE(e.find("arbiter_params.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find(c.key), std::string::npos) << e;
    EXPECT_NE(e.find(c.value), std::string::npos) << e;
  }
  const std::string missing = loadError("viewpoint: viewpoint.yaml\n", "");
  EXPECT_NE(missing.find("viewpoint"), std::string::npos) << missing;
}

}  // namespace
}  // namespace vpsc
