// Operator scenarios (components/input/scenario.*): a scenario played again and again (vpsc-operator-sim
// --loop: the soak run) must be a closed loop -- the hands end where they started, and the motion made while
// the clutch is held adds up to nothing -- or the manipulator's goal wanders a little further every play.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "scenario.hpp"
#include "vpsc/input_mapping.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {
namespace {

const std::string kParamsDir = VPSC_PARAMS_DIR;
const std::string kTestData = VPSC_TEST_DATA_DIR;

/// Where one play of the scenario leaves the manipulator's goal, relative to where it started: the
/// scenario sampled at its rate_hz as vpsc-operator-sim plays it (the last key frame included) into the real
/// InputMapper, with the camera fixed (optical frame = world), from an identity goal. (With the camera
/// turning between a move and its undoing, the real goal can still wander:
/// docs/reliability.md#soak-run-launch-scriptssoaksh.)
struct PlayResult {
  Eigen::Vector3d goal_displacement_m = Eigen::Vector3d::Zero();  ///< in the camera's optical frame
  double goal_rotation_rad = 0.0;
  bool exploration_at_end = false;
};

PlayResult playOnce(const input::Scenario& s) {
  InputMapper mapper({});
  mapper.reset(EeGoal{});
  const double dt_s = 1.0 / s.rate_hz;
  const long samples = std::lround(std::floor(s.duration() / dt_s));
  MapperOutput out;
  for (long i = 0; i <= samples + 1; ++i) {
    const double t_s = std::min(double(i) * dt_s, s.duration());
    const input::KeyFrame f = input::scenarioAt(s, t_s);
    MapperInput in;
    in.time_s = double(i) * dt_s;
    for (int h = 0; h < 2; ++h) {
      in.controllers[h].tracking_valid = f.hands[h].tracked;
      in.controllers[h].position_T = f.hands[h].position_T;
      in.controllers[h].orientation_T = f.hands[h].orientation_T;
      in.controllers[h].buttons = f.buttons[h];
    }
    out = mapper.update(in);
  }
  PlayResult r;
  r.goal_displacement_m = out.goal.position_W;
  r.goal_rotation_rad = out.goal.orientation_W.angularDistance(Eigen::Quaterniond::Identity());
  r.exploration_at_end = out.exploration;
  return r;
}

input::Scenario load(const std::string& path) {
  return input::loadScenario(YamlMap::loadFile(path));
}

std::string mm(const Eigen::Vector3d& v_m) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << "[" << 1e3 * v_m.x() << ", " << 1e3 * v_m.y() << ", "
     << 1e3 * v_m.z() << "] mm";
  return os.str();
}

// The soak's scenario (launch-scripts/soak.sh, --scenario's default).
const std::string kSoakScenario = kParamsDir + "/scenarios/box_loop.yaml";

TEST(Scenario, TheSoaksScenarioIsAClosedLoop) {
  const input::Scenario s = load(kSoakScenario);
  const PlayResult r = playOnce(s);
  EXPECT_LT(r.goal_displacement_m.norm(), 1e-6)
      << kSoakScenario << ": one play moves the goal by " << mm(r.goal_displacement_m)
      << " (optical frame): the hand's motion with the clutch held does not add up to nothing";
  EXPECT_LT(r.goal_rotation_rad, 1e-6) << kSoakScenario << ": one play turns the goal";
  EXPECT_FALSE(r.exploration_at_end) << kSoakScenario
                                     << ": exploration is left on (an odd number of presses)";
  // The next play starts where this one ended: no jump of either hand, the buttons as they started.
  const input::KeyFrame first = input::scenarioAt(s, 0.0), last = input::scenarioAt(s, s.duration());
  for (int h = 0; h < 2; ++h) {
    const char* hand = h == 0 ? "right" : "left";
    EXPECT_LT((last.hands[h].position_T - first.hands[h].position_T).norm(), 1e-9)
        << kSoakScenario << ": the " << hand << " hand ends at " << mm(last.hands[h].position_T)
        << ", not where it started, " << mm(first.hands[h].position_T);
    EXPECT_LT(last.hands[h].orientation_T.angularDistance(first.hands[h].orientation_T), 1e-9)
        << kSoakScenario << ": the " << hand << " hand ends turned from where it started";
    EXPECT_EQ(last.buttons[h], first.buttons[h]) << kSoakScenario << ": the " << hand << " buttons";
  }
}

// The check can fail: a scenario that reaches 10 cm to the right and stops (not meant to loop) is seen as
// open by exactly that much.
TEST(Scenario, AnOpenScenarioIsSeenAsOpen) {
  const PlayResult r = playOnce(load(kTestData + "/scenarios/reach_right.yaml"));
  EXPECT_NEAR(r.goal_displacement_m.x(), 0.10, 1e-9);
  EXPECT_NEAR(r.goal_displacement_m.tail<2>().norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace vpsc
