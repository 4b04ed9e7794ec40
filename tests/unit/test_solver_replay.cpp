// Deterministic replay defined on SolverCycle, in-process (no DDS, no processes): the recorded session
// tests/data/bags/box_session.mcap replayed through a SolverCycle -- per recorded vpsc-solver step, the input
// samples it lists and its recorded decisions -- reproduces the recorded vpsc/joint_commands exactly (every
// position and velocity, bit for bit); with one objective weight changed it does not (the test can fail).
// The steps are taken as vpsc-bag play --lockstep takes them: in index order, from the first whose inputs
// are all in the recording.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <string>

#include "recorded_session.hpp"
#include "test_support.hpp"
#include "vpsc/solver_cycle.hpp"

namespace vpsc {
namespace {

using test::RecordedMessage;
using test::RecordedSession;
using test::RecordedValue;

Stamp stampAt(const RecordedValue& v, const std::string& prefix) {
  return Stamp{static_cast<int32_t>(v.integer(prefix + ".sec")),
               static_cast<uint32_t>(v.unsignedInteger(prefix + ".nanosec"))};
}
Eigen::Vector3d vectorAt(const RecordedValue& v, const std::string& prefix) {
  return {v.number(prefix + ".x"), v.number(prefix + ".y"), v.number(prefix + ".z")};
}
bool flagAt(const RecordedValue& v, const std::string& path) {
  return v.integer(path) != 0;
}

/// Feeds one recorded input sample to the cycle, converted as vpsc-solver converts the message.
void feed(SolverCycle& cycle, const RobotPair& pair, const RecordedMessage& m) {
  const RecordedValue& v = m.value;
  if (m.topic == "vpsc/joint_states") {
    const std::vector<double> q = v.numbers("position");
    cycle.takeJointState(m.key == "manipulator" ? kManipulator : kCameraArm,
                         Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size())),
                         0.0);
  } else if (m.topic == "vpsc/ee_goal") {
    EeGoal g;
    g.position_W = vectorAt(v, "pose.position");
    g.orientation_W = Eigen::Quaterniond(v.number("pose.orientation.w"), v.number("pose.orientation.x"),
                                         v.number("pose.orientation.y"), v.number("pose.orientation.z"));
    cycle.takeEeGoal(g, stampAt(v, "header.stamp"), stampAt(v, "source_stamp"), 0.0);
  } else if (m.topic == "vpsc/viewpoint_goal") {
    ViewpointGoal g;
    g.target_W = vectorAt(v, "target");
    g.ee_blend = v.number("ee_blend");
    g.outer_cone_rad = v.number("outer_cone_rad");
    g.inner_cone_rad = v.number("inner_cone_rad");
    g.goal_distance_m = v.number("goal_distance_m");
    g.nudge_camera = vectorAt(v, "nudge");
    g.camera_position_goal_active = flagAt(v, "camera_position_goal_active");
    g.camera_position_goal_W = vectorAt(v, "camera_position_goal");
    g.camera_posture_goal_active = flagAt(v, "camera_posture_goal_active");
    if (g.camera_posture_goal_active) {
      const std::vector<double> posture = v.numbers("camera_posture_goal");
      ASSERT_EQ(static_cast<int>(posture.size()), pair.cameraDof());
      g.camera_posture_goal = Eigen::Map<const Eigen::VectorXd>(posture.data(), pair.cameraDof());
    }
    WeightOverrides weights;
    for (size_t i = 0; i < v.count("weights"); ++i) {
      const std::string p = "weights[" + std::to_string(i) + "].";
      weights.emplace_back(v.text(p + "name"), v.number(p + "weight"));
    }
    cycle.takeViewpointGoal(g, weights, 0.0);
  } else {
    FAIL() << "vpsc-solver does not read " << m.topic;
  }
}

bool bitwiseEqual(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

struct ReplayResult {
  size_t steps = 0;         // replayed
  size_t compared = 0;      // recorded joint commands compared (one per arm and cycle)
  size_t different = 0;     // of them, those with a position or velocity not bitwise equal
  size_t not_recorded = 0;  // commands the replay published that the recording lacks
  std::string first_difference;
};

/// Replays the session's vpsc-solver steps through a SolverCycle made from params/nodes/solver.yaml;
/// `change` may alter the solver params first.
ReplayResult replay(const RecordedSession& session, const std::function<void(SolverParams&)>& change = {}) {
  const std::string node_file = test::paramsPath("nodes/solver.yaml");
  const YamlMap node_map = YamlMap::loadFile(node_file);
  const SolverNodeParams params = SolverNodeParams::load(node_map);
  const RobotPair pair = RobotPair::loadFile(resolveRelativeTo(node_file, node_map.string("pair")));
  const Scene scene = Scene::loadFile(resolveRelativeTo(node_file, node_map.string("scene")));
  SolverParams solver_params = SolverParams::loadFile(params.solver_file);
  if (change) change(solver_params);
  SolverCycle cycle(pair, scene, solver_params, params, /*replay=*/true);
  const int nm = pair.manipulatorDof(), nc = pair.cameraDof();

  // The recorded commands by (cycle, arm).
  std::map<std::pair<uint64_t, std::string>, RecordedValue> recorded;
  for (const RecordedMessage& m : session.messages("vpsc/joint_commands"))
    recorded.emplace(std::make_pair(m.value.unsignedInteger("cycle"), m.key), m.value);

  std::vector<bag::RecordedStep> steps = session.steps("vpsc-solver");
  std::stable_sort(steps.begin(), steps.end(),
                   [](const bag::RecordedStep& a, const bag::RecordedStep& b) { return a.index < b.index; });
  auto complete = [&](const bag::RecordedStep& s) {
    return std::all_of(s.inputs.begin(), s.inputs.end(),
                       [&](const bag::RecordedStep::Input& in) { return session.sampleOf(in) >= 0; });
  };
  ReplayResult result;
  std::map<std::pair<std::string, std::string>, int64_t> last_fed;  // (topic, key) -> stamp, ns
  bool started = false;
  for (const bag::RecordedStep& s : steps) {
    if (!complete(s)) {
      EXPECT_FALSE(started) << "step " << s.index << " lacks an input in the recording";
      continue;
    }
    started = true;
    for (const bag::RecordedStep::Input& in : s.inputs) {
      int64_t& last = last_fed.try_emplace({in.topic, in.key}, -1).first->second;
      if (last == in.stamp.ns()) continue;  // the cycle holds it already
      feed(cycle, pair, session.message(static_cast<size_t>(session.sampleOf(in))));
      last = in.stamp.ns();
    }
    SolverDecisions d;
    d.cycle = s.index;
    d.stamp = Stamp{s.stamp.sec, s.stamp.nanosec};
    d.dt_s = s.dt_s;
    auto listed = [&](const char* topic, const char* key) {
      return std::any_of(s.inputs.begin(), s.inputs.end(), [&](const bag::RecordedStep::Input& in) {
        return in.topic == topic && in.key == key;
      });
    };
    d.joint_states_fresh =
        listed("vpsc/joint_states", "manipulator") && listed("vpsc/joint_states", "camera_arm");
    d.ee_goal_fresh = listed("vpsc/ee_goal", "");
    d.viewpoint_goal_fresh = listed("vpsc/viewpoint_goal", "");
    d.resync = (s.events & 4u) != 0;  // STEP_RESYNC (idl/vpsc_msgs.idl)
    d.evaluation_limit = s.evaluation_limit;
    const SolverCycleOutput& out = cycle.run(d);
    ++result.steps;
    if (!out.has_commands) continue;
    for (const char* arm : {"manipulator", "camera_arm"}) {
      auto it = recorded.find({s.index, arm});
      if (it == recorded.end()) {
        ++result.not_recorded;
        continue;
      }
      ++result.compared;
      const bool manipulator = std::string(arm) == "manipulator";
      const Eigen::VectorXd q = manipulator ? out.command_rad.head(nm) : out.command_rad.tail(nc);
      const Eigen::VectorXd v = manipulator ? out.velocity_rad_s.head(nm) : out.velocity_rad_s.tail(nc);
      const std::vector<double> rq = it->second.numbers("position"), rv = it->second.numbers("velocity");
      bool same = rq.size() == static_cast<size_t>(q.size()) && rv.size() == static_cast<size_t>(v.size());
      for (Eigen::Index j = 0; same && j < q.size(); ++j)
        same = bitwiseEqual(q[j], rq[j]) && bitwiseEqual(v[j], rv[j]);
      if (!same && result.different++ == 0) {
        result.first_difference = "cycle " + std::to_string(s.index) + " " + arm;
      }
    }
  }
  return result;
}

TEST(SolverReplay, ReproducesTheRecordedJointCommandsBitForBit) {
  const RecordedSession session(test::dataPath("bags/box_session.mcap"));
  const ReplayResult r = replay(session);
  EXPECT_EQ(r.different, 0u) << "first: " << r.first_difference;
  EXPECT_EQ(r.not_recorded, 0u);
  EXPECT_EQ(r.steps, session.steps("vpsc-solver").size());
  // Every recorded command of a replayed cycle was compared: two arms per cycle.
  EXPECT_EQ(r.compared, session.messages("vpsc/joint_commands").size());
  EXPECT_GT(r.compared, 600u);
}

TEST(SolverReplay, AChangedObjectiveWeightIsDetected) {
  const RecordedSession session(test::dataPath("bags/box_session.mcap"));
  const ReplayResult r = replay(session, [](SolverParams& p) {
    for (ObjectiveSettings& o : p.objectives) {
      if (o.name == "ee_position") o.weight = 10.0;
    }
  });
  EXPECT_GT(r.compared, 600u);             // the replay ran ...
  EXPECT_GT(r.different, r.compared / 2);  // ... and its commands differ
}

}  // namespace
}  // namespace vpsc
