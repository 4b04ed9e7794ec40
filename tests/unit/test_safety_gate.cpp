// The safety gate's core (components/safety): crafted bad commands -- beyond a joint limit, a jump, into a
// collision, stale, NaN, the wrong size, a velocity reversal -- are never forwarded; a stale arm brakes
// within the acceleration limit without a jump; repeated violations latch the gate until a reset.
#include <gtest/gtest.h>

#include <random>

#include "safety_gate.hpp"
#include "vpsc/errors.hpp"

using namespace vpsc;
using namespace vpsc::safety;

namespace {

const std::string kParams = VPSC_PARAMS_DIR;

struct Rig {
  RobotPair pair = RobotPair::loadFile(kParams + "/pairs/ur5_sawyer.yaml");
  Scene scene = Scene::loadFile(kParams + "/scenes/box.yaml");
  Eigen::VectorXd start;
  Rig() {
    start = pair.startConfiguration();
    start.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
    if (auto c = scene.cameraArmConfiguration(pair)) start.tail(pair.cameraDof()) = *c;
  }
  Eigen::VectorXd manipulator() const { return start.head(pair.manipulatorDof()); }
};

}  // namespace

TEST(SafetyGate, ForwardsSmoothCommandsWithinTheLimits) {
  Rig r;
  SafetyGate gate(r.pair, r.scene, {});
  gate.reset(r.start, 0.0);
  Eigen::VectorXd q = r.manipulator();
  // 0.2 rad/s on the first joint, ramped up at 10 rad/s^2, commands every 8 ms.
  double v = 0.0, t = 0.0;
  for (int k = 0; k < 100; ++k) {
    t += 0.008;
    v = std::min(0.2, v + 10.0 * 0.008);
    q[0] += v * 0.008;
    const GateDecision d = gate.submit(kManipulator, q, t);
    ASSERT_TRUE(d.forwarded) << k << ": " << d.reason;
    gate.tick(t);
    EXPECT_TRUE(gate.safe(kManipulator).isApprox(q));
  }
  EXPECT_EQ(gate.violations(), 0);
  EXPECT_FALSE(gate.holding(kManipulator));
}

TEST(SafetyGate, RefusesLimitJumpNanWrongSizeAndReversal) {
  Rig r;
  SafetyGateParams params;
  params.violations_to_latch = 100;  // this test looks at each refusal, not the latch
  SafetyGate gate(r.pair, r.scene, params);
  gate.reset(r.start, 0.0);
  const Eigen::VectorXd q0 = r.manipulator();
  auto expectRefused = [&](const Eigen::VectorXd& q, double t, Violation v, const std::string& fragment) {
    const GateDecision d = gate.submit(kManipulator, q, t);
    EXPECT_FALSE(d.forwarded) << violationName(v);
    EXPECT_EQ(d.violation, v) << d.reason;
    EXPECT_NE(d.reason.find(fragment), std::string::npos) << d.reason;
    EXPECT_TRUE(gate.safe(kManipulator).isApprox(q0)) << "a refused command moved the safe configuration";
  };
  Eigen::VectorXd q = q0;
  q[2] = 3.5;  // the UR5's elbow is limited to +-pi
  expectRefused(q, 0.008, Violation::kJointLimit, "joint 'elbow_joint' at 3.5 rad, beyond its limits");
  q = q0;
  q[0] += 0.2;  // 0.2 rad in 8 ms: 25 rad/s
  expectRefused(q, 0.016, Violation::kVelocity, "joint 'shoulder_pan_joint' would move 0.2 rad");
  q = q0;
  q[1] = std::nan("");
  expectRefused(q, 0.024, Violation::kNotFinite, "not finite");
  expectRefused(Eigen::VectorXd::Zero(5), 0.032, Violation::kWrongSize, "5 joints, the model has 6");
  // Stale: stamped long ago (or in the future) on the gate's wall clock, or not newer than the last command.
  auto expectStale = [&](double stamp, double age, const std::string& fragment) {
    const GateDecision d = gate.submit(kManipulator, q0, 0.033, stamp, age);
    EXPECT_FALSE(d.forwarded);
    EXPECT_EQ(d.violation, Violation::kStale) << d.reason;
    EXPECT_NE(d.reason.find(fragment), std::string::npos) << d.reason;
  };
  expectStale(0.033, 0.5, "stamped 0.5 s from the gate's clock");
  expectStale(0.033, -0.3, "stamped -0.3 s from the gate's clock");
  expectStale(std::nan(""), 0.0, "from the gate's clock");
  ASSERT_TRUE(gate.submit(kManipulator, q0, 0.034, 100.0, 0.001).forwarded);
  expectStale(100.0, 0.001, "before the previous command (out of order or repeated)");
  expectStale(99.99, 0.001, "0.01 s before the previous command");
  // Moving at 0.5 rad/s, then reversing at once: a velocity change of 1 rad/s in 8 ms (125 rad/s^2).
  q = q0;
  double t = 100.0;
  for (double v = 0.0; v < 0.5;) {
    v = std::min(0.5, v + 0.1);
    q[0] += v * 0.008;
    t += 0.008;
    ASSERT_TRUE(gate.submit(kManipulator, q, t).forwarded);
  }
  const Eigen::VectorXd moving = gate.safe(kManipulator);
  Eigen::VectorXd reverse = moving;
  reverse[0] -= 0.5 * 0.008;
  const GateDecision d = gate.submit(kManipulator, reverse, t + 0.008);
  EXPECT_FALSE(d.forwarded);
  EXPECT_EQ(d.violation, Violation::kAcceleration) << d.reason;
  EXPECT_TRUE(gate.safe(kManipulator).isApprox(moving));
}

TEST(SafetyGate, RefusesACommandIntoACollisionWithTheExactGeometry) {
  Rig r;
  SafetyGateParams params;
  params.velocity_tolerance = 1e6;  // only the collision check can refuse these
  params.acceleration_limit_rad_s2 = 1e9;
  params.violations_to_latch = 1000;
  SafetyGate gate(r.pair, r.scene, params);
  DualArmKinematics kin(r.pair);
  CollisionModel collision(kin, r.scene);
  std::mt19937_64 rng(7);
  int colliding = 0, free = 0;
  double t = 0.0;
  for (int i = 0; i < 200 && (colliding < 20 || free < 20); ++i) {
    gate.reset(r.start, t);
    Eigen::VectorXd theta = r.start;
    theta.head(r.pair.manipulatorDof()) = r.pair.manipulator.model.sampleConfiguration(rng);
    kin.update(theta);
    const bool collides = collision.distances(kin).inCollision(0.0);
    t += 0.01;
    const GateDecision d = gate.submit(kManipulator, theta.head(r.pair.manipulatorDof()), t);
    EXPECT_EQ(d.forwarded, !collides) << d.reason;
    if (collides) {
      EXPECT_EQ(d.violation, Violation::kCollision);
      EXPECT_NE(d.reason.find("collides"), std::string::npos) << d.reason;
      ++colliding;
    } else {
      ++free;
    }
  }
  EXPECT_GE(colliding, 20);
  EXPECT_GE(free, 20);
}

TEST(SafetyGate, AStaleArmBrakesWithinTheAccelerationLimitWithoutAJumpAndHolds) {
  Rig r;
  SafetyGateParams params;
  SafetyGate gate(r.pair, r.scene, params);
  gate.reset(r.start, 0.0);
  Eigen::VectorXd q = r.manipulator();
  double t = 0.0, v = 0.0;
  for (int k = 0; k < 60; ++k) {  // up to 0.25 rad/s
    t += 0.008;
    v = std::min(0.25, v + 0.2);
    q[0] += v * 0.008;
    ASSERT_TRUE(gate.submit(kManipulator, q, t).forwarded);
    gate.tick(t);
  }
  // The commands stop. Tick at 2 ms: the first joint slows by at most a*dt per tick, never jumps.
  Eigen::VectorXd prev = gate.safe(kManipulator);
  double prev_v = gate.safeVelocity(kManipulator)[0];
  for (int k = 0; k < 200; ++k) {
    t += 0.002;
    gate.tick(t);
    const Eigen::VectorXd now = gate.safe(kManipulator);
    const double now_v = gate.safeVelocity(kManipulator)[0];
    EXPECT_LE((now - prev).cwiseAbs().maxCoeff(), 0.25 * 0.002 + 1e-12) << k;
    EXPECT_LE(std::abs(now_v - prev_v), params.acceleration_limit_rad_s2 * 0.002 + 1e-9) << k;
    prev = now;
    prev_v = now_v;
  }
  EXPECT_TRUE(gate.holding(kManipulator));
  EXPECT_EQ(gate.safeVelocity(kManipulator).norm(), 0.0);
  const Eigen::VectorXd held = gate.safe(kManipulator);
  gate.tick(t + 1.0);
  EXPECT_TRUE(gate.safe(kManipulator).isApprox(held));
  // A late command continuing from the old trajectory is a jump now: refused.
  q[0] += 0.3;
  EXPECT_FALSE(gate.submit(kManipulator, q, t + 1.0).forwarded);
}

TEST(SafetyGate, RepeatedViolationsLatchUntilAReset) {
  Rig r;
  SafetyGate gate(r.pair, r.scene, {});
  gate.reset(r.start, 0.0);
  Eigen::VectorXd bad = r.manipulator();
  bad[2] = 4.0;
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(gate.submit(kManipulator, bad, 0.01 * (k + 1)).forwarded);
  EXPECT_TRUE(gate.latched());
  EXPECT_NE(gate.lastReason().find("latched until a reset"), std::string::npos) << gate.lastReason();
  // Even a valid command is refused now.
  const GateDecision d = gate.submit(kManipulator, r.manipulator(), 0.05);
  EXPECT_FALSE(d.forwarded);
  EXPECT_EQ(d.violation, Violation::kLatched);
  gate.reset(r.start, 0.06);
  EXPECT_FALSE(gate.latched());
  EXPECT_TRUE(gate.submit(kManipulator, r.manipulator(), 0.07).forwarded);
}

TEST(SafetyGate, AHeldArmTakesUpARestartedSenderWithoutLatchingButFaultsAfterARefusalCount) {
  Rig r;
  SafetyGate gate(r.pair, r.scene, {});
  gate.reset(r.start, 0.0);
  const Eigen::VectorXd q0 = r.manipulator();
  // After the start the arm is held: commands that do not continue from it (a sender still on its own
  // trajectory) are refused as rejoin -- any number of them, no latch.
  Eigen::VectorXd away = q0;
  away[0] += 0.1;
  for (int k = 1; k <= 10; ++k) {
    const GateDecision d = gate.submit(kManipulator, away, 0.008 * k);
    EXPECT_EQ(d.violation, Violation::kRejoin) << d.reason;
    EXPECT_NE(d.reason.find("waiting for commands from its held configuration"), std::string::npos);
  }
  EXPECT_FALSE(gate.latched());
  // One command from the held configuration, then a jump (a sender that had been moving before the gate
  // started: the first step looked like one from rest): still taking it up -- rejoin, held again, no latch.
  EXPECT_TRUE(gate.submit(kManipulator, q0, 0.09).forwarded);
  EXPECT_EQ(gate.submit(kManipulator, away, 0.098).violation, Violation::kRejoin);
  EXPECT_TRUE(gate.holding(kManipulator));
  EXPECT_FALSE(gate.latched());
  // The sender re-syncs: two commands in a row from the held configuration take it up.
  EXPECT_TRUE(gate.submit(kManipulator, q0, 0.106).forwarded);
  EXPECT_TRUE(gate.submit(kManipulator, q0, 0.114).forwarded);
  EXPECT_FALSE(gate.holding(kManipulator));
  // A fault of the command's own (beyond a joint limit) holds the arm without rejoin: the next motion faults
  // count, and three of them latch.
  Eigen::VectorXd bad = q0;
  bad[2] = 4.0;
  EXPECT_EQ(gate.submit(kManipulator, bad, 0.12).violation, Violation::kJointLimit);
  EXPECT_TRUE(gate.holding(kManipulator));
  EXPECT_EQ(gate.submit(kManipulator, away, 0.13).violation, Violation::kVelocity);
  EXPECT_EQ(gate.submit(kManipulator, away, 0.14).violation, Violation::kVelocity);
  EXPECT_TRUE(gate.latched());
  // Commands stopping (a timeout, not a refusal) hold the arm with rejoin again after a reset.
  gate.reset(r.start, 1.0);
  EXPECT_TRUE(gate.submit(kManipulator, q0, 1.008).forwarded);
  gate.tick(1.2);  // 0.19 s without a command: braking, then holding
  EXPECT_TRUE(gate.holding(kManipulator));
  EXPECT_EQ(gate.submit(kManipulator, away, 1.21).violation, Violation::kRejoin);
  EXPECT_FALSE(gate.latched());
}

TEST(SafetyGate, BadParamsAreConfigErrors) {
  Rig r;
  SafetyGateParams p;
  p.acceleration_limit_rad_s2 = 0.0;
  EXPECT_THROW(SafetyGate(r.pair, r.scene, p), ConfigError);
  p = {};
  p.max_step_time_s = 0.0005;  // below min_step_time_s
  EXPECT_THROW(SafetyGate(r.pair, r.scene, p), ConfigError);
}
