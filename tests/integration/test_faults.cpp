// Fault injection: the whole graph runs a looping operator scenario with a recorder and the monitor; each
// component in turn is killed (SIGKILL, no goodbye) mid-run. The commands to the arms never jump and the arms
// stay within their limits and out of collision; every other process keeps running; the monitor reports the
// lost heartbeat; restarting the component resumes operation. Then the recorder itself is killed: what it
// had written is readable and holds the whole faulty run up to its flush interval before the kill.
#include <csignal>
#include <cmath>
#include <random>
#include <sstream>

#include "bag_file.hpp"
#include "graph_fixture.hpp"

namespace vpsc::test {
namespace {

/// What the arms get and say, plus the gate's and the solver's state.
struct FaultObserver {
  explicit FaultObserver(const RobotPair& robot_pair)
      : pair(robot_pair),
        safe(participant, dds::topics::kSafeJointCommands, nullptr, /*keep_last=*/256),  // bursts of released commands
        joint_states(participant, dds::topics::kJointStates),
        safety(participant, dds::topics::kSafetyStatus),
        solver(participant, dds::topics::kSolverStatus) {}

  void poll() {
    std::string error;
    // The arms first: a command is judged against where the arm is by then.
    joint_states.take([&](const vpsc_msgs_JointState& m, const dds_sample_info_t&) {
      const int arm = node::armFromKey(m.arm);
      if (arm < 0) return;
      measured[arm] = Eigen::Map<const Eigen::VectorXd>(m.position._buffer, m.position._length);
      const RobotModel& model = arm == kManipulator ? pair.manipulator.model : pair.camera_arm.model;
      for (uint32_t i = 0; i < m.position._length && i < model.joints().size(); ++i) {
        const JointInfo& j = model.joints()[i];
        if (m.position._buffer[i] < j.lower - 1e-9 || m.position._buffer[i] > j.upper + 1e-9) ++out_of_limits;
      }
    });
    safe.take([&](const vpsc_msgs_JointCommand& m, const dds_sample_info_t&) {
      checker.add(m);
      const int arm = node::armFromKey(m.arm);
      Eigen::VectorXd q;
      if (arm < 0 || !node::readJoints(pair, arm, m.name, m.position, &q, &error)) {
        ++unreadable;
        return;
      }
      if (last[arm].size() == q.size() && !judging_paused) {
        const RobotModel& model = arm == kManipulator ? pair.manipulator.model : pair.camera_arm.model;
        // A jump: some joint beyond the largest step the gate can ever allow (its velocity limit x 1.05 x
        // the longest step, 16 ms) from the previous command, and not to where the arm already is (a
        // command to where the arm is -- the gate holding a restarted simulator where it came up -- moves
        // nothing).
        bool beyond = false, at_arm = measured[arm].size() == q.size();
        for (Eigen::Index j = 0; j < q.size(); ++j) {
          const double allowed = kLongestStepS * 1.05 * model.joints()[size_t(j)].max_velocity + 1e-9;
          beyond = beyond || std::abs(q[j] - last[arm][j]) > allowed;
          at_arm = at_arm && std::abs(q[j] - measured[arm][j]) <= allowed;
        }
        const double step = (q - last[arm]).cwiseAbs().maxCoeff();
        max_step = std::max(max_step, step);
        if (beyond && !at_arm && ++jumps == 1) {
          std::ostringstream os;
          os << phase << ": " << node::armKey(arm) << " step " << step << " rad, cycle " << m.cycle;
          first_jump = os.str();
        }
      }
      last[arm] = q;
      if (m.cycle != 0) ++forwarded;  // the solver's, passed by the gate (its own holds have cycle 0)
    });
    safety.take([&](const vpsc_msgs_SafetyStatus& s, const dds_sample_info_t&) {
      latched = s.latched;
      if (s.latched && !ever_latched) latch_reason = s.last_reason;
      ever_latched = ever_latched || s.latched;
      safety_status = s;
    });
    solver.take([&](const vpsc_msgs_SolverStatus& s, const dds_sample_info_t&) {
      solving = s.state == vpsc_msgs_SOLVER_CONVERGED || s.state == vpsc_msgs_SOLVER_BUDGET_EXHAUSTED;
    });
  }

  /// The gate's longest command step (max_step_time_s in params/nodes/safety-gate.yaml).
  static constexpr double kLongestStepS = 0.016;
  /// Refusals that count toward the gate's latch (content faults), from its latest status.
  unsigned long long contentRefusals() const {
    const vpsc_msgs_SafetyRefusalCounts& r = safety_status.refusals;
    return r.not_finite + r.malformed + r.wrong_size + r.joint_limit + r.velocity + r.acceleration +
           r.cannot_stop + r.collision;
  }

  const RobotPair& pair;
  SafeCommandChecker checker{pair};
  vpsc_msgs_SafetyStatus safety_status{};
  bool ever_latched = false;
  std::string latch_reason;
  dds::Participant participant;
  dds::Reader<vpsc_msgs_JointCommand> safe;
  dds::Reader<vpsc_msgs_JointState> joint_states;
  dds::Reader<vpsc_msgs_SafetyStatus> safety;
  dds::Reader<vpsc_msgs_SolverStatus> solver;
  Eigen::VectorXd last[2], measured[2];
  long forwarded = 0, jumps = 0, unreadable = 0, out_of_limits = 0;
  double max_step = 0.0;
  bool latched = false, solving = false;
  std::string phase = "start", first_jump;
  /// While a restarted simulator comes up somewhere else (see the test): no jump judged.
  bool judging_paused = false;
};

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

TEST(Faults, EveryComponentKilledInTurnTheArmsHoldSafelyAndARestartResumes) {
  const RobotPair pair = ur5Pair();
  Graph g("faults");
  FaultObserver o(pair);
  const std::string recording = g.logDir() + "/faults.mcap";
  node::ChildProcess recorder(kBinDir + "/vpsc-bag",
                              {"record", "-o", recording, "--quiet", "--flush-interval", "0.5"}, g.env(),
                              g.logDir() + "/recorder.log");
  for (const std::string& c : kCore) g.start(c);
  g.start("monitor", {"--quiet", "--summary", g.logDir() + "/summary.yaml"});
  const std::string scenario = kParamsDir + "/scenarios/box_demo.yaml";
  g.start("operator-sim", {"--loop"}, scenario);
  auto resumed = [&](const char* what) {
    // Operation: the solver solving and its commands reaching the arms through the gate.
    const long before = o.forwarded;
    const bool ok = waitFor([&] { o.poll(); }, [&] { return o.solving && o.forwarded > before + 200; }, 40.0);
    EXPECT_TRUE(ok) << "no operation " << what << "; logs in " << g.logDir();
    return ok;
  };
  ASSERT_TRUE(resumed("at the start"));

  const std::vector<std::string> victims = {"input-mapper", "visibility",   "arbiter",  "solver",
                                            "safety-gate",  "operator-sim", "robot-sim"};
  for (const std::string& victim : victims) {
    SCOPED_TRACE("killed: " + victim);
    o.phase = "killed " + victim;
    g.child(victim).kill();
    const auto killed = std::chrono::steady_clock::now();
    // Four heartbeat periods: the monitor reports the loss after three.
    waitFor([&] { o.poll(); }, [&] { return secondsSince(killed) > 4.0; }, 10.0);
    for (const std::string& other : victims) {
      if (other != victim) {
        EXPECT_TRUE(g.child(other).running()) << "vpsc-" << other << " died too";
      }
    }
    EXPECT_TRUE(g.child("monitor").running());
    EXPECT_TRUE(recorder.running());
    EXPECT_NE(g.log("monitor").find("vpsc-" + victim + " LOST: no heartbeat"), std::string::npos)
        << g.log("monitor");
    if (victim == "safety-gate") {
      // A restarted gate knows nothing of the old one's commands: it starts from the arms as measured --
      // held by their drivers since the old one stopped -- and its first command moves at most one step from
      // there. Judged against the old gate's last command seen here instead, with the latest joint-state
      // sample of a later poll (the arm already following the new gate) as the only excuse, that first
      // command could read as a jump ("killed safety-gate: camera_arm step 0.0647 rad, cycle 482"). The
      // arms have not moved since the kill, so where they are now is what the first command is judged from.
      o.poll();
      for (int arm = 0; arm < 2; ++arm) o.last[arm] = o.measured[arm];
    }
    if (victim == "operator-sim") {
      g.start(victim, {"--loop"}, scenario);
    } else {
      g.start(victim);
    }
    if (victim == "robot-sim") {
      // The restarted simulator starts at the scene's configuration, far from where the gate held the arms
      // (real arms do not move while their driver restarts; this one teleports): the gate must not drive
      // them back but hold them there, latched, until a reset. Until the gate has seen the arms' new place,
      // its holds are for the old one -- a step the simulator's teleport made, not the gate -- so the jump
      // judging pauses from the restart to the reset.
      o.judging_paused = true;
      ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return o.latched; }, 20.0))
          << "the gate did not latch on the arms' jump; logs in " << g.logDir();
      node::ChildProcess reset(kBinDir + "/vpsc-safety-gate",
                               {"--send-reset", "--by", "test", "--timeout", "20"}, g.env(),
                               g.logDir() + "/reset.log");
      ASSERT_TRUE(reset.waitExit(30.0));
      EXPECT_EQ(reset.exitCode(), 0) << node::readFile(reset.logFile());
      o.poll();
      o.last[0].resize(0);
      o.last[1].resize(0);
      o.judging_paused = false;
    }
    ASSERT_TRUE(resumed(("after restarting " + victim).c_str()));
    // The monitor hears the restarted component's 1 Hz heartbeat in its own time (on a busy machine after
    // operation has resumed): wait for it.
    EXPECT_TRUE(waitFor([&] { o.poll(); },
                        [&] { return g.log("monitor").find("vpsc-" + victim + " back") != std::string::npos; },
                        10.0))
        << g.log("monitor");
  }

  // The recorder, last: everything it had written is readable, the faulty run included.
  waitFor([&] { o.poll(); }, [&] { return false; }, 1.0);
  recorder.kill();
  const int64_t killed_ns = dds_time();
  const bag::BagFile bag(recording);
  ASSERT_FALSE(bag.file().messages.empty());
  uint64_t newest_ns = 0;
  std::map<std::string, long> per_topic;
  for (const auto& m : bag.file().messages) {
    newest_ns = std::max(newest_ns, m.log_time_ns);
    ++per_topic[bag.file().channels.at(m.channel_id).topic];
  }
  const double lost_s = 1e-9 * double(killed_ns - int64_t(newest_ns));
  EXPECT_LT(lost_s, 0.5 + 0.5) << "more than the flush interval (0.5 s) lost at the kill";
  for (const char* topic : {"vpsc/joint_states", "vpsc/joint_commands", "vpsc/safe_joint_commands",
                            "vpsc/safety_status", "vpsc/component_status"}) {
    EXPECT_GT(per_topic[topic], 0) << topic << " not in the recording";
  }
  std::printf("recording: %zu messages, the newest %.2f s before the recorder's kill\n",
              bag.file().messages.size(), lost_s);

  // Throughout: no jump in the commands to the arms, the arms within their limits and never in contact.
  o.poll();
  std::printf("largest step between consecutive commands to the arms: %.4f rad (jumps: %ld)\n", o.max_step,
              o.jumps);
  EXPECT_EQ(o.jumps, 0) << "largest step " << o.max_step << " rad; the first: " << o.first_jump;
  EXPECT_EQ(o.unreadable, 0);
  EXPECT_EQ(o.out_of_limits, 0);
  g.child("monitor").stop(5.0);
  const std::string summary = node::readFile(g.logDir() + "/summary.yaml");
  EXPECT_NE(summary.find("\ncollisions: 0\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("components_lost: 7"), std::string::npos) << summary;
}

TEST(Faults, DeliveryStallsAndABusyMachineHoldAtMostAndNeverLatchTheGate) {
  // Found by review: on a loaded machine a ~40 ms delivery stall latched the gate during the demo (its
  // keep-last-1 reader lost three commands, the step over the gap read as a false velocity, the next correct
  // command as an impossible deceleration). Here the demo's operator loops while two busy processes compete
  // for the cores and the solver or the gate itself is stopped (SIGSTOP) for 40-100 ms again and again.
  const RobotPair pair = ur5Pair();
  Graph g("stalls");
  FaultObserver o(pair);
  std::vector<std::unique_ptr<node::ChildProcess>> busy;
  for (int i = 0; i < 2; ++i) {
    busy.push_back(std::make_unique<node::ChildProcess>("/bin/sh", std::vector<std::string>{"-c", "while :; do :; done"},
                                                        std::vector<std::string>{},
                                                        g.logDir() + "/busy-" + std::to_string(i) + ".log"));
  }
  for (const std::string& c : kCore) g.start(c);
  g.start("monitor", {"--quiet", "--summary", g.logDir() + "/summary.yaml"});
  g.start("operator-sim", {"--loop"}, kParamsDir + "/scenarios/box_demo.yaml");
  const long start_forwarded = o.forwarded;
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return o.solving && o.forwarded > start_forwarded + 200; }, 60.0))
      << "no operation at the start; logs in " << g.logDir();
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> pause_s(0.3, 0.9), stall_s(0.04, 0.1);
  int stalls = 0;
  const auto begin = std::chrono::steady_clock::now();
  const long before = o.forwarded;
  while (secondsSince(begin) < 25.0) {
    const double wait = pause_s(rng);
    waitFor([&] { o.poll(); }, [&] { return false; }, wait);
    node::ChildProcess& victim = g.child(stalls % 2 ? "safety-gate" : "solver");
    victim.signal(SIGSTOP);
    std::this_thread::sleep_for(std::chrono::duration<double>(stall_s(rng)));
    victim.signal(SIGCONT);
    ++stalls;
  }
  ASSERT_TRUE(waitFor([&] { o.poll(); }, [&] { return o.solving && o.forwarded > before + 1000; }, 30.0))
      << "operation did not go on through the stalls; logs in " << g.logDir();
  std::printf("%d stalls of 40-100 ms under load: forwarded %llu, refused %llu (content %llu, stale %llu, rejoin %llu), "
              "deferred %llu; worst real-time velocity sent %.3f x the limit, worst brake step %.2f of its allowance\n",
              stalls, (unsigned long long)o.safety_status.forwarded, (unsigned long long)o.safety_status.refused,
              o.contentRefusals(), (unsigned long long)o.safety_status.refusals.stale,
              (unsigned long long)o.safety_status.refusals.rejoin, (unsigned long long)o.safety_status.deferred,
              o.checker.worst_velocity_ratio, o.checker.worst_brake_fraction);
  EXPECT_FALSE(o.ever_latched) << o.latch_reason;
  EXPECT_EQ(o.contentRefusals(), 0u) << o.safety_status.last_reason;
  EXPECT_EQ(o.checker.failure_count, 0) << o.checker.report();
  EXPECT_EQ(o.out_of_limits, 0);
  for (const std::string& c : kCore) EXPECT_TRUE(g.child(c).running()) << "vpsc-" << c << " died";
  g.child("monitor").stop(5.0);
  const std::string summary = node::readFile(g.logDir() + "/summary.yaml");
  EXPECT_NE(summary.find("\ncollisions: 0\n"), std::string::npos) << summary;
}

}  // namespace vpsc::test
