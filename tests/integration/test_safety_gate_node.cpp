// vpsc-safety-gate as a process between a (test-side, crafted) command source and vpsc-robot-sim: bad
// commands -- beyond a joint limit, a jump, into a collision, stale, NaN, for an unknown arm -- are never
// forwarded to vpsc/safe_joint_commands and the simulated arms stay within their limits; the gate says why on
// vpsc/safety_status, latches after repeated violations, and `vpsc-safety-gate --send-reset` clears it.
#include <cmath>

#include "graph_fixture.hpp"
#include "vpsc/collision.hpp"
#include "vpsc/scene.hpp"

namespace vpsc::test {
namespace {

/// The test's side: a writer on the solver's topic, readers on everything the gate and the arms say.
struct GateRig {
  explicit GateRig(const RobotPair& robot_pair)
      : pair(robot_pair),
        measured(robot_pair),
        commands(participant, dds::topics::kJointCommands),
        safe(participant, dds::topics::kSafeJointCommands, nullptr, /*keep_last=*/256),  // bursts of released commands
        safety(participant, dds::topics::kSafetyStatus),
        joint_states(participant, dds::topics::kJointStates),
        second_commands(participant, dds::topics::kJointCommands),
        fake_states(participant, dds::topics::kJointStates),
        builder(robot_pair, kManipulator),
        checker(robot_pair) {}

  void poll() {
    std::string error;
    joint_states.take([&](const vpsc_msgs_JointState& m, const dds_sample_info_t&) {
      if (!measured.add(m, &error)) return;
      const int arm = node::armFromKey(m.arm);
      const RobotModel& model = arm == kManipulator ? pair.manipulator.model : pair.camera_arm.model;
      for (uint32_t i = 0; i < m.position._length; ++i) {
        const JointInfo& j = model.joints()[i];
        if (m.position._buffer[i] < j.lower - 1e-9 || m.position._buffer[i] > j.upper + 1e-9)
          ++arm_out_of_limits;
      }
    });
    safe.take([&](const vpsc_msgs_JointCommand& m, const dds_sample_info_t&) {
      checker.add(m);
      Eigen::VectorXd q;
      const int arm = node::armFromKey(m.arm);
      if (arm < 0 || !node::readJoints(pair, arm, m.name, m.position, &q, &error)) {
        ++unreadable_safe;
        return;
      }
      if (arm != kManipulator) return;
      if (m.cycle != 0) {
        forwarded_cycles.push_back(m.cycle);
      } else {
        ++hold_commands;
      }
      // Never more than one URDF velocity limit's step from the previous safe command (at the hold rate).
      if (last_safe.size() == q.size()) {
        for (Eigen::Index j = 0; j < q.size(); ++j) {
          max_safe_step = std::max(max_safe_step, std::abs(q[j] - last_safe[j]));
        }
      }
      last_safe = q;
    });
    safety.take([&](const vpsc_msgs_SafetyStatus& s, const dds_sample_info_t&) {
      status = s;
      ++status_count;
    });
  }

  /// Sends one manipulator command stamped now (or `stamp_offset_s` off) with cycle number `cycle`.
  void send(const Eigen::VectorXd& q, unsigned long long cycle, double stamp_offset_s = 0.0) {
    sendStamped(commands, q, cycle,
                node::fromNanoseconds(node::toNanoseconds(node::nowStamp()) +
                                      static_cast<long long>(stamp_offset_s * 1e9)));
  }
  /// A smooth stream like the solver's: the k-th command of a stream stamped k periods after its start and
  /// sent then (sleeping until that moment), so that its stamps match its motion whatever this process's
  /// sleeps do.
  void beginStream(double period_s = 0.008) {
    stream_period_s = period_s;
    stream_k = 0;
    stream_wall_ns = node::toNanoseconds(node::nowStamp());
    stream_steady = std::chrono::steady_clock::now();
  }
  void sendPaced(const Eigen::VectorXd& q, unsigned long long cycle) {
    ++stream_k;
    const double at_s = stream_k * stream_period_s;
    std::this_thread::sleep_until(stream_steady + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                      std::chrono::duration<double>(at_s)));
    sendStamped(commands, q, cycle, node::fromNanoseconds(stream_wall_ns + static_cast<long long>(at_s * 1e9)));
  }
  void sendStamped(dds::Writer<vpsc_msgs_JointCommand>& writer, const Eigen::VectorXd& q,
                   unsigned long long cycle, const vpsc_msgs_Time& stamp) {
    writer.write(builder.command(q, Eigen::VectorXd::Zero(q.size()), stamp, stamp, cycle));
  }
  /// Starts vpsc-robot-sim and the gate and waits until the gate holds the simulated arms.
  void startGateBehindSimulator(Graph& g) {
    g.start("robot-sim");
    g.start("safety-gate");
    waitHolding(g);
  }
  /// Waits until the gate streams holds from where it started (no commands yet).
  void waitHolding(const Graph& g) {
    ASSERT_TRUE(waitFor([&] { poll(); },
                        [&] {
                          return measured.complete() && status.initialized && commands.matchedReaders() > 0 &&
                                 second_commands.matchedReaders() > 0 && fake_states.matchedReaders() > 1 &&
                                 safe.matchedWriters() > 0 && hold_commands > 20;
                        },
                        60.0))
        << "the gate did not start from the joint states; logs in " << g.logDir();
  }
  bool wasForwarded(unsigned long long cycle) const {
    return std::find(forwarded_cycles.begin(), forwarded_cycles.end(), cycle) != forwarded_cycles.end();
  }

  const RobotPair& pair;
  dds::Participant participant;
  node::JointStateCache measured;
  dds::Writer<vpsc_msgs_JointCommand> commands;
  dds::Reader<vpsc_msgs_JointCommand> safe;
  dds::Reader<vpsc_msgs_SafetyStatus> safety;
  dds::Reader<vpsc_msgs_JointState> joint_states;
  dds::Writer<vpsc_msgs_JointCommand> second_commands;  ///< another writer on the solver's topic
  dds::Writer<vpsc_msgs_JointState> fake_states;         ///< crafted joint states, next to robot-sim's
  node::JointMessageBuilder builder;
  SafeCommandChecker checker;
  vpsc_msgs_SafetyStatus status{};
  long status_count = 0, hold_commands = 0, unreadable_safe = 0, arm_out_of_limits = 0;
  std::vector<unsigned long long> forwarded_cycles;
  Eigen::VectorXd last_safe;
  double max_safe_step = 0.0;
  double stream_period_s = 0.008;
  int stream_k = 0;
  long long stream_wall_ns = 0;
  std::chrono::steady_clock::time_point stream_steady;
};

void sleepMs(int ms) {
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

}  // namespace

TEST(SafetyGateNode, ForwardsGoodCommandsRefusesCraftedBadOnesLatchesAndResets) {
  const RobotPair pair = ur5Pair();
  const Scene scene = Scene::loadFile(kParamsDir + "/scenes/box.yaml");
  Graph g("safety-gate");
  GateRig rig(pair);
  g.start("robot-sim");
  g.start("safety-gate");
  ASSERT_TRUE(waitFor([&] { rig.poll(); },
                      [&] {
                        return rig.measured.complete() && rig.status.initialized &&
                               rig.commands.matchedReaders() > 0 && rig.safe.matchedWriters() > 0;
                      },
                      60.0))
      << "the gate did not start from the joint states; logs in " << g.logDir();
  const int nm = pair.manipulatorDof();
  const Eigen::VectorXd start = rig.measured.theta();
  Eigen::VectorXd q = start.head(nm);
  // Good commands: the shoulder lift ramps up to 0.4 rad/s at 10 rad/s^2 (lifting the arm off the table),
  // one command per 8 ms.
  unsigned long long cycle = 1;
  double v = 0.0;
  rig.beginStream();
  for (int k = 0; k < 60; ++k, ++cycle) {
    v = std::min(0.4, v + 10.0 * 0.008);
    q[1] -= v * 0.008;
    rig.sendPaced(q, cycle);
    rig.poll();
  }
  ASSERT_TRUE(waitFor([&] { rig.poll(); }, [&] { return rig.wasForwarded(cycle - 1); }, 5.0))
      << "logs in " << g.logDir();
  EXPECT_GE(rig.forwarded_cycles.size(), 55u) << "most of the smooth commands should pass";
  EXPECT_EQ(rig.status.refused, 0u) << rig.status.last_reason;
  // The commands stop: the gate brakes the arm (0.4 rad/s at 40 rad/s^2: 10 ms) and holds it, streaming
  // hold commands itself.
  ASSERT_TRUE(waitFor([&] { rig.poll(); },
                      [&] { return rig.status.holding_manipulator && rig.hold_commands > 20; }, 5.0));
  const Eigen::VectorXd held = rig.last_safe;
  EXPECT_LT((held - q).cwiseAbs().maxCoeff(), 0.01) << "braking from 0.4 rad/s takes 2 mm of joint travel";

  // Crafted bad commands, each continuing from the held configuration (so only its own fault can refuse it).
  struct Bad {
    const char* what;
    Eigen::VectorXd q;
    double stamp_offset_s;
    const char* violation;
  };
  std::vector<Bad> bad;
  Eigen::VectorXd limit = held;
  limit[2] = 3.5;  // elbow beyond +-pi
  bad.push_back({"beyond a joint limit", limit, 0.0, "joint limit"});
  Eigen::VectorXd jump = held;
  jump[0] += 0.3;  // 0.3 rad in one step
  bad.push_back({"a jump", jump, 0.0, "velocity"});
  Eigen::VectorXd nan = held;
  nan[3] = std::nan("");
  bad.push_back({"NaN", nan, 0.0, "not finite"});
  bad.push_back({"stale (stamped 2 s ago)", held, -2.0, "stale"});
  // The gate latches at the third violation within 1 s: 0.6 s apart, each meets its own check.
  for (const Bad& b : bad) {
    const unsigned long long c = ++cycle;
    rig.send(b.q, c, b.stamp_offset_s);
    sleepMs(600);
    rig.poll();
    EXPECT_FALSE(rig.wasForwarded(c)) << b.what << " was forwarded";
    EXPECT_EQ(std::string(rig.status.last_violation), b.violation)
        << b.what << ": " << rig.status.last_reason;
  }
  EXPECT_FALSE(rig.status.latched) << "four violations 0.6 s apart are not three within 1 s";

  // Into a collision: lower the shoulder lift towards the box scene's table at 0.4 rad/s (within every
  // limit). The gate forwards while the arm could still stop clear of the table, then refuses (it could not
  // stop before the contact, or it would be one) and holds; a sender that re-syncs and creeps on from the
  // held configuration is refused at the contact itself.
  DualArmKinematics kin(pair);
  CollisionModel collision(kin, scene);
  Eigen::VectorXd theta = rig.measured.theta();
  theta.head(nm) = held;
  int steps_to_contact = -1;
  for (int k = 1; k < 2000; ++k) {
    theta[1] += 0.4 * 0.008;
    kin.update(theta);
    if (collision.distances(kin).inCollision(0.0)) {
      steps_to_contact = k;
      break;
    }
  }
  ASSERT_GT(steps_to_contact, 0) << "lowering the shoulder never reaches the table";
  q = held;
  v = 0.0;
  const unsigned long long first_towards = cycle + 1;
  rig.beginStream();
  for (bool contact = false; !contact;) {  // the last one touches the table
    v = std::min(0.4, v + 10.0 * 0.008);
    q[1] += v * 0.008;
    theta.head(nm) = q;
    kin.update(theta);
    contact = collision.distances(kin).inCollision(0.0);
    rig.sendPaced(q, ++cycle);
    rig.poll();
  }
  sleepMs(1100);  // the refusals of the approach (up to two) leave the latch window before the next one
  rig.poll();
  EXPECT_TRUE(rig.wasForwarded(first_towards)) << "the first steps towards the table are clear";
  EXPECT_FALSE(rig.wasForwarded(cycle)) << "a colliding command was forwarded";
  const std::string first_refusal = rig.status.last_violation;
  EXPECT_TRUE(first_refusal == "cannot stop" || first_refusal == "collision") << rig.status.last_reason;
  EXPECT_FALSE(rig.status.latched) << rig.status.last_reason;
  // From where the arm is held, one small step straight into the table (within every motion limit): refused
  // as a collision, by the exact geometry.
  Eigen::VectorXd touch = rig.last_safe;
  theta.head(nm) = touch;
  for (int k = 0; k < 200; ++k) {
    kin.update(theta);
    if (collision.distances(kin).inCollision(0.0)) break;
    theta[1] += 1e-4;
  }
  touch = theta.head(nm);
  ASSERT_LT(std::abs(touch[1] - rig.last_safe[1]), 0.006) << "the arm stopped further from the table";
  rig.send(touch, ++cycle);
  sleepMs(600);
  rig.poll();
  EXPECT_FALSE(rig.wasForwarded(cycle)) << "a colliding command was forwarded";
  EXPECT_EQ(std::string(rig.status.last_violation), "collision") << rig.status.last_reason;
  EXPECT_NE(std::string(rig.status.last_reason).find("collides"), std::string::npos)
      << rig.status.last_reason;
  EXPECT_FALSE(rig.status.latched) << rig.status.last_reason;

  // Three fast violations latch the gate: even good commands are refused until a reset.
  // (20 ms apart: the control-stream QoS keeps the latest sample per arm only.)
  rig.poll();
  limit = rig.last_safe;
  limit[2] = 3.5;
  for (int k = 0; k < 3; ++k) {
    rig.send(limit, ++cycle);
    sleepMs(20);
  }
  ASSERT_TRUE(waitFor([&] { rig.poll(); }, [&] { return rig.status.latched; }, 5.0))
      << rig.status.last_reason;
  EXPECT_NE(std::string(rig.status.last_reason).find("latched until a reset"), std::string::npos)
      << rig.status.last_reason;
  sleepMs(300);
  rig.poll();
  const Eigen::VectorXd at_latch = rig.measured.theta().head(nm);
  rig.send(at_latch, ++cycle);
  sleepMs(200);
  rig.poll();
  EXPECT_FALSE(rig.wasForwarded(cycle)) << "a latched gate forwarded a command";

  // A reset restarts from the measured configuration; commands from there pass again.
  node::ChildProcess reset(kBinDir + "/vpsc-safety-gate", {"--send-reset", "--by", "test", "--timeout", "20"},
                           g.env(), g.logDir() + "/send-reset.log");
  ASSERT_TRUE(reset.waitExit(30.0));
  EXPECT_EQ(reset.exitCode(), 0) << node::readFile(reset.logFile());
  ASSERT_TRUE(waitFor([&] { rig.poll(); }, [&] { return !rig.status.latched; }, 5.0));
  rig.poll();
  q = rig.measured.theta().head(nm);
  rig.send(q, ++cycle);
  ASSERT_TRUE(waitFor([&] { rig.poll(); }, [&] { return rig.wasForwarded(cycle); }, 5.0))
      << "no command forwarded after the reset: " << rig.status.last_reason;

  // Throughout: nothing unreadable, no safe step beyond the fastest joint's limit over 16 ms, the arms
  // within their limits, and the simulated arms never in collision.
  EXPECT_EQ(rig.unreadable_safe, 0);
  EXPECT_LT(rig.max_safe_step, 3.2 * 0.016);
  EXPECT_EQ(rig.checker.failure_count, 0) << rig.checker.report();
  EXPECT_EQ(rig.arm_out_of_limits, 0);
  EXPECT_EQ(g.log("robot-sim").find("collision:"), std::string::npos) << g.log("robot-sim");
  EXPECT_NE(g.log("safety-gate").find("reset by 'test'"), std::string::npos) << g.log("safety-gate");
}

TEST(SafetyGateNode, OneBadJointStateSampleIsNotBelievedAndNeverMovesTheArms) {
  // Found by review: one vpsc/joint_states sample with the UR5's shoulder pan 0.4 rad off made the gate jump
  // its hold to it (0.4 rad in 4 ms) and latch; the simulated arm hit the box wall. Here the glitches come
  // from a second joint-state writer next to vpsc-robot-sim (ignored while the simulator is heard); the
  // next test glitches the driver's own stream.
  const RobotPair pair = ur5Pair();
  Graph g("safety-gate-glitch");
  GateRig rig(pair);
  rig.startGateBehindSimulator(g);
  const Eigen::VectorXd held = rig.last_safe;
  Eigen::VectorXd glitch = rig.measured.theta().head(pair.manipulatorDof());
  glitch[0] += 0.4;
  // Five single glitches 50 ms apart, each between the simulator's own samples (one is enough to break an
  // unguarded gate; five make sure the gate's reader sees at least one before the next real sample).
  node::JointMessageBuilder states(pair, kManipulator);
  const long holds_before = rig.hold_commands;
  for (int k = 0; k < 5; ++k) {
    rig.fake_states.write(states.state(glitch, Eigen::VectorXd::Zero(glitch.size()), node::nowStamp()));
    sleepMs(50);
    rig.poll();
  }
  ASSERT_TRUE(waitFor([&] { rig.poll(); },
                      [&] { return rig.status.foreign_joint_states >= 1 && rig.hold_commands > holds_before + 100; },
                      20.0))
      << "the gate did not report the second writer's samples: " << rig.status.last_reason;
  EXPECT_FALSE(rig.status.latched) << rig.status.last_reason;
  EXPECT_LT((rig.last_safe - held).cwiseAbs().maxCoeff(), 1e-9) << "the held arm moved";
  EXPECT_LT(rig.max_safe_step, 1e-9);
  EXPECT_EQ(rig.checker.failure_count, 0) << rig.checker.report();
  EXPECT_EQ(g.log("robot-sim").find("collision:"), std::string::npos) << g.log("robot-sim");
}

TEST(SafetyGateNode, AGlitchInTheDriversOwnJointStatesIsNotBelieved) {
  // The test is the arms' driver (no simulator): joint states of both arms at 125 Hz, one of them with the
  // shoulder pan 0.4 rad off. Not believed (implausible), the hold does not move, no latch.
  const RobotPair pair = ur5Pair();
  const Scene scene = Scene::loadFile(kParamsDir + "/scenes/box.yaml");
  Graph g("safety-gate-driver-glitch");
  GateRig rig(pair);
  g.start("safety-gate");
  const Eigen::VectorXd theta = scene.taskStart(pair);
  node::JointMessageBuilder manipulator(pair, kManipulator), camera(pair, kCameraArm);
  const Eigen::VectorXd zero_m = Eigen::VectorXd::Zero(pair.manipulatorDof());
  const Eigen::VectorXd zero_c = Eigen::VectorXd::Zero(pair.cameraDof());
  auto publish = [&](const Eigen::VectorXd& q_manipulator) {
    rig.fake_states.write(manipulator.state(q_manipulator, zero_m, node::nowStamp()));
    rig.fake_states.write(camera.state(theta.tail(pair.cameraDof()), zero_c, node::nowStamp()));
  };
  ASSERT_TRUE(waitFor(
      [&] {
        publish(theta.head(pair.manipulatorDof()));
        sleepMs(8);
        rig.poll();
      },
      [&] { return rig.status.initialized && rig.hold_commands > 20; }, 60.0))
      << "the gate did not start from the test's joint states; logs in " << g.logDir();
  const Eigen::VectorXd held = rig.last_safe;
  Eigen::VectorXd glitch = theta.head(pair.manipulatorDof());
  glitch[0] += 0.4;
  for (int k = 0; k < 100; ++k) {
    publish(k == 20 ? glitch : Eigen::VectorXd(theta.head(pair.manipulatorDof())));
    sleepMs(8);
    rig.poll();
  }
  ASSERT_TRUE(waitFor([&] { rig.poll(); }, [&] { return rig.status.implausible_joint_states >= 1; }, 10.0))
      << rig.status.last_reason;
  EXPECT_FALSE(rig.status.latched) << rig.status.last_reason;
  EXPECT_LT((rig.last_safe - held).cwiseAbs().maxCoeff(), 1e-9) << "the held arm moved";
  EXPECT_LT(rig.max_safe_step, 1e-9);
  EXPECT_EQ(rig.checker.failure_count, 0) << rig.checker.report();
}

TEST(SafetyGateNode, CommandsStampedFasterThanRealTimeAreSentWithinTheLimitsInRealTime) {
  // Found by review: commands stamped 16 ms apart but sent 2 ms apart each passed the stamp-based check;
  // wrist_3 got 0.22 rad in 8.3 ms (6.7x its limit) with a velocity field of 3.3 rad/s.
  const RobotPair pair = ur5Pair();
  Graph g("safety-gate-fast-stamps");
  GateRig rig(pair);
  rig.startGateBehindSimulator(g);
  Eigen::VectorXd q = rig.last_safe;
  const long long base = node::toNanoseconds(node::nowStamp());
  double v = 0.0;
  unsigned long long cycle = 0;
  for (int k = 1; k <= 40; ++k) {
    v = std::min(3.0, v + 20.0 * 0.016);
    q[5] -= v * 0.016;
    rig.sendStamped(rig.commands, q, ++cycle, node::fromNanoseconds(base + k * 16000000LL));
    sleepMs(2);
    rig.poll();
  }
  ASSERT_TRUE(waitFor([&] { rig.poll(); }, [&] { return rig.status.refusals.stale > 0 && rig.hold_commands > 50; },
                      10.0))
      << rig.status.last_reason;
  EXPECT_GT(rig.forwarded_cycles.size(), 0u);
  EXPECT_EQ(rig.checker.failure_count, 0) << rig.checker.report();
  EXPECT_LE(rig.checker.worst_velocity_ratio, 1.05 + 1e-5);
  EXPECT_FALSE(rig.status.latched) << "stale commands hold, they do not latch: " << rig.status.last_reason;
  std::printf("stamped 16 ms apart, sent 2 ms apart: %zu forwarded, %llu deferred, %llu stale; worst real-time "
              "velocity sent %.3f x the limit\n",
              rig.forwarded_cycles.size(), (unsigned long long)rig.status.deferred,
              (unsigned long long)rig.status.refusals.stale, rig.checker.worst_velocity_ratio);
  EXPECT_EQ(g.log("robot-sim").find("collision:"), std::string::npos) << g.log("robot-sim");
}

TEST(SafetyGateNode, ADriveIntoAJointLimitIsStoppedBeforeItWithinTheAccelerationLimit) {
  // Found by review: a sender driving wrist_3 at 3 rad/s into -2 pi had every command forwarded up to the
  // limit, then the gate's brake stopped dead at it in one 4 ms step (~750 rad/s^2).
  const RobotPair pair = ur5Pair();
  Graph g("safety-gate-limit");
  GateRig rig(pair);
  rig.startGateBehindSimulator(g);
  const double lower = pair.manipulator.model.joints()[5].lower;
  Eigen::VectorXd q = rig.last_safe;
  double v = 0.0;
  unsigned long long cycle = 0;
  rig.beginStream();
  while (q[5] > lower && cycle < 2000) {
    v = std::min(3.0, v + 20.0 * 0.008);
    q[5] = std::max(lower, q[5] - v * 0.008);
    rig.sendPaced(q, ++cycle);
    rig.poll();
  }
  ASSERT_TRUE(waitFor([&] { rig.poll(); }, [&] { return rig.status.holding_manipulator && rig.hold_commands > 50; },
                      10.0));
  EXPECT_GE(rig.status.refusals.cannot_stop, 1u) << rig.status.last_reason;
  EXPECT_GE(rig.last_safe[5], lower);
  EXPECT_EQ(rig.checker.failure_count, 0) << rig.checker.report();
  EXPECT_LE(rig.checker.worst_brake_fraction, 1.01);
  EXPECT_EQ(rig.status.brake_dead_stops, 0u);
  EXPECT_EQ(rig.arm_out_of_limits, 0);
  EXPECT_EQ(g.log("robot-sim").find("collision:"), std::string::npos) << g.log("robot-sim");
  std::printf("drive into -2 pi at 3 rad/s: stopped at %.4f rad (limit %.4f), worst brake step %.2f of its allowance, worst "
              "real-time velocity %.3f x the limit\n",
              rig.last_safe[5], lower, rig.checker.worst_brake_fraction, rig.checker.worst_velocity_ratio);
}

TEST(SafetyGateNode, ASecondWriterAndAnInvalidStampAreRefusedWithoutLatching) {
  // Found by review: two writers interleaving were both forwarded, one command of a second writer stamped
  // 0.09 s ahead latched the gate, and a stamp with nanosec >= 1e9 was forwarded.
  const RobotPair pair = ur5Pair();
  Graph g("safety-gate-writers");
  GateRig rig(pair);
  rig.startGateBehindSimulator(g);
  Eigen::VectorXd q = rig.last_safe;
  double v = 0.0;
  unsigned long long cycle = 0;
  constexpr unsigned long long kSecond = 1000000;
  rig.beginStream();
  for (int k = 0; k < 100; ++k) {
    v = std::min(0.4, v + 10.0 * 0.008);
    q[1] -= v * 0.008;
    rig.sendPaced(q, ++cycle);
    sleepMs(4);
    Eigen::VectorXd other = q;
    other[1] += (k % 2 ? 0.002 : -0.002);
    const double ahead = k == 50 ? 0.09 : 0.0;
    rig.sendStamped(rig.second_commands, other, kSecond + cycle,
                    node::fromNanoseconds(node::toNanoseconds(node::nowStamp()) + (long long)(ahead * 1e9)));
    rig.poll();
  }
  // An invalid stamp from the followed writer: refused (malformed), not forwarded.
  vpsc_msgs_Time bad = node::nowStamp();
  bad.nanosec = 1000000005u;
  rig.sendStamped(rig.commands, q, ++cycle, bad);
  const unsigned long long bad_cycle = cycle;
  ASSERT_TRUE(waitFor([&] { rig.poll(); }, [&] { return rig.status.refusals.malformed >= 1; }, 10.0))
      << rig.status.last_reason;
  EXPECT_FALSE(rig.wasForwarded(bad_cycle));
  EXPECT_NE(std::string(rig.status.last_reason).find("invalid stamp"), std::string::npos) << rig.status.last_reason;
  EXPECT_FALSE(rig.status.latched) << rig.status.last_reason;
  EXPECT_GE(rig.status.refusals.second_writer, 80u);
  long second_forwarded = 0;
  for (unsigned long long c : rig.forwarded_cycles) second_forwarded += c >= kSecond;
  EXPECT_EQ(second_forwarded, 0);
  EXPECT_GE(rig.forwarded_cycles.size(), 80u) << "the followed writer's commands should pass";
  EXPECT_EQ(rig.checker.failure_count, 0) << rig.checker.report();
  EXPECT_EQ(g.log("robot-sim").find("collision:"), std::string::npos) << g.log("robot-sim");
}

TEST(SafetyGateNode, BadParamsAndAResetWithoutAGateAreClearErrors) {
  Graph g("safety-gate-bad");
  const std::string dir = g.logDir();
  const std::string bad = writeNodeParams(dir, "safety-gate", "gate.yaml",
                                          {{"acceleration_limit_rad_s2", "acceleration_limit_rad_s2: -4"}});
  node::ChildProcess& gate = g.start("safety-gate", {}, bad);
  ASSERT_TRUE(gate.waitExit(20.0));
  EXPECT_EQ(gate.exitCode(), 2);
  EXPECT_NE(g.log("safety-gate").find("acceleration_limit_rad_s2"), std::string::npos)
      << g.log("safety-gate");
  node::ChildProcess reset(kBinDir + "/vpsc-safety-gate", {"--send-reset", "--timeout", "1"}, g.env(),
                           dir + "/reset.log");
  ASSERT_TRUE(reset.waitExit(20.0));
  EXPECT_EQ(reset.exitCode(), 1);
  EXPECT_NE(node::readFile(reset.logFile()).find("no safety gate"), std::string::npos)
      << node::readFile(reset.logFile());
}

}  // namespace vpsc::test
