// The safety gate's core (solver/safety): crafted bad commands -- beyond a joint limit, a jump, into a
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
  Eigen::VectorXd start = scene.taskStart(pair);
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
  params.rejoin_grace_s = 0.0;       // nor at the probation of a sender taken up after a hold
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
  expectRefused(q, 0.008, Violation::kJointLimit,
                "joint 'elbow_joint' at 3.5 rad, beyond its limits [-3.141593, 3.141593] by 0.36 rad");
  q[2] = M_PI + 1.2e-7;  // just beyond: printed like the limit, but the excess tells them apart
  expectRefused(
      q, 0.009, Violation::kJointLimit,
      "joint 'elbow_joint' at 3.141593 rad, beyond its limits [-3.141593, 3.141593] by 1.2e-07 rad");
  // Far beyond (a corrupt command): the value and the excess as they are, not cut short by a buffer.
  q[2] = 1e100;
  expectRefused(q, 0.0091, Violation::kJointLimit,
                "joint 'elbow_joint' at 1e+100 rad, beyond its limits [-3.141593, 3.141593] by 1e+100 rad");
  q[2] = -1e70;
  expectRefused(q, 0.0092, Violation::kJointLimit,
                "joint 'elbow_joint' at -1e+70 rad, beyond its limits [-3.141593, 3.141593] by 1e+70 rad");
  q[2] = 1e308;
  expectRefused(q, 0.0093, Violation::kJointLimit,
                "joint 'elbow_joint' at 1e+308 rad, beyond its limits [-3.141593, 3.141593] by 1e+308 rad");
  q = q0;
  q[0] += 0.2;  // 0.2 rad in 8 ms: 25 rad/s
  expectRefused(q, 0.016, Violation::kVelocity, "joint 'shoulder_pan_joint' would move 0.2 rad");
  q = q0;
  q[1] = std::nan("");
  expectRefused(q, 0.024, Violation::kNotFinite, "not finite");
  q[1] = INFINITY;
  expectRefused(q, 0.025, Violation::kNotFinite,
                "manipulator: joint 'shoulder_lift_joint' is not finite (inf)");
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
  SafetyGateParams params;
  params.rejoin_grace_s = 0.0;  // taken up at the second command (the grace has its own test)
  SafetyGate gate(r.pair, r.scene, params);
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

TEST(SafetyGate, ASenderThatReSyncsJustAfterBeingTakenUpIsNotCounted) {
  // The solver learns of a hold from vpsc/safety_status: by then the gate may have taken up two of its
  // commands from before the re-sync, and the re-synced one jumps back. Within rejoin_grace_s that only
  // holds; after it, the same fault counts.
  Rig r;
  SafetyGateParams params;
  params.violations_to_latch = 1;
  SafetyGate gate(r.pair, r.scene, params);
  gate.reset(r.start, 0.0);
  const Eigen::VectorXd q0 = r.manipulator();
  Eigen::VectorXd q = q0;
  double t = 0.0;
  for (int k = 0; k < 3; ++k) {
    t += 0.008;
    q[0] += 0.001 * (k + 1);
    ASSERT_TRUE(gate.submit(kManipulator, q, t).forwarded) << gate.lastReason();
  }
  Eigen::VectorXd back = q0;
  back[0] -= 0.02;  // re-synced to a measurement behind
  t += 0.008;
  EXPECT_EQ(gate.submit(kManipulator, back, t).violation, Violation::kRejoin);
  EXPECT_FALSE(gate.latched());
  // Taken up again, and followed past the grace: now a jump is the sender's own fault.
  q = gate.safe(kManipulator);
  for (int k = 0; k < 50; ++k) {
    t += 0.008;
    ASSERT_TRUE(gate.submit(kManipulator, q, t).forwarded) << k << ": " << gate.lastReason();
    gate.tick(t);
  }
  Eigen::VectorXd jump = q;
  jump[0] += 0.1;
  t += 0.008;
  EXPECT_EQ(gate.submit(kManipulator, jump, t).violation, Violation::kVelocity);
  EXPECT_TRUE(gate.latched());
}

TEST(SafetyGate, ASenderThatRestartsFromTheMeasuredArmBehindDeferredCommandsIsNotCounted) {
  // Found under load (Faults.DeliveryStalls...): the gate itself stalled ~40 ms (less than its timeout), the
  // solver's commands of the stall arrived at once and were deferred, so the arm fell behind the solver by
  // the stall's motion; the solver saw the arm 0.1 rad (its re-sync tolerance) from its last command and
  // restarted from the measured joints -- a jump back from its own previous command, which counted as a
  // velocity fault (three of them latch). A restart from where the arm is measured only holds; a jump
  // anywhere else still counts.
  Rig r;
  constexpr int kWrist3 = 5;
  SafetyGateParams params;
  params.violations_to_latch = 1;
  SafetyGate gate(r.pair, r.scene, params);
  gate.reset(r.start, 0.0);
  const Eigen::VectorXd q0 = r.manipulator(), camera = r.start.tail(r.pair.cameraDof());
  Eigen::VectorXd q = q0;
  double t = 0.0, v = 0.0;
  auto measure = [&](double now) {  // the arm follows what the gate sends, measured every tick
    gate.observeJointState(kManipulator, gate.safe(kManipulator), now, now);
    gate.observeJointState(kCameraArm, camera, now, now);
  };
  auto step = [&] {  // the sender: 2.5 rad/s on wrist 3 (turning the tool: no contact), ramped at 10 rad/s^2, every 8 ms
    t += 0.008;
    v = std::min(2.5, v + 10.0 * 0.008);
    q[kWrist3] += v * 0.008;
  };
  for (int k = 0; k < 100; ++k) {  // 0.8 s: well past the probation of the start
    step();
    ASSERT_TRUE(gate.submit(kManipulator, q, t).forwarded) << k << ": " << gate.lastReason();
    gate.tick(t);
    measure(t);
  }
  // The gate stalls 45 ms: the sender's five commands of the stall arrive at its end and are deferred.
  const double stall_end = t + 0.045;
  for (int k = 0; k < 5; ++k) {
    step();
    const GateDecision d = gate.submit(kManipulator, q, stall_end, t, stall_end - t);
    ASSERT_TRUE(d.forwarded || d.queued) << k << ": " << d.reason;
  }
  gate.tick(stall_end);
  measure(stall_end);
  const double behind = q[kWrist3] - gate.safe(kManipulator)[kWrist3];
  // More than one longest step (the UR5's: 0.053 rad); the solver re-syncs at 0.1 rad.
  EXPECT_GT(behind, 0.06) << "the arm should lag the sender after the stall";
  // The sender restarts from the measured arm: a jump back, stamped one cycle later.
  t += 0.008;
  const GateDecision restart = gate.submit(kManipulator, gate.safe(kManipulator), stall_end + 0.004, t, 0.004);
  EXPECT_EQ(restart.violation, Violation::kRejoin) << restart.reason;
  EXPECT_NE(restart.reason.find("a restart from where the arm is measured"), std::string::npos)
      << restart.reason;
  EXPECT_FALSE(gate.latched()) << gate.lastReason();
  EXPECT_TRUE(gate.holding(kManipulator));
  // The same jump back to a place the arm is not (no fresh joint states of it) is the sender's fault.
  SafetyGate blind(r.pair, r.scene, params);
  blind.reset(r.start, 0.0);
  q = q0, t = 0.0, v = 0.0;
  for (int k = 0; k < 100; ++k) {
    step();
    ASSERT_TRUE(blind.submit(kManipulator, q, t).forwarded) << k << ": " << blind.lastReason();
    blind.tick(t);
  }
  Eigen::VectorXd back = q;
  back[kWrist3] -= behind;
  t += 0.008;
  const GateDecision fault = blind.submit(kManipulator, back, t);
  EXPECT_TRUE(fault.violation == Violation::kVelocity || fault.violation == Violation::kAcceleration)
      << fault.reason;
  EXPECT_TRUE(blind.latched());
}

TEST(SafetyGate, ASenderFaultingNextToTheMeasuredArmStillLatches) {
  // Review of the restart rule above: it must not excuse a sender whose commands stay at the arm --
  // chatter (reversals every cycle) or jumps from rest -- nor a jump back that stops short of the arm.
  Rig r;
  constexpr int kWrist3 = 5;
  const Eigen::VectorXd camera = r.start.tail(r.pair.cameraDof());
  auto measured = [&](SafetyGate& gate, double now) {  // the arm follows what the gate sends
    gate.observeJointState(kManipulator, gate.safe(kManipulator), now, now);
    gate.observeJointState(kCameraArm, camera, now, now);
  };
  auto takenUpMoving = [&](SafetyGate& gate, Eigen::VectorXd* q, double* t, double speed) {
    gate.reset(r.start, 0.0);
    *q = r.manipulator();
    double v = 0.0;
    for (int k = 0; k < 100; ++k) {  // on wrist 3, past the start's probation
      *t += 0.008;
      v = std::min(speed, v + 10.0 * 0.008);
      (*q)[kWrist3] += v * 0.008;
      ASSERT_TRUE(gate.submit(kManipulator, *q, *t).forwarded) << k << ": " << gate.lastReason();
      gate.tick(*t);
      measured(gate, *t);
    }
  };
  // Commands every 8 ms alternating +-amplitude about where the gate holds the arm, until it latches.
  auto alternate = [&](SafetyGate& gate, double* t, double amplitude, int commands) {
    for (int k = 0; k < commands && !gate.latched(); ++k) {
      *t += 0.008;
      Eigen::VectorXd q = gate.safe(kManipulator);
      q[kWrist3] += (k % 2 ? amplitude : -amplitude);
      gate.submit(kManipulator, q, *t);
      gate.tick(*t);
      measured(gate, *t);
    }
  };
  {  // chatter: +-4 mrad about the arm every 8 ms
    SafetyGate gate(r.pair, r.scene, {});
    Eigen::VectorXd q;
    double t = 0.0;
    takenUpMoving(gate, &q, &t, 0.5);
    alternate(gate, &t, 0.004, 250);
    EXPECT_TRUE(gate.latched()) << "chatter at the arm: " << gate.refusals(Violation::kRejoin)
                                << " refused as rejoin, last: " << gate.lastReason();
  }
  {  // jumps of 20 mrad from a standing arm, every 8 ms
    SafetyGate gate(r.pair, r.scene, {});
    gate.reset(r.start, 0.0);
    double t = 0.0;
    for (int k = 0; k < 100; ++k) {  // standing, taken up, past probation
      t += 0.008;
      ASSERT_TRUE(gate.submit(kManipulator, r.manipulator(), t).forwarded) << gate.lastReason();
      gate.tick(t);
      measured(gate, t);
    }
    alternate(gate, &t, 0.02, 125);
    EXPECT_TRUE(gate.latched()) << "jumps from rest: " << gate.refusals(Violation::kRejoin)
                                << " refused as rejoin, last: " << gate.lastReason();
  }
  {  // a sender ahead of the arm jumping back past it: not a restart from the arm
    SafetyGateParams params;
    params.violations_to_latch = 1;
    SafetyGate gate(r.pair, r.scene, params);
    Eigen::VectorXd q;
    double t = 0.0;
    takenUpMoving(gate, &q, &t, 2.5);
    // The gate stalls 45 ms (as in the test above): the arm falls behind the sender by ~0.1 rad.
    const double stall_end = t + 0.045;
    for (int k = 0; k < 5; ++k) {
      t += 0.008;
      q[kWrist3] += 2.5 * 0.008;
      const GateDecision d = gate.submit(kManipulator, q, stall_end, t, stall_end - t);
      ASSERT_TRUE(d.forwarded || d.queued) << k << ": " << d.reason;
    }
    gate.tick(stall_end);
    measured(gate, stall_end);
    ASSERT_GT(q[kWrist3] - gate.safe(kManipulator)[kWrist3], 0.06);
    Eigen::VectorXd beyond = gate.safe(kManipulator);
    beyond[kWrist3] -= 0.08;  // 1.5 of the UR5's longest steps past the arm
    t += 0.008;
    const GateDecision d = gate.submit(kManipulator, beyond, stall_end + 0.001, t, 0.001);
    EXPECT_TRUE(countsTowardLatch(d.violation)) << d.reason;
    EXPECT_TRUE(gate.latched());
  }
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

// ---- The guarantees on everything the gate sends, under hostile inputs and real timing -------------------

namespace {

/// Checks every command the gate sends against the guarantees of docs/components/safety-gate.md: within the
/// joint limits and able to stop before them at the acceleration limit; real-time velocity within the limit
/// between any two sent commands (over at least one tick); speeding up and reversing within the
/// acceleration limit (only a command that arrived late may slow a joint more); the gate's own brakes within
/// it, and after a silence longer than the stream's period a hold where the target stood, never a move;
/// the published velocity what the step was in real time; no contact (or, from a start in contact, never a
/// deeper one).
struct OutputChecker {
  OutputChecker(const RobotPair& robot_pair, const Scene& scene, const SafetyGateParams& params,
                const Eigen::VectorXd& theta)
      : pair(robot_pair), kin(robot_pair), collision(kin, scene), p(params), current(theta) {}

  /// A (re)start of the gate at t_s (its history then begins with the arms at rest there), or, with no
  /// time, a checker that only starts watching.
  void restart(const Eigen::VectorXd& theta, double t_s = std::nan("")) {
    current = theta;
    for (auto& s : sent) s.clear();
    if (std::isfinite(t_s)) {
      sent[kManipulator].push_back({t_s, theta.head(pair.manipulatorDof()), Eigen::VectorXd::Zero(pair.manipulatorDof())});
      sent[kCameraArm].push_back({t_s, theta.tail(pair.cameraDof()), Eigen::VectorXd::Zero(pair.cameraDof())});
    }
    kin.update(current);
    penetration = collision.distances(kin).total_penetration_m;
  }
  /// Resets the gate at t_s and restarts the checker with the same history, so the two cannot disagree.
  void resetGate(SafetyGate& gate, const Eigen::VectorXd& theta, double t_s) {
    gate.reset(theta, t_s);
    restart(theta, t_s);
  }
  void take(SafetyGate& gate) {
    for (const GateOutput& o : gate.takeOutputs()) check(o);
  }
  void fail(const std::string& what) {
    if (failures.size() < 8) failures.push_back(what);
    ++failure_count;
  }
  void check(const GateOutput& o) {
    const RobotModel& model = o.arm == kManipulator ? pair.manipulator.model : pair.camera_arm.model;
    const int n = model.numJoints();
    const double a = p.acceleration_limit_rad_s2;
    ++count;
    if (o.forwarded) ++forwarded;
    std::ostringstream at;
    at << (o.arm == kManipulator ? "manipulator" : "camera arm") << " at t=" << o.t_s << ": ";
    for (int j = 0; j < n; ++j) {
      const JointInfo& joint = model.joints()[size_t(j)];
      const double excess = std::max(0.0, std::abs(o.v[j]) - p.velocity_change_tolerance_rad_s);
      const double stop = o.q[j] + std::copysign(excess * excess / (2.0 * a), o.v[j]);
      if (o.q[j] < joint.lower - 1e-9 || o.q[j] > joint.upper + 1e-9)
        fail(at.str() + joint.name + " beyond its limits");
      if (stop < joint.lower - 1e-7 || stop > joint.upper + 1e-7)
        fail(at.str() + joint.name + " cannot stop before its limit");
    }
    std::vector<Sent>& history = sent[o.arm];
    for (const Sent& h : history) {
      if (o.t_s - h.t > 0.5) continue;
      const double span = std::max(o.t_s - h.t, p.tick_s);
      for (int j = 0; j < n; ++j) {
        const double ratio = std::abs(o.q[j] - h.q[j]) / (model.joints()[size_t(j)].max_velocity * span);
        worst_velocity_ratio = std::max(worst_velocity_ratio, ratio);
        if (ratio > p.velocity_tolerance + 1e-6) {
          std::ostringstream w;
          w << at.str() << model.joints()[size_t(j)].name << " moved " << std::abs(o.q[j] - h.q[j]) << " rad in "
            << span << " s (" << ratio << " x its velocity limit)";
          fail(w.str());
        }
      }
    }
    if (!history.empty()) {
      const Sent& last = history.back();
      const double gap = o.t_s - last.t;
      // The real-time velocity: over the newest sent command at least one tick before (two sent within a
      // tick must not hide a fast motion behind a short time).
      Eigen::VectorXd v_window = (o.q - history.front().q) / std::max(o.t_s - history.front().t, p.tick_s);
      for (auto h = history.rbegin(); h != history.rend(); ++h) {
        if (o.t_s - h->t >= p.tick_s) {
          v_window = (o.q - h->q) / (o.t_s - h->t);
          break;
        }
      }
      const double previous_gap = history.size() >= 2 ? last.t - history[history.size() - 2].t : 0.0;
      const bool moved = (o.q - last.q).cwiseAbs().maxCoeff() > 1e-12 || !o.v.isZero(0.0);
      for (int j = 0; j < n; ++j) {
        const double vn = o.v[j];
        worst_acceleration = std::max(worst_acceleration, std::abs(vn - last.v[j]) / std::max(gap, p.tick_s));
        if (o.forwarded) {
          if (std::abs(vn - v_window[j]) > 1e-6) fail(at.str() + "published velocity is not the real-time one");
          for (const Sent& h : history) {  // speeding up or reversing, over every window
            if (o.t_s - h.t > 0.5) continue;
            const double allowed = a * std::max(o.t_s - h.t, p.tick_s) + p.velocity_change_tolerance_rad_s + 1e-9;
            const double vo = h.v[j];
            if ((vo * vn < 0.0 && std::abs(vn - vo) > allowed) || (vo * vn >= 0.0 && std::abs(vn) - std::abs(vo) > allowed)) {
              fail(at.str() + model.joints()[size_t(j)].name + " sped up or reversed beyond the acceleration limit");
              break;
            }
          }
        } else if (moved && gap > std::max(1.5 * previous_gap, 2.0 * p.tick_s) + 2.0 * p.tick_s + 1e-9) {
          // After a silence longer than the stream's period the target stood still: a hold, never a move.
          fail(at.str() + model.joints()[size_t(j)].name + " moved again after the target stood still");
        } else if (moved && std::abs(vn - last.v[j]) > a * gap + p.velocity_change_tolerance_rad_s + 1e-9) {
          fail(at.str() + model.joints()[size_t(j)].name + " braked beyond the acceleration limit");
        }
      }
    }
    history.push_back({o.t_s, o.q, o.v});
    if (history.size() > 400) history.erase(history.begin(), history.begin() + 200);
    const int offset = o.arm == kManipulator ? 0 : pair.manipulatorDof();
    current.segment(offset, n) = o.q;
    kin.update(current);
    const DistanceReport d = collision.distances(kin);
    if (d.total_penetration_m > penetration + 1e-9 || (penetration == 0.0 && d.inCollision(0.0)))
      fail(at.str() + "collides: " + collision.describe(kin, d));
    penetration = std::min(penetration, d.total_penetration_m);
  }
  std::string report() const {
    std::string s;
    for (const auto& f : failures) s += "  " + f + "\n";
    return s;
  }

  const RobotPair& pair;
  DualArmKinematics kin;
  CollisionModel collision;
  SafetyGateParams p;
  Eigen::VectorXd current;
  double penetration = 0.0;
  struct Sent {
    double t;
    Eigen::VectorXd q, v;
  };
  std::vector<Sent> sent[2];
  std::vector<std::string> failures;
  long failure_count = 0, count = 0, forwarded = 0;
  double worst_velocity_ratio = 0.0, worst_acceleration = 0.0;
};

long latchingRefusals(const SafetyGate& gate) {
  long n = 0;
  for (int v = 0; v < static_cast<int>(Violation::kCount); ++v)
    if (countsTowardLatch(static_cast<Violation>(v))) n += gate.refusals(static_cast<Violation>(v));
  return n;
}

/// Feeds `samples` joint states of both arms at `theta`, 8 ms apart from t; returns the time after them.
double feedJointStates(SafetyGate& gate, const RobotPair& pair, const Eigen::VectorXd& theta, double t,
                       int samples = 4) {
  for (int k = 0; k < samples; ++k, t += 0.008) {
    gate.observeJointState(kManipulator, theta.head(pair.manipulatorDof()), t, t);
    gate.observeJointState(kCameraArm, theta.tail(pair.cameraDof()), t, t);
  }
  return t;
}

}  // namespace

TEST(SafetyGate, AnArmMeasuredJustBeyondALimitIsNamedWithTheExcess) {
  // Measured 1.2e-7 rad beyond the elbow's limit: no start, and the reason shows that it is beyond.
  Rig r;
  SafetyGate gate(r.pair, r.scene, SafetyGateParams());
  Eigen::VectorXd theta = r.start;
  theta[2] = r.pair.manipulator.model.joints()[2].upper + 1.2e-7;
  const double t = feedJointStates(gate, r.pair, theta, 0.0);
  EXPECT_FALSE(gate.startIfReady(t));
  EXPECT_NE(gate.notReadyToStart(t).find("the manipulator's joint 'elbow_joint' is measured at 3.141593 rad, "
                                         "beyond its limits [-3.141593, 3.141593] by 1.2e-07 rad"),
            std::string::npos)
      << gate.notReadyToStart(t);
}

TEST(SafetyGate, OneGlitchingJointStateIsNotBelievedAndNeverMovesTheArms) {
  Rig r;
  SafetyGateParams params;
  SafetyGate gate(r.pair, r.scene, params);
  OutputChecker check(r.pair, r.scene, params, r.start);
  double t = feedJointStates(gate, r.pair, r.start, 0.0);
  ASSERT_TRUE(gate.startIfReady(t)) << gate.notReadyToStart(t);
  check.restart(r.start, t);
  for (int k = 0; k < 10; ++k, t += 0.004) gate.tick(t), check.take(gate);
  // One sample with the shoulder pan 0.4 rad off (a glitching driver, a crafted message): not believed.
  Eigen::VectorXd glitch = r.manipulator();
  glitch[0] += 0.4;
  EXPECT_EQ(gate.observeJointState(kManipulator, glitch, t, t), JointStateVerdict::kImplausible);
  EXPECT_EQ(gate.implausibleJointStates(), 1);
  EXPECT_FALSE(gate.latched()) << gate.lastReason();
  for (int k = 0; k < 25; ++k, t += 0.004) {
    if (k % 2 == 0) gate.observeJointState(kManipulator, r.manipulator(), t, t);
    gate.tick(t);
    check.take(gate);
  }
  EXPECT_TRUE(gate.safe(kManipulator).isApprox(r.manipulator())) << "the glitch moved the held arm";
  EXPECT_EQ(check.failure_count, 0) << check.report();
  // The arm really is somewhere else (three samples in a row agree): latched, and the gate stops sending
  // -- neither back to where it had the arm nor to the measurement.
  for (int k = 0; k < 3; ++k, t += 0.008) gate.observeJointState(kManipulator, glitch, t, t);
  EXPECT_TRUE(gate.latched());
  EXPECT_TRUE(gate.silent());
  EXPECT_EQ(gate.lastViolation(), Violation::kTracking);
  EXPECT_NE(gate.lastReason().find("sending nothing"), std::string::npos) << gate.lastReason();
  check.take(gate);
  for (int k = 0; k < 25; ++k, t += 0.004) gate.tick(t);
  EXPECT_TRUE(gate.takeOutputs().empty()) << "a gate latched on tracking sent a command";
  EXPECT_FALSE(gate.submit(kManipulator, r.manipulator(), t).forwarded);
  // A reset needs believed joint states of arms at rest: refused while the arm moves, accepted at rest --
  // from where it is.
  Eigen::VectorXd moving = glitch;
  for (int k = 0; k < 4; ++k, t += 0.008) {
    moving[0] += 0.2 * 0.008;
    gate.observeJointState(kManipulator, moving, t, t);
    gate.observeJointState(kCameraArm, r.start.tail(r.pair.cameraDof()), t, t);
  }
  const std::string refused = gate.requestReset(t);
  EXPECT_NE(refused.find("is moving"), std::string::npos) << refused;
  EXPECT_TRUE(gate.latched());
  Eigen::VectorXd there = r.start;
  there.head(r.pair.manipulatorDof()) = moving;
  t = feedJointStates(gate, r.pair, there, t);
  EXPECT_EQ(gate.requestReset(t), "");
  EXPECT_FALSE(gate.latched());
  EXPECT_TRUE(gate.safe(kManipulator).isApprox(moving));
  check.restart(there, t);
  gate.tick(t);
  check.take(gate);
  EXPECT_EQ(check.failure_count, 0) << check.report();
}

TEST(SafetyGate, AResetIntoContactOnlyLetsTheArmsOut) {
  Rig r;
  SafetyGateParams params;
  params.violations_to_latch = 1000;
  SafetyGate gate(r.pair, r.scene, params);
  DualArmKinematics kin(r.pair);
  CollisionModel collision(kin, r.scene);
  // The manipulator measured a little inside an obstacle: lower the shoulder until it touches, 1 cm more.
  Eigen::VectorXd inside = r.start;
  auto penetration = [&](const Eigen::VectorXd& theta) {
    kin.update(theta);
    return collision.distances(kin).total_penetration_m;
  };
  for (int k = 0; k < 3000 && penetration(inside) < 0.01; ++k) inside[1] += 0.001;
  ASSERT_GT(penetration(inside), 0.005) << "no contact found below the start";
  double t = feedJointStates(gate, r.pair, inside, 0.0);
  ASSERT_TRUE(gate.startIfReady(t)) << gate.notReadyToStart(t);
  EXPECT_TRUE(gate.inContact());
  OutputChecker check(r.pair, r.scene, params, inside);
  check.restart(inside, t);
  // Deeper: refused as a collision. Out (up the penetration's gradient, slowly): forwarded until clear.
  Eigen::VectorXd q = inside.head(r.pair.manipulatorDof());
  Eigen::VectorXd deeper = q;
  deeper[1] += 0.002;
  t += 0.008;
  GateDecision d = gate.submit(kManipulator, deeper, t);
  EXPECT_EQ(d.violation, Violation::kCollision) << d.reason;
  EXPECT_NE(d.reason.find("a contact deepens"), std::string::npos) << d.reason;
  for (int k = 0; k < 20; ++k, t += 0.004) gate.tick(t);  // held again, no rejoin pending
  check.take(gate);
  double v = 0.0;
  int sent_out = 0;
  for (int k = 0; k < 400 && gate.inContact(); ++k) {
    t += 0.008;
    v = std::min(0.2, v + 10.0 * 0.008);
    q[1] -= v * 0.008;
    d = gate.submit(kManipulator, q, t);
    if (d.forwarded) ++sent_out;
    gate.tick(t);
    check.take(gate);
  }
  EXPECT_FALSE(gate.inContact()) << "the arm never got out: " << gate.lastReason();
  EXPECT_GT(sent_out, 3);
  EXPECT_EQ(check.failure_count, 0) << check.report();
}

TEST(SafetyGate, CommandsStampedFasterThanRealTimeAreHeldToTheLimitsInRealTime) {
  Rig r;
  SafetyGateParams params;
  SafetyGate gate(r.pair, r.scene, params);
  OutputChecker check(r.pair, r.scene, params, r.start);
  check.resetGate(gate, r.start, 0.0);
  // wrist_3: stamped 16 ms apart, arriving 2 ms apart, each step within the limits in the stamps' time
  // (ramping up at 20 rad/s^2 to 3 rad/s) -- 8x the limit in real time if sent as they come.
  Eigen::VectorXd q = r.manipulator();
  double t = 0.0, stamp = 0.0, v = 0.0;
  for (int k = 0; k < 40; ++k) {
    t += 0.002;
    stamp += 0.016;
    v = std::min(3.0, v + 20.0 * 0.016);
    q[5] += v * 0.016;
    Command c{kManipulator, q, stamp, t - stamp, 1, {}};
    gate.submit(c, t);
    // Sent only when the real-time limits allow: wake when the gate says.
    const double next = gate.nextReleaseS();
    if (next < t + 0.002) gate.poll(std::max(next, t));
    gate.tick(t);
    check.take(gate);
  }
  for (int k = 0; k < 100; ++k) {
    t += 0.004;
    gate.tick(t);
    check.take(gate);
  }
  EXPECT_EQ(check.failure_count, 0) << check.report();
  EXPECT_LE(check.worst_velocity_ratio, params.velocity_tolerance + 1e-6);
  EXPECT_GT(gate.deferred(), 0);
  EXPECT_GT(gate.refusals(Violation::kStale), 0) << "stamps running ahead of the gate's clock are stale";
  std::printf("stamped 16 ms / sent 2 ms: %ld sent (%ld forwarded), %ld deferred, worst real-time velocity "
              "%.3f x the limit, refusals %ld (stale %ld)\n",
              check.count, check.forwarded, gate.deferred(), check.worst_velocity_ratio, gate.violations(),
              gate.refusals(Violation::kStale));
}

TEST(SafetyGate, ASenderFarFasterThanRealTimeFillsABoundedQueue) {
  // Steps of 0.1 mrad in one instant of the gate's time: what the real-time limits allow is sent at once
  // (the acceleration from rest within a tick), the rest wait -- until the queue is full: then the next is
  // refused as stale (not counted), and nothing latches.
  Rig r;
  SafetyGate gate(r.pair, r.scene, {});
  gate.reset(r.start, 0.0);
  Eigen::VectorXd q = r.manipulator();
  int forwarded = 0, queued = 0;
  GateDecision d;
  for (int k = 1; k <= 1000; ++k) {
    q[0] += 1e-4;
    d = gate.submit(Command{kManipulator, q, 0.01 + 1e-4 * k, 0.0, 1, {}}, 0.01);
    forwarded += d.forwarded;
    queued += d.queued;
    if (!d.forwarded && !d.queued) break;
  }
  EXPECT_GT(forwarded, 10);
  EXPECT_EQ(queued, 128);
  EXPECT_EQ(d.violation, Violation::kStale) << d.reason;
  EXPECT_NE(d.reason.find("commands already wait"), std::string::npos) << d.reason;
  EXPECT_EQ(latchingRefusals(gate), 0);
  EXPECT_FALSE(gate.latched());
}

TEST(SafetyGate, ACommandFromWhichTheArmCouldNotStopBeforeALimitIsRefusedAndTheBrakeKeepsTheLimit) {
  Rig r;
  SafetyGateParams params;
  SafetyGate gate(r.pair, r.scene, params);
  Eigen::VectorXd theta = r.start;
  const double lower = r.pair.manipulator.model.joints()[5].lower;  // wrist_3: -2 pi
  theta[5] = lower + 0.6;
  gate.reset(theta, 0.0);
  OutputChecker check(r.pair, r.scene, params, theta);
  check.restart(theta, 0.0);
  // A sender driving wrist_3 at 3 rad/s into -2 pi (ramped at 20 rad/s^2, 8 ms commands): from 3 rad/s the
  // arm needs 0.11 rad to stop at 40 rad/s^2.
  Eigen::VectorXd q = theta.head(r.pair.manipulatorDof());
  double t = 0.0, v = 0.0;
  bool refused = false;
  for (int k = 0; k < 200 && q[5] > lower; ++k) {
    t += 0.008;
    v = std::min(3.0, v + 20.0 * 0.008);
    q[5] = std::max(lower, q[5] - v * 0.008);
    const GateDecision d = gate.submit(kManipulator, q, t);
    if (!d.forwarded && !refused) {
      refused = true;
      EXPECT_EQ(d.violation, Violation::kCannotStop) << d.reason;
      EXPECT_NE(d.reason.find("cannot stop before its limit -6.283185 rad"), std::string::npos) << d.reason;
      EXPECT_NE(d.reason.find(" rad beyond it)"), std::string::npos) << d.reason;
    }
    gate.tick(t);
    check.take(gate);
  }
  EXPECT_TRUE(refused);
  for (int k = 0; k < 100; ++k) {
    t += 0.004;
    gate.tick(t);
    check.take(gate);
  }
  EXPECT_EQ(check.failure_count, 0) << check.report();
  EXPECT_GE(gate.safe(kManipulator)[5], lower);
  EXPECT_EQ(gate.safeVelocity(kManipulator).norm(), 0.0);
  EXPECT_EQ(gate.brakeDeadStops(), 0);
  EXPECT_LE(check.worst_acceleration, params.acceleration_limit_rad_s2 * 1.0001 +
                                          params.velocity_change_tolerance_rad_s / params.tick_s);
}

namespace {

/// A solver-like sender: follows a reference (sinusoids on four joints, up to 1.3 rad/s) within 20 rad/s^2
/// at 8 ms, stamping with the gate's clock; re-syncs from where the gate holds the arm, like vpsc-solver.
struct Sender {
  Eigen::VectorXd q, v, q0;
  double next_s = 0.008;
  unsigned long long cycle = 0;
  Eigen::VectorXd reference(double t) const {
    Eigen::VectorXd r = q0;
    r[0] += 0.1 * std::sin(11.0 * t);
    r[3] += 0.1 * std::sin(13.0 * t + 1.0);
    r[4] += 0.1 * std::sin(9.0 * t + 2.0);
    r[5] += 0.1 * std::sin(12.0 * t + 3.0);
    return r;
  }
  Command step(const SafetyGate& gate, double t) {
    if (gate.holding(kManipulator) && (gate.safe(kManipulator) - q).cwiseAbs().maxCoeff() > 1e-4) {
      q = gate.safe(kManipulator);
      v.setZero();
    }
    const double T = 0.008;
    const Eigen::VectorXd desired = (reference(t + T) - q) / T;
    v += (desired - v).cwiseMax(-20.0 * T).cwiseMin(20.0 * T);
    v = v.cwiseMax(-2.0).cwiseMin(2.0);
    q += v * T;
    return Command{kManipulator, q, t, 0.0, 1, {++cycle, 0}};
  }
};

struct DeliveryResult {
  long latched_refusals = 0, holds_started = 0;
  bool latched = false;
  OutputChecker* check;
};

/// Runs the sender against the gate for duration_s with the given delivery: arrival(stamp) -> arrival time
/// or a negative number (lost). Ticks at 4 ms, wakes for releases. Returns what happened.
template <class Delivery>
DeliveryResult runDelivery(const Rig& r, SafetyGate& gate, OutputChecker& check, double duration_s,
                           Delivery&& arrival) {
  Sender sender;
  sender.q0 = r.manipulator();
  sender.q = sender.q0;
  sender.v = Eigen::VectorXd::Zero(sender.q.size());
  check.resetGate(gate, r.start, 0.0);
  std::vector<std::pair<double, Command>> in_flight;
  double t = 0.0, next_tick = 0.004;
  DeliveryResult result;
  bool was_holding = true;
  while (t < duration_s) {
    double next = std::min({next_tick, sender.next_s, gate.nextReleaseS()});
    for (const auto& f : in_flight) next = std::min(next, f.first);
    t = next;
    if (t >= sender.next_s) {
      Command c = sender.step(gate, sender.next_s);
      const double at = arrival(sender.next_s);
      if (at >= 0.0) in_flight.emplace_back(std::max(at, t), c);
      sender.next_s += 0.008;
    }
    std::stable_sort(in_flight.begin(), in_flight.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    while (!in_flight.empty() && in_flight.front().first <= t) {
      Command c = in_flight.front().second;
      c.age_s = t - c.stamp_s;
      gate.submit(c, t);
      in_flight.erase(in_flight.begin());
    }
    if (t >= next_tick) {
      gate.tick(t);
      next_tick += 0.004;
    } else {
      gate.poll(t);
    }
    check.take(gate);
    if (gate.holding(kManipulator) && !was_holding) ++result.holds_started;
    was_holding = gate.holding(kManipulator);
  }
  result.latched = gate.latched();
  result.latched_refusals = latchingRefusals(gate);
  return result;
}

}  // namespace

TEST(SafetyGate, DeliveryStallsBurstsAndJitterHoldAtMostAndNeverLatch) {
  Rig r;
  SafetyGateParams params;
  struct Case {
    const char* name;
    std::function<double(double)> arrival;
    bool may_hold;
  };
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> jitter(0.0, 0.006);
  // Stalls every 1.3 s from 0.5 s on: commands stamped in the stall arrive at its end (a burst) or are lost
  // but the newest (a keep-last-1 reader).
  auto stalled = [](double stamp, double length, double* end) {
    const double phase = std::fmod(stamp - 0.5, 1.3);
    if (stamp < 0.5 || phase > length) return false;
    *end = stamp - phase + length;
    return true;
  };
  std::vector<Case> cases = {
      {"regular delivery", [](double s) { return s + 0.0003; }, false},
      {"jitter 0-6 ms", [&](double s) { return s + jitter(rng); }, false},
      {"40 ms stall, then a burst", [&](double s) {
         double end;
         return stalled(s, 0.04, &end) ? end : s + 0.0003;
       }, false},
      {"40 ms stall, all but the newest lost", [&](double s) {
         double end;
         if (!stalled(s, 0.04, &end)) return s + 0.0003;
         return end - s < 0.008 ? end : -1.0;
       }, true},  // the newest is more than one cycle from the last sent: a hold, and the sender re-syncs
      {"100 ms stall, then a burst", [&](double s) {
         double end;
         return stalled(s, 0.1, &end) ? end : s + 0.0003;
       }, true},
      {"100 ms stall, all but the newest lost", [&](double s) {
         double end;
         if (!stalled(s, 0.1, &end)) return s + 0.0003;
         return end - s < 0.008 ? end : -1.0;
       }, true},
  };
  for (const Case& c : cases) {
    SafetyGate gate(r.pair, r.scene, params);
    OutputChecker check(r.pair, r.scene, params, r.start);
    const DeliveryResult res = runDelivery(r, gate, check, 4.0, c.arrival);
    EXPECT_FALSE(res.latched) << c.name << ": " << gate.lastReason();
    EXPECT_EQ(res.latched_refusals, 0) << c.name << ": " << gate.lastReason();
    EXPECT_EQ(check.failure_count, 0) << c.name << ":\n" << check.report();
    EXPECT_GT(check.forwarded, 300) << c.name << ": the arm should follow most of the time";
    if (!c.may_hold) {
      EXPECT_LE(res.holds_started, 1) << c.name << ": " << gate.lastReason();
    }
    std::printf("%-38s sent %5ld (forwarded %4ld), deferred %4ld, holds %ld, refused %ld (stale %ld, rejoin "
                "%ld), worst real-time velocity %.3f x the limit\n",
                c.name, check.count, check.forwarded, gate.deferred(), res.holds_started, gate.violations(),
                gate.refusals(Violation::kStale), gate.refusals(Violation::kRejoin),
                check.worst_velocity_ratio);
  }
}

TEST(SafetyGate, FollowsOneWriterAndRefusesASecondOneWithoutLatching) {
  Rig r;
  SafetyGateParams params;
  SafetyGate gate(r.pair, r.scene, params);
  OutputChecker check(r.pair, r.scene, params, r.start);
  check.resetGate(gate, r.start, 0.0);
  Eigen::VectorXd q = r.manipulator();
  double t = 0.0, v = 0.0;
  long first_forwarded = 0;
  for (int k = 0; k < 100; ++k) {
    t += 0.008;
    v = std::min(0.3, v + 10.0 * 0.008);
    q[0] += v * 0.008;
    if (gate.submit(Command{kManipulator, q, t, 0.0, 1, {}}, t).forwarded) ++first_forwarded;
    // A second writer interleaving a path of its own, and one command of it stamped 0.09 s ahead.
    Eigen::VectorXd other = q;
    other[0] += (k % 2 ? 0.001 : -0.001);
    const GateDecision d = gate.submit(Command{kManipulator, other, t + 0.004 + (k == 50 ? 0.09 : 0.0), 0.0, 2, {}}, t + 0.004);
    EXPECT_EQ(d.violation, Violation::kSecondWriter) << k << ": " << d.reason;
    gate.tick(t + 0.004);
    check.take(gate);
  }
  EXPECT_EQ(first_forwarded, 100);
  EXPECT_FALSE(gate.latched()) << gate.lastReason();
  EXPECT_EQ(gate.refusals(Violation::kSecondWriter), 100);
  EXPECT_EQ(check.failure_count, 0) << check.report();
  // The first writer goes silent: the arm brakes and holds; the second one is taken up like a restarted
  // sender, from the held configuration.
  for (int k = 0; k < 30; ++k, t += 0.004) gate.tick(t), check.take(gate);
  ASSERT_TRUE(gate.holding(kManipulator));
  Eigen::VectorXd held = gate.safe(kManipulator);
  EXPECT_TRUE(gate.submit(Command{kManipulator, held, t, 0.0, 2, {}}, t).forwarded) << gate.lastReason();
  t += 0.008;
  EXPECT_TRUE(gate.submit(Command{kManipulator, held, t, 0.0, 2, {}}, t).forwarded) << gate.lastReason();
  EXPECT_FALSE(gate.holding(kManipulator));
  // Now the first writer is the second one.
  EXPECT_EQ(gate.submit(Command{kManipulator, held, t + 0.001, 0.0, 1, {}}, t + 0.001).violation,
            Violation::kSecondWriter);
}

TEST(SafetyGate, RandomHostileCommandStreamsNeverGetAnUnsafeCommandOut) {
  // Seeded random streams mixing smooth motion, jumps, NaN, reversals, limit and collision targets, wrong
  // sizes, stale, future and repeated stamps, second writers, bursts and gaps, and glitching joint states.
  Rig r;
  SafetyGateParams params;
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  long total_sent = 0;
  for (int run = 0; run < 12; ++run) {
    SafetyGate gate(r.pair, r.scene, params);
    OutputChecker check(r.pair, r.scene, params, r.start);
    check.resetGate(gate, r.start, 0.0);
    Eigen::VectorXd q = r.manipulator(), v = Eigen::VectorXd::Zero(q.size());
    double t = 0.0, stamp = 0.0;
    for (int k = 0; k < 600; ++k) {
      const double gap = u(rng) < 0.1 ? u(rng) * 0.06 : 0.002 + u(rng) * 0.01;
      t += gap;
      stamp += u(rng) < 0.1 ? u(rng) * 0.03 : gap;
      const double kind = u(rng);
      Eigen::VectorXd c = q;
      if (kind < 0.6) {  // smooth-ish: accelerate randomly
        for (Eigen::Index j = 0; j < v.size(); ++j) v[j] = std::clamp(v[j] + (u(rng) - 0.5) * 0.6, -2.0, 2.0);
        q += v * gap;
        q = q.cwiseMax(-6.0).cwiseMin(6.0);
        c = q;
      } else if (kind < 0.7) {
        c[static_cast<int>(u(rng) * double(c.size()))] += (u(rng) - 0.5) * 2.0;  // a jump
      } else if (kind < 0.75) {
        c[static_cast<int>(u(rng) * double(c.size()))] = std::nan("");
      } else if (kind < 0.8) {
        c = r.pair.manipulator.model.sampleConfiguration(rng);  // anywhere, maybe in collision
      } else if (kind < 0.85) {
        c = Eigen::VectorXd::Zero(int(u(rng) * 9));
      } else if (kind < 0.9) {
        c = gate.safe(kManipulator) - v * gap;  // a reversal
      } else if (kind < 0.95) {  // a glitching or relocated measurement
        Eigen::VectorXd m = gate.safe(kManipulator);
        m[static_cast<int>(u(rng) * double(m.size()))] += (u(rng) - 0.5);
        gate.observeJointState(kManipulator, m, t, t);
      }
      Command cmd{kManipulator, c, stamp, t - stamp + (u(rng) < 0.05 ? (u(rng) - 0.5) : 0.0),
                  u(rng) < 0.05 ? 2u : 1u, {}};
      gate.submit(cmd, t);
      if (gate.latched() && u(rng) < 0.05) {
        t = feedJointStates(gate, r.pair, check.current, t);
        if (gate.requestReset(t).empty()) check.restart(check.current, t);
      }
      const double next = gate.nextReleaseS();
      if (next < t + 0.004) gate.poll(std::max(t, next));
      gate.tick(t);
      check.take(gate);
    }
    EXPECT_EQ(check.failure_count, 0) << "run " << run << ":\n" << check.report();
    total_sent += check.count;
  }
  EXPECT_GT(total_sent, 1000);
}

// ---- Found by the outside review of the new gate ------------------------------------------------------

TEST(SafetyGate, FullSpeedDrivesIntoLimitsAndObstaclesBrakeWithinTheLimitAndNeverStopDead) {
  // Every one of the first four joints of each arm, both ways, from two starts, ramped at 38 rad/s^2 to its
  // velocity limit, one command per 4 ms, until the gate refuses (a limit or a contact it could not stop
  // before); then it brakes. Before: the brake reached limits at ~0.8 rad/s and stopped dead (175 rad/s^2),
  // and 9 of 12 approaches to obstacles ended in a dead stop.
  Rig r;
  SafetyGateParams params;
  long refused = 0, runs = 0;
  for (int base = 0; base < 2; ++base) {
    for (int arm = 0; arm < 2; ++arm) {
      for (int j = 0; j < 4; ++j) {
        for (const double dir : {-1.0, 1.0}) {
          const Eigen::VectorXd theta = base ? r.pair.startConfiguration() : r.start;
          SafetyGate gate(r.pair, r.scene, params);
          gate.reset(theta, 0.0);
          if (gate.inContact()) continue;
          OutputChecker check(r.pair, r.scene, params, theta);
          check.restart(theta, 0.0);
          const RobotModel& model = arm == kManipulator ? r.pair.manipulator.model : r.pair.camera_arm.model;
          Eigen::VectorXd q = arm == kManipulator ? theta.head(r.pair.manipulatorDof())
                                                  : theta.tail(r.pair.cameraDof());
          double t = 0.0, v = 0.0;
          const double v_max = model.joints()[size_t(j)].max_velocity * 1.04;
          for (int k = 0; k < 1500; ++k) {
            t += 0.004;
            v = std::min(v_max, v + 38.0 * 0.004);
            q[j] += dir * v * 0.004;
            const GateDecision d = gate.submit(arm, q, t);
            gate.tick(t);
            check.take(gate);
            if (!d.forwarded && !d.queued) {
              ++refused;
              break;
            }
          }
          for (int k = 0; k < 60; ++k) {
            t += 0.004;
            gate.tick(t);
            check.take(gate);
          }
          ++runs;
          SCOPED_TRACE("base " + std::to_string(base) + " arm " + std::to_string(arm) + " joint " +
                       std::to_string(j) + " dir " + std::to_string(dir));
          EXPECT_EQ(gate.brakeDeadStops(), 0);
          EXPECT_EQ(check.failure_count, 0) << check.report();
        }
      }
    }
  }
  EXPECT_GE(runs, 16);  // the pair's own start is in contact in the box scene: only the scene's start counts
  EXPECT_GE(refused, runs / 2) << "most drives should end at a limit or an obstacle";
}

TEST(SafetyGate, ABrakeAfterTwoCommandsWithinATickKeepsTheRealTimeVelocity) {
  // Sawyer right_j3 at half its limit, a delivery stall, two commands 0.1-3 ms apart (both sent), then a
  // refused one: the brake's first step must still keep every real-time window (before: 1.29 x the limit).
  Rig r;
  SafetyGateParams params;
  double worst = 0.0;
  for (double stall = 0.0; stall < 0.03; stall += 0.004) {
    for (double delta = 0.0001; delta < 0.004; delta += 0.0009) {
      SafetyGate gate(r.pair, r.scene, params);
      gate.reset(r.start, 0.0);
      OutputChecker check(r.pair, r.scene, params, r.start);
      check.restart(r.start, 0.0);
      const double limit = r.pair.camera_arm.model.joints()[3].max_velocity * 1.05;
      Eigen::VectorXd q = r.start.tail(r.pair.cameraDof());
      double t = 0.0, stamp = 100.0, tick_at = 0.004, v = 0.0;
      auto send = [&](double at) {
        for (; tick_at <= at; tick_at += 0.004) gate.tick(tick_at), check.take(gate);
        const GateDecision d = gate.submit(Command{kCameraArm, q, stamp, 0.0, 1, {}}, at);
        check.take(gate);
        return d;
      };
      for (int k = 0; k < 100; ++k) {
        t += 0.004;
        stamp += 0.004;
        v = std::min(0.5 * limit, v + 35.0 * 0.004);
        q[3] += v * 0.004;
        send(t);
      }
      t += stall;
      for (const double at : {t, t + delta}) {
        stamp += 0.004;
        q[3] += v * 0.004;
        send(at);
      }
      Eigen::VectorXd bad = q;
      bad[0] = 10.0;  // beyond its limit: refused, the arm brakes
      stamp += 0.004;
      gate.submit(Command{kCameraArm, bad, stamp, 0.0, 1, {}}, t + delta + 0.0002);
      for (int k = 0; k < 40; ++k, tick_at += 0.004) gate.tick(tick_at), check.take(gate);
      EXPECT_EQ(check.failure_count, 0) << "stall " << stall << " delta " << delta << ":\n" << check.report();
      worst = std::max(worst, check.worst_velocity_ratio);
    }
  }
  EXPECT_LE(worst, params.velocity_tolerance + 1e-6);
}

TEST(SafetyGate, ASecondJointStateWriterAndAResetCannotMoveTheArms) {
  // Before: three samples of a second joint-state writer 0.2 rad off, then a reset request, made the gate
  // restart at the fake configuration and send a 0.2 rad step (the UR5 went 12 cm into the table).
  Rig r;
  SafetyGateParams params;
  SafetyGate gate(r.pair, r.scene, params);
  OutputChecker check(r.pair, r.scene, params, r.start);
  double t = feedJointStates(gate, r.pair, r.start, 0.0);
  ASSERT_TRUE(gate.startIfReady(t));
  check.restart(r.start, t);
  for (int k = 0; k < 10; ++k, t += 0.004) gate.tick(t), check.take(gate);
  Eigen::VectorXd fake = r.manipulator();
  fake[1] += 0.2;
  for (int k = 0; k < 3; ++k, t += 0.0012) {
    EXPECT_EQ(gate.observeJointState(kManipulator, fake, t, t, /*writer=*/7), JointStateVerdict::kForeign);
  }
  EXPECT_EQ(gate.foreignJointStates(), 3);
  t = feedJointStates(gate, r.pair, r.start, t);  // the real driver goes on
  EXPECT_EQ(gate.requestReset(t), "");            // at rest: accepted -- from where the gate holds the arms
  EXPECT_TRUE(gate.safe(kManipulator).isApprox(r.manipulator()));
  for (int k = 0; k < 10; ++k, t += 0.004) gate.tick(t), check.take(gate);
  EXPECT_EQ(check.failure_count, 0) << check.report();
  // The followed driver itself measures the arm 0.1 rad away (under the tracking tolerance): a reset of a
  // gate that is still sending does not move the command stream there -- refused.
  for (int k = 0; k < 4; ++k, t += 0.008) {
    Eigen::VectorXd off = r.manipulator();
    off[1] += 0.1 * (k + 1) / 4.0;
    gate.observeJointState(kManipulator, off, t, t);
    gate.observeJointState(kCameraArm, r.start.tail(r.pair.cameraDof()), t, t);
  }
  Eigen::VectorXd off_theta = r.start;
  off_theta[1] += 0.1;
  t = feedJointStates(gate, r.pair, off_theta, t);
  const std::string refused = gate.requestReset(t);
  EXPECT_NE(refused.find("from where the gate holds them"), std::string::npos) << refused;
  EXPECT_TRUE(gate.safe(kManipulator).isApprox(r.manipulator()));
}

TEST(SafetyGate, AWriterTheGateDoesNotFollowCannotLatchItWithUnreadableCommands) {
  // Before: the followed writer paused 60 ms, another sent three malformed commands, and the gate latched.
  Rig r;
  SafetyGate gate(r.pair, r.scene, {});
  gate.reset(r.start, 0.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(gate.refuseMalformed("unknown arm", 0.01 * k, /*writer=*/9).violation, Violation::kSecondWriter);
  }
  EXPECT_FALSE(gate.latched()) << "nobody followed yet: nothing unreadable counts";
  EXPECT_TRUE(gate.submit(Command{kManipulator, r.manipulator(), 0.05, 0.0, 1, {}}, 0.05).forwarded);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(gate.refuseMalformed("unknown arm", 0.12 + 0.01 * k, 9).violation, Violation::kSecondWriter);
  }
  EXPECT_FALSE(gate.latched());
  for (int k = 0; k < 3; ++k) gate.refuseMalformed("unknown arm", 0.2 + 0.01 * k, 1);  // the followed one
  EXPECT_TRUE(gate.latched());
}

TEST(SafetyGate, FromAStartInContactTheOtherArmCannotMakeANewContact) {
  // Before: with the UR5's tool 0.2 mm into the table, driving the Sawyer's right_j1 at 1.3 rad/s was refused
  // at the first deeper command, but the brake carried the arm into a new contact (right_l2 <-> head):
  // the penetration total grew from 0.22 to 1.9 mm.
  Rig r;
  SafetyGateParams params;
  params.violations_to_latch = 1000;
  DualArmKinematics kin(r.pair);
  CollisionModel collision(kin, r.scene);
  Eigen::VectorXd inside = r.start;
  auto penetration = [&](const Eigen::VectorXd& theta) {
    kin.update(theta);
    return collision.distances(kin).total_penetration_m;
  };
  for (int k = 0; k < 3000 && penetration(inside) < 0.0002; ++k) inside[1] += 0.0001;
  ASSERT_GT(penetration(inside), 0.0001);
  SafetyGate gate(r.pair, r.scene, params);
  gate.reset(inside, 0.0);
  ASSERT_TRUE(gate.inContact());
  OutputChecker check(r.pair, r.scene, params, inside);
  check.restart(inside, 0.0);
  for (const double dir : {1.0, -1.0}) {
    Eigen::VectorXd q = gate.safe(kCameraArm);
    double t = dir > 0 ? 0.0 : 5.0, v = 0.0;
    check.resetGate(gate, inside, t);
    for (int k = 0; k < 500; ++k) {
      t += 0.004;
      v = std::min(1.3, v + 30.0 * 0.004);
      q[1] += dir * v * 0.004;
      const GateDecision d = gate.submit(kCameraArm, q, t);
      gate.tick(t);
      check.take(gate);
      if (!d.forwarded && !d.queued) break;
    }
    for (int k = 0; k < 60; ++k) {
      t += 0.004;
      gate.tick(t);
      check.take(gate);
    }
  }
  EXPECT_EQ(check.failure_count, 0) << check.report();
  EXPECT_EQ(gate.brakeDeadStops(), 0);
}

TEST(SafetyGate, ARefusedCommandBrakesTheArmWithinTheLimitAndStoppedCommandsHoldWhereTheyStood) {
  Rig r;
  SafetyGateParams params;
  params.tick_s = 0.002;        // this test ticks at 2 ms
  params.rejoin_grace_s = 0.0;  // the jump below is the sender's own fault
  SafetyGate gate(r.pair, r.scene, params);
  auto rampUp = [&](double t0) {  // up to 0.6 rad/s on the first joint, commands every 8 ms
    gate.reset(r.start, t0);
    Eigen::VectorXd q = r.manipulator();
    double t = t0, v = 0.0;
    for (int k = 0; k < 30; ++k) {
      t += 0.008;
      v = std::min(0.6, v + 0.15);
      q[0] += v * 0.008;
      const GateDecision d = gate.submit(kManipulator, q, t);
      EXPECT_TRUE(d.forwarded) << k << ": " << d.reason << (d.queued ? "(queued)" : "");
      gate.tick(t);
    }
    return std::make_pair(t, q);
  };
  // A refused command (a jump): from the next tick the gate brakes -- the first step covers the time since
  // the last command and drops the tolerance, then the first joint slows by at most a*dt per tick, never
  // jumps (every sent command checked), and stops.
  auto [t, q] = rampUp(0.0);
  OutputChecker check(r.pair, r.scene, params, r.start);
  gate.takeOutputs();
  check.restart(r.start);
  // The checker starts from the ramp's last two sent commands (0.6 rad/s, 8 ms apart).
  Eigen::VectorXd before = gate.safe(kManipulator);
  before[0] -= 0.6 * 0.008;
  check.check(GateOutput{kManipulator, before, gate.safeVelocity(kManipulator), t - 0.008, true, {}});
  check.check(GateOutput{kManipulator, gate.safe(kManipulator), gate.safeVelocity(kManipulator), t, true, {}});
  Eigen::VectorXd jump = q;
  jump[0] += 0.3;
  t += 0.008;
  EXPECT_EQ(gate.submit(kManipulator, jump, t).violation, Violation::kVelocity);
  int moving_ticks = 0;
  for (int k = 0; k < 100; ++k) {
    t += 0.002;
    gate.tick(t);
    moving_ticks += gate.safeVelocity(kManipulator)[0] != 0.0;
    check.take(gate);
  }
  EXPECT_EQ(check.failure_count, 0) << check.report();
  EXPECT_GE(moving_ticks, 2) << "it should brake over about 12 ms, not stop at once";
  EXPECT_TRUE(gate.holding(kManipulator));
  EXPECT_EQ(gate.safeVelocity(kManipulator).norm(), 0.0);
  const Eigen::VectorXd held = gate.safe(kManipulator);
  gate.tick(t + 1.0);
  EXPECT_TRUE(gate.safe(kManipulator).isApprox(held));
  // The commands stop instead: after the timeout the arm's target has stood still for 50 ms -- the gate
  // holds it there and never starts it moving again.
  std::tie(t, q) = rampUp(10.0);
  const Eigen::VectorXd last = gate.safe(kManipulator);
  for (int k = 0; k < 100; ++k) {
    t += 0.002;
    gate.tick(t);
    EXPECT_TRUE(gate.safe(kManipulator).isApprox(last)) << k;
  }
  EXPECT_TRUE(gate.holding(kManipulator));
  EXPECT_EQ(gate.safeVelocity(kManipulator).norm(), 0.0);
  // A late command continuing from the old trajectory is a jump now: refused.
  q[0] += 0.3;
  EXPECT_FALSE(gate.submit(kManipulator, q, t + 1.0).forwarded);
}
