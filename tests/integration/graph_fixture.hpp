// The integration tests' harness: the real component executables as child processes on a private DDS domain
// (loopback-only config, domain from the test's pid), a test-side participant that reads the graph's topics,
// and waits on conditions (matched endpoints, samples) with generous timeouts -- never on sleeps alone.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "arms.hpp"
#include "dds.hpp"
#include "node.hpp"
#include "process.hpp"
#include "vpsc/dual_arm.hpp"

namespace vpsc::test {

inline const std::string kBinDir = VPSC_BIN_DIR;
inline const std::string kParamsDir = VPSC_PARAMS_DIR;
inline const std::string kTestData = VPSC_TEST_DATA_DIR;
inline const std::string kSourceDir = VPSC_SOURCE_DIR;

/// Sets the private domain and loopback config in this process's environment (before any participant) and
/// keeps the children and their logs.
class Graph {
 public:
  explicit Graph(const std::string& name) {
    // Separate from other test processes on this host, and from other runs of this suite at the same time.
    domain_ = std::to_string(10 + getpid() % 140);
    uri_ = "file://" + kParamsDir + "/dds/loopback.xml";
    setenv("VPSC_DOMAIN_ID", domain_.c_str(), 1);
    setenv("CYCLONEDDS_URI", uri_.c_str(), 1);
    log_dir_ =
        std::filesystem::temp_directory_path().string() + "/vpsc-it-" + name + "-" + std::to_string(getpid());
    std::filesystem::create_directories(log_dir_);
  }
  ~Graph() {
    for (auto& [name, p] : children_) p->stop(3.0);
    // Logs are kept for a failed test (the failure messages name the folder).
    if (!::testing::Test::HasFailure()) {
      std::error_code ignored;
      std::filesystem::remove_all(log_dir_, ignored);
    }
  }
  std::vector<std::string> env() const { return {"VPSC_DOMAIN_ID=" + domain_, "CYCLONEDDS_URI=" + uri_}; }
  const std::string& logDir() const { return log_dir_; }
  const std::string& domain() const { return domain_; }

  /// Starts build/components/vpsc-NAME --params PARAMS (default params/nodes/NAME.yaml) plus extra args.
  node::ChildProcess& start(const std::string& name, std::vector<std::string> args = {},
                            std::string params = "") {
    if (params.empty()) params = kParamsDir + "/nodes/" + name + ".yaml";
    args.insert(args.begin(), {"--params", params});
    auto p = std::make_unique<node::ChildProcess>(
        kBinDir + "/vpsc-" + name, args, env(),
        log_dir_ + "/" + name + "-" + std::to_string(++starts_) + ".log");
    node::ChildProcess& ref = *p;
    children_[name] = std::move(p);
    return ref;
  }
  node::ChildProcess& child(const std::string& name) { return *children_.at(name); }
  std::string log(const std::string& name) { return node::readFile(children_.at(name)->logFile()); }

 private:
  std::string domain_, uri_, log_dir_;
  int starts_ = 0;
  std::map<std::string, std::unique_ptr<node::ChildProcess>> children_;
};

/// Polls `step` (which takes what arrived) every 5 ms until `done` or the timeout; false on timeout.
inline bool waitFor(const std::function<void()>& step, const std::function<bool()>& done, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    step();
    if (done()) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

/// The graph's state as the test sees it, refreshed by poll().
struct Observer {
  explicit Observer(const RobotPair& robot_pair)
      : pair(robot_pair),
        measured(robot_pair),
        joint_states(participant, dds::topics::kJointStates),
        // Deep: the control stream keeps one sample per arm, so a test descheduled for a cycle (a busy
        // machine) would find a command overwritten by the next and see two cycles' motion as one step.
        commands(participant, dds::topics::kJointCommands, nullptr, /*keep_last=*/256),
        goals(participant, dds::topics::kEeGoal),
        visibility(participant, dds::topics::kVisibility),
        status(participant, dds::topics::kComponentStatus),
        solver_status(participant, dds::topics::kSolverStatus),
        command_theta(robot_pair.startConfiguration()) {}

  void poll() {
    std::string error;
    joint_states.take([&](const vpsc_msgs_JointState& m, const dds_sample_info_t&) {
      if (measured.add(m, &error)) ++joint_state_count;
    });
    commands.take([&](const vpsc_msgs_JointCommand& m, const dds_sample_info_t&) {
      const int arm = node::armFromKey(m.arm);
      Eigen::VectorXd q;
      if (arm < 0 || !node::readJoints(pair, arm, m.name, m.position, &q, &error)) return;
      command_theta.segment(arm == kManipulator ? 0 : pair.manipulatorDof(), q.size()) = q;
      ++command_count;
      if (on_command) on_command(arm, q);
    });
    goals.take([&](const vpsc_msgs_EndEffectorGoal& m, const dds_sample_info_t&) {
      goal_W = node::positionOf(m.pose);
      ++goal_count;
    });
    visibility.take([&](const vpsc_msgs_Visibility& m, const dds_sample_info_t&) {
      visible = m.visible;
      blocker = m.blocker;
      ++visibility_count;
      if (on_visibility) on_visibility(m.visible, m.blocker);
    });
    solver_status.take([&](const vpsc_msgs_SolverStatus& m, const dds_sample_info_t&) {
      solver_state = m.state;
      solver_message = m.message;
      ++solver_status_count;
    });
    status.take([&](const vpsc_msgs_ComponentStatus& m, const dds_sample_info_t&) {
      status_message[m.component_name] = m.message;
      status_cycles[m.component_name] = m.cycles;
    });
  }

  const RobotPair& pair;
  dds::Participant participant;
  node::JointStateCache measured;
  dds::Reader<vpsc_msgs_JointState> joint_states;
  dds::Reader<vpsc_msgs_JointCommand> commands;
  dds::Reader<vpsc_msgs_EndEffectorGoal> goals;
  dds::Reader<vpsc_msgs_Visibility> visibility;
  dds::Reader<vpsc_msgs_ComponentStatus> status;
  dds::Reader<vpsc_msgs_SolverStatus> solver_status;
  vpsc_msgs_SolverState solver_state = vpsc_msgs_SOLVER_WAITING;
  std::string solver_message;
  long solver_status_count = 0;
  long joint_state_count = 0, command_count = 0, goal_count = 0, visibility_count = 0;
  Eigen::VectorXd command_theta;
  Eigen::Vector3d goal_W = Eigen::Vector3d::Zero();
  bool visible = false;
  std::string blocker;
  std::map<std::string, std::string> status_message;
  std::map<std::string, unsigned long long> status_cycles;
  std::function<void(int, const Eigen::VectorXd&)> on_command;
  std::function<void(bool, const std::string&)> on_visibility;
};

inline const std::vector<std::string> kCore = {"robot-sim", "safety-gate", "solver",
                                               "arbiter",   "visibility",  "input-mapper"};

/// A copy of the shipped params/nodes/NODE.yaml written to dir/FILE (returned): its "../" paths (pair, scene)
/// made absolute, as the copy lives elsewhere, and every line whose key (after its indentation) is an
/// override's first replaced by the override's second, a whole line.
inline std::string writeNodeParams(const std::string& dir, const std::string& node, const std::string& file,
                                   const std::vector<std::pair<std::string, std::string>>& overrides = {}) {
  const std::string path = dir + "/" + file;
  std::ifstream in(kParamsDir + "/nodes/" + node + ".yaml");
  std::ofstream out(path);
  for (std::string line; std::getline(in, line);) {
    const std::string key = line.substr(std::min(line.size(), line.find_first_not_of(' ')));
    if (key.rfind("pair:", 0) == 0 || key.rfind("scene:", 0) == 0) {
      const size_t up = line.find("../");
      if (up != std::string::npos) line.replace(up, 3, kParamsDir + "/");
    }
    for (const auto& [name, replacement] : overrides) {
      if (key.rfind(name + ":", 0) == 0) line = replacement;
    }
    out << line << "\n";
  }
  return path;
}

/// The shipped vpsc-visibility params (UR5 + Sawyer in the box scene, paths made absolute) with the marker
/// backend, written into `dir`; returns the file's path. Without arm_occlusion the backend judges the
/// images alone (synthetic images of a marker without a robot).
inline std::string writeMarkerVisibilityParams(const std::string& dir, bool arm_occlusion) {
  std::vector<std::pair<std::string, std::string>> overrides = {{"backend", "backend: marker"}};
  if (!arm_occlusion) overrides.emplace_back("arm_occlusion", "  arm_occlusion: false");
  return writeNodeParams(dir, "visibility", "visibility-marker.yaml", overrides);
}

/// What vpsc-safety-gate promises on vpsc/safe_joint_commands, checked on what arrives (any received pair
/// counts, so samples the test's reader misses cannot hide a violation): within the joint limits; no joint
/// faster than its velocity limit (x 1.05, the gate's tolerance) between any two commands at least one gate
/// tick apart in the gate's own time (the stamps; within one tick, one tick's worth); the gate's own brakes
/// and holds (cycle 0) slowing no joint faster than the acceleration limit from the command before (beyond
/// the 0.1 rad/s the gate always allows at once); every command able to stop before the joint limits
/// braking from the velocity it was sent with.
struct SafeCommandChecker {
  static constexpr double kTickS = 0.004;                 // rate_hz 250 in params/nodes/safety-gate.yaml
  static constexpr double kAccelerationLimit = 40.0;      // acceleration_limit_rad_s2 there
  static constexpr double kVelocityChangeTolerance = 0.1;  // velocity_change_tolerance_rad_s there
  explicit SafeCommandChecker(const RobotPair& robot_pair) : pair(robot_pair) {}

  void add(const vpsc_msgs_JointCommand& m) {
    const int arm = node::armFromKey(m.arm);
    Eigen::VectorXd q, v;
    std::string error;
    if (arm < 0 || !node::readJoints(pair, arm, m.name, m.position, &q, &error) ||
        m.velocity._length != q.size()) {
      fail("unreadable safe command");
      return;
    }
    v = Eigen::Map<const Eigen::VectorXd>(m.velocity._buffer, m.velocity._length);
    const double t = node::toSeconds(m.header.stamp);
    const RobotModel& model = arm == kManipulator ? pair.manipulator.model : pair.camera_arm.model;
    ++count;
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      const JointInfo& joint = model.joints()[size_t(j)];
      if (q[j] < joint.lower - 1e-9 || q[j] > joint.upper + 1e-9) fail(joint.name + " beyond its limits");
      // Where it stops braking from the velocity it was sent with (the tolerance dropped at once).
      const double excess = std::max(0.0, std::abs(v[j]) - kVelocityChangeTolerance);
      const double stop = q[j] + std::copysign(excess * excess / (2.0 * kAccelerationLimit), v[j]);
      if (stop < joint.lower - 1e-6 || stop > joint.upper + 1e-6) {
        std::ostringstream w;
        w << node::armKey(arm) << " " << joint.name << " at " << q[j] << " rad moving " << v[j]
          << " rad/s cannot stop before its limit";
        fail(w.str());
      }
    }
    auto& history = sent[arm];
    while (!history.empty() && t - history.front().t > 0.5) history.pop_front();
    for (const Sent& h : history) {
      const double span = std::max(t - h.t, kTickS);
      for (Eigen::Index j = 0; j < q.size(); ++j) {
        const double ratio = std::abs(q[j] - h.q[j]) / (model.joints()[size_t(j)].max_velocity * span);
        worst_velocity_ratio = std::max(worst_velocity_ratio, ratio);
        if (ratio > 1.05 * (1.0 + 1e-6) + 1e-6) {
          std::ostringstream w;
          w << node::armKey(arm) << " " << model.joints()[size_t(j)].name << " moved "
            << std::abs(q[j] - h.q[j]) << " rad in " << span << " s of the gate's time";
          fail(w.str());
        }
      }
    }
    if (!history.empty() && m.cycle == 0) {
      const Sent& p = history.back();
      const double dt = t - p.t;
      if (dt > 0.0 && dt <= 1.5 * kTickS) {  // consecutive: a brake or hold after a command or another brake
        for (Eigen::Index j = 0; j < q.size(); ++j) {
          // Beyond the velocity change the gate always allows (0.1 rad/s at once, e.g. the last of a speed
          // at a joint limit).
          const double change = std::abs(v[j] - p.v[j]);
          const double allowed = kAccelerationLimit * dt + kVelocityChangeTolerance;
          worst_brake_fraction = std::max(worst_brake_fraction, change / allowed);
          if (change > 1.01 * allowed + 1e-6) fail("a brake beyond the acceleration limit");
        }
      }
    }
    history.push_back({t, q, v, m.cycle});
  }
  void fail(const std::string& what) {
    if (failures.size() < 6) failures.push_back(what);
    ++failure_count;
  }
  std::string report() const {
    std::string s;
    for (const auto& f : failures) s += "  " + f + "\n";
    return s;
  }

  struct Sent {
    double t;
    Eigen::VectorXd q, v;
    unsigned long long cycle;
  };
  const RobotPair& pair;
  std::deque<Sent> sent[2];
  long count = 0, failure_count = 0;
  double worst_velocity_ratio = 0.0;
  /// The largest brake step's velocity change as a fraction of what the limit allows (a * dt + 0.1 rad/s).
  double worst_brake_fraction = 0.0;
  std::vector<std::string> failures;
};

inline RobotPair ur5Pair() {
  return RobotPair::loadFile(kParamsDir + "/pairs/ur5_sawyer.yaml");
}

/// Starts the core components and waits until the test's readers are matched with their writers and commands
/// flow to the arms.
inline void startCore(Graph& g, Observer& o) {
  for (const std::string& c : kCore) g.start(c);
  const bool matched = waitFor([&] { o.poll(); },
                               [&] {
                                 return o.joint_states.matchedWriters() > 0 &&
                                        o.commands.matchedWriters() > 0 && o.goals.matchedWriters() > 0 &&
                                        o.visibility.matchedWriters() > 0;
                               },
                               60.0);
  ASSERT_TRUE(matched) << "the components' writers were not discovered within 60 s; logs in " << g.logDir();
  const bool up = waitFor([&] { o.poll(); }, [&] { return o.command_count > 0 && o.goal_count > 0; }, 60.0);
  ASSERT_TRUE(up) << "no joint commands within 60 s; logs in " << g.logDir();
}

inline Eigen::Isometry3d eePose(const RobotPair& pair, const Eigen::VectorXd& theta) {
  DualArmKinematics kin(pair);
  kin.update(theta);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = kin.R_W_tip;
  X.translation() = kin.p_W_tip;
  return X;
}

}  // namespace vpsc::test
