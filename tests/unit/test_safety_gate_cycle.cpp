// vpsc-safety-gate's decisions around its core (solver/safety/safety_gate_cycle.hpp), on an injected
// clock: its params file, commands before the start, unreadable commands, the tick and wake-up timing, a
// command timeout braking to a hold, a tracking latch and the reset requests after it, and a restarted gate
// rejoining a sender that ran on without it. The core's own checks are tested in test_safety_gate.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "safety_gate_cycle.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/yaml_util.hpp"

using namespace vpsc;
using namespace vpsc::safety;

namespace {

const std::string kParams = VPSC_PARAMS_DIR;

struct Rig {
  RobotPair pair = RobotPair::loadFile(kParams + "/pairs/ur5_sawyer.yaml");
  Scene scene = Scene::loadFile(kParams + "/scenes/box.yaml");
  Eigen::VectorXd start = scene.taskStart(pair);
  Eigen::VectorXd arm(const Eigen::VectorXd& theta, int which) const {
    return which == kManipulator ? theta.head(pair.manipulatorDof()) : theta.tail(pair.cameraDof());
  }
};

/// Both arms measured at theta, every 8 ms from t; returns the time after the last sample.
double measure(SafetyGateCycle& cycle, const Rig& r, const Eigen::VectorXd& theta, double t,
               int samples = 4) {
  for (int k = 0; k < samples; ++k, t += 0.008) {
    cycle.onJointState({kManipulator, r.arm(theta, kManipulator), t, 7}, t);
    cycle.onJointState({kCameraArm, r.arm(theta, kCameraArm), t, 7}, t);
  }
  return t;
}

ReceivedCommand commandFor(int arm, const Eigen::VectorXd& q, double t, unsigned long long cycle = 1) {
  ReceivedCommand c;
  c.command.arm = arm;
  c.command.q = q;
  c.command.stamp_s = t;
  c.command.age_s = 0.0;
  c.command.writer = 11;
  c.command.tag.cycle = cycle;
  return c;
}

bool hasNotice(const std::vector<GateNotice>& notices, GateNotice::Level level, const std::string& fragment) {
  for (const GateNotice& n : notices)
    if (n.level == level && n.text.find(fragment) != std::string::npos) return true;
  return false;
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

/// The shipped params file with one line replaced.
std::string gateParamsWith(const std::string& key_line_prefix, const std::string& replacement,
                           const std::string& name) {
  std::ifstream in(kParams + "/nodes/safety-gate.yaml");
  std::string text, line;
  while (std::getline(in, line)) {
    if (line.rfind(key_line_prefix, 0) == 0) line = replacement;
    text += line + "\n";
  }
  return writeTemp(name, text);
}

}  // namespace

TEST(SafetyGateCycle, TheShippedParamsFileLoadsAndBadValuesNameTheFileKeyAndValue) {
  const SafetyGateNodeParams p =
      SafetyGateNodeParams::fromYaml(YamlMap::loadFile(kParams + "/nodes/safety-gate.yaml"));
  EXPECT_DOUBLE_EQ(p.rate_hz, 250.0);
  EXPECT_DOUBLE_EQ(p.gate.tick_s, 0.004);
  EXPECT_DOUBLE_EQ(p.gate.command_timeout_s, 0.05);
  EXPECT_DOUBLE_EQ(p.gate.tracking_tolerance_rad, 0.25);
  EXPECT_DOUBLE_EQ(p.gate.max_step_time_s, 0.016);
  EXPECT_EQ(p.gate.violations_to_latch, 3);
  EXPECT_DOUBLE_EQ(p.gate.latch_window_s, 1.0);

  auto expectRefused = [](const std::string& path, const std::string& fragment) {
    try {
      SafetyGateNodeParams::fromYaml(YamlMap::loadFile(path));
      ADD_FAILURE() << path << " was accepted";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  expectRefused(gateParamsWith("rate_hz:", "rate_hz: 5", "vpsc_gate_rate.yaml"),
                "rate_hz: value 5 Hz is out of range; valid: [10, 2000] Hz");
  expectRefused(gateParamsWith("max_step_time_s:", "max_step_time_s: 0.0005", "vpsc_gate_step.yaml"),
                "max_step_time_s: value 0.0005 s is out of range; valid: [0.001, 1] s");
  expectRefused(gateParamsWith("command_timeout_s:", "command_timeout_s: soon", "vpsc_gate_timeout.yaml"),
                "command_timeout_s: expected a finite number, got 'soon'");
  expectRefused(gateParamsWith("  violations:", "  violations: 0", "vpsc_gate_latch.yaml"),
                "latch.violations");
  expectRefused(gateParamsWith("rejoin_grace_s:", "rejoin_grace: 0.25", "vpsc_gate_unknown.yaml"),
                "rejoin_grace: unknown key");
  expectRefused(gateParamsWith("rest_velocity_rad_s:", "", "vpsc_gate_missing.yaml"),
                "rest_velocity_rad_s: required key is missing");
}

TEST(SafetyGateCycle, CommandsBeforeTheStartAreDroppedAndCountedAndTheStartIsAnnouncedAtOnce) {
  Rig r;
  SafetyGateCycle cycle(r.pair, r.scene, {});
  cycle.onCommand(commandFor(kManipulator, r.arm(r.start, kManipulator), 0.0), 0.0);
  cycle.startIfReady(0.0);
  EXPECT_FALSE(cycle.gate().initialized());
  EXPECT_EQ(cycle.droppedBeforeStart(), 1u);
  ASSERT_TRUE(cycle.statusDue(0.0));
  GateStatus s = cycle.publishStatus(0.0);
  EXPECT_EQ(s.state, GateState::kWaiting);
  EXPECT_FALSE(s.sending());
  EXPECT_NE(s.waiting_for.find("manipulator"), std::string::npos) << s.waiting_for;
  cycle.step(0.0);
  EXPECT_TRUE(cycle.takeOutputs().empty()) << "a gate that has not started sent a command";
  EXPECT_FALSE(cycle.statusDue(0.5)) << "nothing changed and a second has not passed";
  EXPECT_TRUE(cycle.statusDue(1.0));

  const double t = measure(cycle, r, r.start, 0.5);
  cycle.takeNotices();
  cycle.startIfReady(t);
  ASSERT_TRUE(cycle.gate().initialized()) << cycle.gate().notReadyToStart(t);
  EXPECT_TRUE(hasNotice(cycle.takeNotices(), GateNotice::Level::kInfo,
                        "joint states of both arms: starting from the measured configuration"));
  EXPECT_TRUE(cycle.statusDue(t)) << "the start must be on vpsc/safety_status at once";
  s = cycle.publishStatus(t);
  EXPECT_TRUE(s.sending());
  EXPECT_TRUE(s.holding[kManipulator] && s.holding[kCameraArm]);
  EXPECT_EQ(s.waiting_for, "");
  EXPECT_EQ(s.dropped_before_start, 1u);
}

TEST(SafetyGateCycle, UnreadableCommandsAreMalformedRefusalsOfTheFollowedWriterWithOneLogLine) {
  Rig r;
  SafetyGateParams gp;
  gp.violations_to_latch = 100;  // this looks at the routing, not the latch
  SafetyGateNodeParams p;
  p.gate = gp;
  SafetyGateCycle cycle(r.pair, r.scene, p);
  double t = measure(cycle, r, r.start, 0.0);
  cycle.startIfReady(t);
  ASSERT_TRUE(cycle.gate().initialized());
  cycle.takeNotices();
  cycle.publishStatus(t);

  // The writer's first command (at the hold) makes it the followed one: only its faults count.
  cycle.onCommand(commandFor(kManipulator, r.arm(r.start, kManipulator), t), t);
  ASSERT_EQ(cycle.gate().violations(), 0) << cycle.gate().lastReason();
  t += 0.001;
  ReceivedCommand unreadable = commandFor(kManipulator, Eigen::VectorXd(), t);
  unreadable.unreadable = "command for unknown arm 'gripper'";
  cycle.onCommand(unreadable, t);
  EXPECT_EQ(cycle.gate().refusals(Violation::kMalformed), 1);
  std::vector<GateNotice> notices = cycle.takeNotices();
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_EQ(notices[0].text, "refused: command for unknown arm 'gripper'");
  EXPECT_TRUE(cycle.statusDue(t)) << "a new refusal reason goes on the status at once";
  cycle.publishStatus(t);
  // The same reason again: counted, not logged again.
  cycle.onCommand(unreadable, t + 0.001);
  EXPECT_EQ(cycle.gate().refusals(Violation::kMalformed), 2);
  EXPECT_TRUE(cycle.takeNotices().empty());
  // Non-finite positions reach the core, which counts them as not finite.
  Eigen::VectorXd q = r.arm(r.start, kManipulator);
  q[1] = std::numeric_limits<double>::quiet_NaN();
  cycle.onCommand(commandFor(kManipulator, q, t + 0.002), t + 0.002);
  EXPECT_EQ(cycle.gate().refusals(Violation::kNotFinite), 1);
  EXPECT_EQ(cycle.status().refused, 3);
  EXPECT_EQ(cycle.status().last_violation, Violation::kNotFinite);
}

TEST(SafetyGateCycle, TheTickComesAtItsPeriodAndALateWakeUpDoesNotMakeABurst) {
  Rig r;
  SafetyGateCycle cycle(r.pair, r.scene, {});  // 250 Hz
  EXPECT_TRUE(cycle.step(0.0)) << "the first tick is due at once";
  EXPECT_DOUBLE_EQ(cycle.nextWakeS(), 0.004);
  EXPECT_FALSE(cycle.step(0.001)) << "woken by a message between ticks: only the release of deferred ones";
  EXPECT_DOUBLE_EQ(cycle.nextWakeS(), 0.004);
  EXPECT_TRUE(cycle.step(0.004));
  EXPECT_DOUBLE_EQ(cycle.nextWakeS(), 0.008);
  EXPECT_TRUE(cycle.step(0.1)) << "a late wake-up ticks once";
  EXPECT_NEAR(cycle.nextWakeS(), 0.104, 1e-12);
  EXPECT_FALSE(cycle.step(0.1001)) << "and the ticks missed are not made up in a burst";
}

TEST(SafetyGateCycle, ACommandTimeoutBrakesToAHoldSaysSoOnceAndPublishesTheStatusAtOnce) {
  Rig r;
  SafetyGateCycle cycle(r.pair, r.scene, {});
  double t = measure(cycle, r, r.start, 0.0);
  cycle.startIfReady(t);
  ASSERT_TRUE(cycle.gate().initialized());
  // A sender moving the shoulder pan at up to 0.2 rad/s (10 rad/s^2), commands every 8 ms, ticks every 4 ms.
  Eigen::VectorXd q = r.arm(r.start, kManipulator);
  double v = 0.0;
  for (int k = 0; k < 100; ++k) {
    t += 0.004;
    if (k % 2 == 0) {
      v = std::min(0.2, v + 10.0 * 0.008);
      q[0] += v * 0.008;
      cycle.onCommand(commandFor(kManipulator, q, t, 1 + k), t);
    }
    cycle.step(t);
    if (cycle.statusDue(t)) cycle.publishStatus(t);
  }
  ASSERT_FALSE(cycle.gate().holding(kManipulator)) << cycle.gate().lastReason();
  EXPECT_GT(cycle.forwarded(), 40u);
  cycle.takeNotices();
  cycle.takeOutputs();
  // The sender stops: within the timeout (50 ms) and a tick, the arm brakes -- said once, on the status at
  // once.
  const double stopped = t;
  int holds_said = 0;
  bool status_at_hold = false;
  for (int k = 0; k < 50; ++k) {
    t += 0.004;
    const bool was_holding = cycle.gate().holding(kManipulator);
    cycle.step(t);
    for (const GateNotice& n : cycle.takeNotices()) {
      if (n.text == "manipulator: no command sent within 0.050 s: braking to a hold") ++holds_said;
    }
    if (cycle.gate().holding(kManipulator) && !was_holding) {
      EXPECT_LE(t - stopped, 0.05 + 0.004 + 1e-9);
      status_at_hold = cycle.statusDue(t);
    }
    if (cycle.statusDue(t)) cycle.publishStatus(t);
  }
  EXPECT_EQ(holds_said, 1);
  EXPECT_TRUE(status_at_hold) << "the solver re-syncs on a hold: the status must go out at once";
  const GateStatus s = cycle.status();
  EXPECT_EQ(s.state, GateState::kHolding);
  EXPECT_TRUE(s.holding[kManipulator]);
  EXPECT_FALSE(s.latched);
  EXPECT_EQ(s.refused, 0);
  // The gate's own braking and holding commands (cycle 0), ending at rest.
  const std::vector<GateOutput> out = cycle.takeOutputs();
  ASSERT_FALSE(out.empty());
  const GateOutput* last = nullptr;
  for (const GateOutput& o : out) {
    if (o.arm != kManipulator) continue;
    EXPECT_FALSE(o.forwarded);
    EXPECT_EQ(o.tag.cycle, 0u);
    last = &o;
  }
  ASSERT_NE(last, nullptr);
  EXPECT_LT(last->v.cwiseAbs().maxCoeff(), 1e-12) << "still moving 150 ms after the sender stopped";
}

TEST(SafetyGateCycle, ATrackingErrorLatchesSilentlyAndEveryResetRequestIsAnswered) {
  Rig r;
  SafetyGateCycle cycle(r.pair, r.scene, {});
  double t = measure(cycle, r, r.start, 0.0);
  cycle.startIfReady(t);
  ASSERT_TRUE(cycle.gate().initialized());
  cycle.step(t);
  cycle.publishStatus(t);
  cycle.takeNotices();
  // The manipulator measured 0.4 rad from where the gate holds it, consistently: latched, sending nothing.
  Eigen::VectorXd away = r.start;
  away[0] += 0.4;
  t = measure(cycle, r, away, t + 0.008);
  EXPECT_TRUE(cycle.gate().latched());
  std::vector<GateNotice> notices = cycle.takeNotices();
  ASSERT_TRUE(hasNotice(notices, GateNotice::Level::kError, "LATCHED: ")) << notices.size();
  EXPECT_TRUE(cycle.statusDue(t));
  GateStatus s = cycle.publishStatus(t);
  EXPECT_EQ(s.state, GateState::kLatched);
  EXPECT_FALSE(s.sending());
  EXPECT_EQ(s.refusals[static_cast<int>(Violation::kTracking)], 1);
  cycle.takeOutputs();
  for (int k = 0; k < 20; ++k) cycle.step(t += 0.004);
  EXPECT_TRUE(cycle.takeOutputs().empty()) << "a gate latched on tracking sent a command";

  // A reset while the arm moves: refused, said, and answered on the status.
  Eigen::VectorXd moving = away;
  for (int k = 0; k < 4; ++k, t += 0.008) {
    moving[0] += 0.2 * 0.008;
    cycle.onJointState({kManipulator, r.arm(moving, kManipulator), t, 7}, t);
    cycle.onJointState({kCameraArm, r.arm(moving, kCameraArm), t, 7}, t);
  }
  cycle.publishStatus(t);
  cycle.takeNotices();
  cycle.onReset("test", t);
  EXPECT_TRUE(cycle.gate().latched());
  EXPECT_TRUE(hasNotice(cycle.takeNotices(), GateNotice::Level::kWarn, "reset from 'test' refused: "));
  EXPECT_TRUE(cycle.statusDue(t)) << "a refused reset must be answered";
  cycle.publishStatus(t);
  // At rest: accepted, from where the arm is measured.
  t = measure(cycle, r, moving, t);
  cycle.onReset("test", t);
  EXPECT_FALSE(cycle.gate().latched()) << cycle.gate().lastReason();
  EXPECT_TRUE(hasNotice(cycle.takeNotices(), GateNotice::Level::kInfo,
                        "reset by 'test': starting from the measured configuration"));
  EXPECT_TRUE(cycle.statusDue(t));
  EXPECT_TRUE(cycle.gate().safe(kManipulator).isApprox(r.arm(moving, kManipulator)));
  s = cycle.publishStatus(t);
  EXPECT_TRUE(s.sending());
  EXPECT_FALSE(s.latched);
}

TEST(SafetyGateCycle, ARestartedGateStartsAtTheMeasuredArmsAndRejoinsASenderThatRanOnWithoutIt) {
  // The previous gate died; the arms' drivers held them where they were (M); the sender (the solver) ran on
  // without anyone forwarding its commands, so they are now away from M. The restarted gate knows nothing of
  // the previous one: it starts from M, and its first command to each arm is within one longest step of M.
  Rig r;
  const SafetyGateNodeParams p;
  SafetyGateCycle cycle(r.pair, r.scene, p);
  Eigen::VectorXd held = r.start;  // M
  held[0] += 0.1;
  held[r.pair.manipulatorDof()] -= 0.1;
  Eigen::VectorXd sender = held;  // the sender's commands: 0.08 rad ahead of M on every joint
  sender.array() += 0.08;
  double t = 0.0;
  cycle.onCommand(commandFor(kManipulator, r.arm(sender, kManipulator), t), t);  // before the start
  t = measure(cycle, r, held, t);
  cycle.startIfReady(t);
  ASSERT_TRUE(cycle.gate().initialized());
  EXPECT_TRUE(cycle.gate().safe(kManipulator).isApprox(r.arm(held, kManipulator)));
  EXPECT_TRUE(cycle.gate().safe(kCameraArm).isApprox(r.arm(held, kCameraArm)));
  // The sender's stream, away from M: refused as rejoin (a hold, never counted), the arms held at M.
  for (int k = 0; k < 10; ++k) {
    t += 0.004;
    for (int arm = 0; arm < 2; ++arm) cycle.onCommand(commandFor(arm, r.arm(sender, arm), t, 100 + k), t);
    cycle.step(t);
  }
  EXPECT_GT(cycle.gate().refusals(Violation::kRejoin), 0);
  EXPECT_EQ(cycle.status().refused,
            cycle.gate().refusals(Violation::kRejoin) + cycle.gate().refusals(Violation::kStale));
  EXPECT_FALSE(cycle.gate().latched());
  EXPECT_TRUE(cycle.status().holding[kManipulator] && cycle.status().holding[kCameraArm])
      << "the solver re-syncs on the holds it reads on the status";
  // The sender re-syncs to the measured arms: taken up from there.
  for (int k = 0; k < 10; ++k) {
    t += 0.004;
    for (int arm = 0; arm < 2; ++arm) cycle.onCommand(commandFor(arm, r.arm(held, arm), t, 200 + k), t);
    cycle.step(t);
  }
  EXPECT_FALSE(cycle.gate().holding(kManipulator)) << cycle.gate().lastReason();
  EXPECT_FALSE(cycle.gate().holding(kCameraArm)) << cycle.gate().lastReason();
  bool first[2] = {true, true};
  for (const GateOutput& o : cycle.takeOutputs()) {
    const RobotModel& model = o.arm == kManipulator ? r.pair.manipulator.model : r.pair.camera_arm.model;
    const Eigen::VectorXd m = r.arm(held, o.arm);
    for (Eigen::Index j = 0; j < o.q.size(); ++j) {
      const double longest =
          p.gate.max_step_time_s * p.gate.velocity_tolerance * model.joints()[size_t(j)].max_velocity;
      EXPECT_LE(std::abs(o.q[j] - m[j]), longest + 1e-9)
          << (first[o.arm] ? "the first " : "a ") << "command to arm " << o.arm << ", joint " << j
          << ", is not at the measured arm";
    }
    first[o.arm] = false;
  }
  EXPECT_FALSE(first[kManipulator] || first[kCameraArm]) << "nothing sent to an arm";
  EXPECT_EQ(cycle.droppedBeforeStart(), 1u);
}
