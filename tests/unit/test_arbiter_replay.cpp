// Deterministic replay on the cycle, in-process (no DDS, no processes): the recorded session
// tests/data/bags/box_session.mcap replayed through ArbiterCycle -- each recorded vpsc-arbiter step's input
// samples taken, the step's recorded decisions passed -- reproduces every recorded vpsc/viewpoint_goal
// exactly (bit for bit), the search's recorded starts and answers, and the mode stream (the session has no
// vpsc/mode: its changes are checked against the goals' mode fields); with one viewpoint param changed it
// does not (the test can fail).
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "recorded_session.hpp"
#include "test_support.hpp"
#include "vpsc/arbiter_cycle.hpp"

namespace vpsc {
namespace {

using test::RecordedMessage;
using test::RecordedSession;
using test::RecordedValue;

// The IDL's ComponentStep event bits (idl/vpsc_msgs.idl: STEP_SEARCH_ANSWER_TAKEN, STEP_SEARCH_STARTED).
constexpr uint32_t kAnswerTaken = 1, kSearchStarted = 2;

struct ReplayResult {
  long steps = 0;
  long goals_compared = 0;
  long goals_differing = 0;
  long goals_published_unrecorded = 0;  ///< published by the replay, absent from the recording
  std::string first_difference;
  std::vector<std::pair<std::string, bool>> modes;  ///< published on vpsc/mode: (mode, recovering)
  long searches_started = 0, answers_taken = 0;
};

const char* modeName(ViewpointMode m) {
  return m == ViewpointMode::kNudge         ? "MODE_NUDGE"
         : m == ViewpointMode::kExploration ? "MODE_EXPLORATION"
                                            : "MODE_AUTO";
}

/// The first field of the recorded goal that differs from the step's output (exact comparison), or "".
std::string goalDifference(const RecordedValue& g, const ArbiterOutput& out) {
  const ViewpointGoal& v = out.goal;
  auto vec = [&](const std::string& path, const Eigen::Vector3d& x) {
    return g.number(path + ".x") == x.x() && g.number(path + ".y") == x.y() && g.number(path + ".z") == x.z();
  };
  if (g.text("mode") != modeName(out.mode)) return "mode " + g.text("mode");
  if (g.number("outer_cone_rad") != v.outer_cone_rad) return "outer_cone_rad";
  if (g.number("inner_cone_rad") != v.inner_cone_rad) return "inner_cone_rad";
  if (g.number("goal_distance_m") != v.goal_distance_m) return "goal_distance_m";
  if (!vec("target", v.target_W)) return "target";
  if (g.number("ee_blend") != v.ee_blend) return "ee_blend";
  if (!vec("nudge", v.nudge_camera)) return "nudge";
  if ((g.integer("camera_position_goal_active") != 0) != v.camera_position_goal_active)
    return "camera_position_goal_active";
  if (!vec("camera_position_goal", v.camera_position_goal_W)) return "camera_position_goal";
  if ((g.integer("camera_posture_goal_active") != 0) != v.camera_posture_goal_active)
    return "camera_posture_goal_active";
  const std::vector<double> posture = g.numbers("camera_posture_goal");
  const size_t n_posture = v.camera_posture_goal_active ? size_t(v.camera_posture_goal.size()) : 0;
  if (posture.size() != n_posture) return "camera_posture_goal size";
  for (size_t i = 0; i < n_posture; ++i) {
    if (posture[i] != v.camera_posture_goal[Eigen::Index(i)]) return "camera_posture_goal";
  }
  if ((g.integer("recovering") != 0) != out.recovering) return "recovering";
  const size_t n_weights = out.weights ? out.weights->size() : 0;
  if (g.count("weights") != n_weights) return "weights size";
  for (size_t i = 0; i < n_weights; ++i) {
    const std::string w = "weights[" + std::to_string(i) + "]";
    if (g.text(w + ".name") != (*out.weights)[i].first || g.number(w + ".weight") != (*out.weights)[i].second)
      return w;
  }
  return "";
}

ReplayResult replay(const ViewpointParams& viewpoint) {
  const RecordedSession session(test::dataPath("bags/box_session.mcap"));
  const ArbiterNodeParams params = ArbiterNodeParams::loadFile(test::paramsPath("nodes/arbiter.yaml"));
  const RobotPair pair = RobotPair::loadFile(params.pair_file);
  const Scene scene = Scene::loadFile(params.scene_file);
  // As vpsc-arbiter --lockstep runs it: the search synchronous, its answers taken where recorded.
  ArbiterCycle cycle(pair, scene, viewpoint, params.timeouts, params.seed, SearchTiming::kSynchronous,
                     1.0 / params.rate_hz);

  std::map<uint64_t, RecordedMessage> goals;
  for (RecordedMessage& m : session.messages("vpsc/viewpoint_goal")) {
    const uint64_t c = m.value.unsignedInteger("cycle");
    goals.emplace(c, std::move(m));
  }
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(pair.dof());
  bool arm_seen[2] = {false, false};
  ReplayResult r;
  for (const bag::RecordedStep& step : session.steps("vpsc-arbiter")) {
    ++r.steps;
    ArbiterDecisions d;
    d.update = step.index;
    d.dt_s = step.dt_s;
    bool manipulator_listed = false, camera_listed = false;
    for (const bag::RecordedStep::Input& input : step.inputs) {
      const long long at = session.sampleOf(input);
      if (at < 0) ADD_FAILURE() << "step " << step.index << " lists a sample the recording lacks";
      if (at < 0) continue;
      const RecordedValue v = session.message(size_t(at)).value;
      if (input.topic == "vpsc/joint_states") {
        const bool manipulator = input.key == "manipulator";
        (manipulator ? manipulator_listed : camera_listed) = true;
        const std::vector<double> q = v.numbers("position");
        const int offset = manipulator ? 0 : pair.manipulatorDof();
        const int n = manipulator ? pair.manipulatorDof() : pair.cameraDof();
        EXPECT_EQ(int(q.size()), n) << input.key;
        for (int i = 0; i < n && i < int(q.size()); ++i) theta[offset + i] = q[size_t(i)];
        arm_seen[manipulator ? 0 : 1] = true;
        if (arm_seen[0] && arm_seen[1]) cycle.takeJointStates(theta, 0.0);
      } else if (input.topic == "vpsc/visibility") {
        cycle.takeVisibility(v.integer("visible") != 0, 0.0);
        d.visibility_fresh = true;
      } else if (input.topic == "vpsc/camera_nudge") {
        cycle.takeNudge({v.number("direction.x"), v.number("direction.y"), v.number("direction.z")}, 0.0);
        d.nudge_fresh = true;
      } else if (input.topic == "vpsc/exploration") {
        cycle.takeExploration(
            v.integer("enabled") != 0,
            {v.number("target_velocity.x"), v.number("target_velocity.y"), v.number("target_velocity.z")},
            0.0);
        d.exploration_fresh = true;
      } else {
        ADD_FAILURE() << "step " << step.index << " lists " << input.topic << ", not an arbiter input";
      }
    }
    d.joints_fresh = manipulator_listed && camera_listed;
    d.recorded_search = SearchEvents{(step.events & kSearchStarted) != 0, (step.events & kAnswerTaken) != 0};

    const ArbiterStep& s = cycle.update(d);
    EXPECT_FALSE(s.replay_diverged) << "update " << step.index;
    if (!s.goal_published) continue;
    EXPECT_EQ(s.search.started, d.recorded_search->started) << "update " << step.index;
    EXPECT_EQ(s.search.answer_taken, d.recorded_search->answer_taken) << "update " << step.index;
    r.searches_started += s.search.started;
    r.answers_taken += s.search.answer_taken;
    // A change of `returning` alone also publishes the mode; the recorded goals do not carry it.
    const std::pair<std::string, bool> m(modeName(s.output->mode), s.output->recovering);
    if (s.mode_changed && (r.modes.empty() || r.modes.back() != m)) r.modes.push_back(m);
    const auto g = goals.find(step.index);
    if (g == goals.end()) {
      ++r.goals_published_unrecorded;
      continue;
    }
    ++r.goals_compared;
    const std::string diff = goalDifference(g->second.value, *s.output);
    if (!diff.empty()) {
      if (r.goals_differing++ == 0) r.first_difference = "cycle " + std::to_string(step.index) + ": " + diff;
    }
  }
  return r;
}

/// (mode, recovering) of each vpsc/mode message, else -- box_session.mcap did not record vpsc/mode -- of
/// each change of the recorded goals' own mode and recovering fields (the first goal included): the mode
/// stream's contract, checkable without it.
std::vector<std::pair<std::string, bool>> expectedModes(const RecordedSession& session) {
  std::vector<std::pair<std::string, bool>> modes;
  for (const RecordedMessage& m : session.messages("vpsc/mode"))
    modes.emplace_back(m.value.text("mode"), m.value.integer("recovering") != 0);
  if (!modes.empty()) return modes;
  for (const RecordedMessage& g : session.messages("vpsc/viewpoint_goal")) {
    const std::pair<std::string, bool> m(g.value.text("mode"), g.value.integer("recovering") != 0);
    if (modes.empty() || modes.back() != m) modes.push_back(m);
  }
  return modes;
}

ViewpointParams projectViewpoint() {
  return ViewpointParams::loadFile(
      ArbiterNodeParams::loadFile(test::paramsPath("nodes/arbiter.yaml")).viewpoint_file);
}

TEST(ArbiterReplay, TheRecordedSessionReproducesItsViewpointGoalsAndModesExactly) {
  const ReplayResult r = replay(projectViewpoint());
  const RecordedSession session(test::dataPath("bags/box_session.mcap"));
  ASSERT_GT(r.steps, 0);
  EXPECT_EQ(size_t(r.goals_compared), session.messages("vpsc/viewpoint_goal").size())
      << "every recorded goal has its replayed update";
  EXPECT_EQ(r.goals_published_unrecorded, 0);
  EXPECT_EQ(r.goals_differing, 0) << "first: " << r.first_difference;
  EXPECT_EQ(r.modes, expectedModes(session));
  // The session exercises the viewpoint search: its requests and answers are replayed too.
  EXPECT_GT(r.searches_started, 0);
  EXPECT_GT(r.answers_taken, 0);
}

TEST(ArbiterReplay, AChangedViewpointParamIsDetected) {
  ViewpointParams changed = projectViewpoint();
  changed.inner_cone_rad += 0.05;
  const ReplayResult r = replay(changed);
  EXPECT_GT(r.goals_compared, 0);
  EXPECT_GT(r.goals_differing, 0) << "the replay cannot tell a changed inner cone from the recorded one";
}

}  // namespace
}  // namespace vpsc
