// The safety gate's core: what may be sent to the arms. Independent of the solver -- it shares the
// robot-pair and scene files and the geometry code, never the solver's state. DDS-free and clock-free: every
// call takes the gate's time (s, monotonic) from its caller; vpsc-safety-gate (components/vpsc-safety-gate)
// wraps it.
//
// Two clocks, two kinds of check. A command's *content* is checked in its sender's time (its stamps): joint
// limits, velocity and acceleration between the sender's consecutive commands, that the arm could still stop
// before a joint limit, and collision. A content fault is refused and counts toward the latch. *Timing* is
// checked in the gate's own time, on everything it sends: a command that would move a joint faster than its
// limit, or speed it up or reverse it faster than the acceleration limit, over any window of a tick or more
// since commands sent before, is not refused but deferred (queued) until it can be sent; stale, out-of-order,
// rejoin and second-writer commands are refused without counting. So a burst after a delivery stall is paced,
// never latched, and a sender whose stamps run faster than real time is held to the limits in real time.
//
// Commands leave the gate only through emit(), after those checks (forwarded ones) or as brakes and holds
// computed within them; docs/components/safety-gate.md#what-it-guarantees lists every guarantee with the
// test that checks it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"

namespace vpsc::safety {

struct SafetyGateParams {
  /// The gate's control period (1 / its rate, s): holds and brakes are sent at it, and it is the shortest
  /// window real-time velocities and accelerations are measured over (two commands sent within one tick
  /// may together move one tick's worth).
  double tick_s = 0.004;
  /// No command sent for an arm for this long (gate clock) -> it brakes and holds.
  double command_timeout_s = 0.05;
  /// Velocity limit factor on the URDF limits (both clocks).
  double velocity_tolerance = 1.05;
  /// Sender's time: the step between two of its commands is taken within [min_step_time_s,
  /// command_timeout_s] (a longer gap holds the arm anyway). max_step_time_s is the solver's longest cycle
  /// (2 / its rate): the first command from a held arm, and any one sent step, move at most that long a
  /// step's worth at the velocity limit.
  double min_step_time_s = 0.001;
  double max_step_time_s = 0.016;
  /// A command stamped further than this from the gate's wall clock (either way) is stale; so is a queued
  /// command older than this when its turn comes.
  double max_command_age_s = 0.1;
  /// Per joint, rad/s^2 (URDFs carry no acceleration limits): between consecutive commands in both clocks,
  /// the braking, and the stopping distance every sent command must leave before a joint limit.
  double acceleration_limit_rad_s2 = 40.0;
  /// A velocity change this small is always allowed (rad/s): at 1 ms steps a few microseconds of clock
  /// difference alone read as a large acceleration.
  double velocity_change_tolerance_rad_s = 0.1;
  /// A commanded configuration with any checked capsule pair closer than this is a collision (0: contact).
  double collision_clearance_m = 0.0;
  /// This many content faults within latch_window_s latch the gate (reset needed).
  int violations_to_latch = 3;
  double latch_window_s = 1.0;
  /// Joint states: older than this (gate clock) are not fresh; a (re)start needs fresh ones.
  double joint_state_timeout_s = 0.1;
  /// Believed joint states further than this from the last sent command: the gate latches and stops
  /// sending (the driver's own timeout holds the arm where it is).
  double tracking_tolerance_rad = 0.25;
  /// A joint-state sample further from the previous believed one than the velocity limit allows is
  /// implausible: ignored, unless this many in a row agree with each other (then the arm really is there).
  int consistent_joint_states = 3;
  /// How much later than its stamp says a joint-state sample may have been received (s): the stamps'
  /// spacing counts as elapsed time up to the receive spacing plus this (bursts after a stall).
  double joint_state_jitter_s = 0.02;
  /// A reset needs the measured arms slower than this (rad/s, every joint).
  double rest_velocity_rad_s = 0.05;
  /// A sender taken up after a hold (two commands sent in a row) stays on probation this long (s): its
  /// motion faults hold the arm without counting toward the latch. The solver learns of a hold from
  /// vpsc/safety_status and re-syncs to the measured arms -- a jump back from the commands the gate may
  /// already have taken up -- so the window must cover one status delivery and a solver cycle on a busy
  /// machine.
  double rejoin_grace_s = 0.25;
  /// A reset of a gate that is still sending (not latched on tracking) keeps its own configuration: the
  /// believed joint states must agree with it within this (rad), else the reset is refused.
  double reset_tolerance_rad = 0.02;
};

/// Why a command was refused (or deferred).
enum class Violation {
  kNone,
  // Content: counts toward the latch.
  kNotFinite,
  kMalformed,
  kWrongSize,
  kJointLimit,
  kVelocity,
  kAcceleration,
  kCannotStop,  ///< the arm could not stop before a joint limit within the acceleration limit
  kCollision,
  // Timing and state: refused (the arm holds), never latches.
  kStale,        ///< stamped too far from the gate's clock, out of order, or queued too long
  kRejoin,       ///< not continuing from an arm held after a timeout or the start, or a restart from the
                 ///< measured arm that the sender's commands had left
  kSecondWriter, ///< another writer's commands while the followed one is active
  kTracking,     ///< (not a command) the arms measured far from what the gate sent: latched, silent
  kLatched,
  kCount
};
const char* violationName(Violation v);
/// Content faults count toward the latch; timing faults only hold.
bool countsTowardLatch(Violation v);

/// Carried through the gate unchanged from a command to what is sent for it.
struct CommandTag {
  unsigned long long cycle = 0;     ///< sender's cycle number (0: the gate's own hold / brake)
  long long source_stamp_ns = 0;    ///< latency tracing
};

struct Command {
  int arm = 0;                      ///< kManipulator / kCameraArm
  Eigen::VectorXd q;                ///< rad, URDF order
  double stamp_s = 0.0;             ///< sender's stamp (s; only differences count)
  double age_s = 0.0;               ///< gate's wall clock - stamp (s)
  std::uint64_t writer = 1;         ///< which writer sent it (DDS publication handle); nonzero
  CommandTag tag;
};

struct GateDecision {
  bool forwarded = false;  ///< sent at once
  bool queued = false;     ///< accepted, waiting until it can be sent in real time
  Violation violation = Violation::kNone;
  std::string reason;      ///< "" unless refused; e.g. "manipulator: joint 'elbow_joint' at 3.5 rad, ..."
};

/// What the gate sends: one command for one arm at the gate's time t_s.
struct GateOutput {
  int arm = 0;
  Eigen::VectorXd q;  ///< rad
  Eigen::VectorXd v;  ///< rad/s over the time since the previous sent command (at least one tick)
  double t_s = 0.0;
  bool forwarded = false;  ///< a sender's command (else the gate's own brake / hold)
  CommandTag tag;
};

enum class JointStateVerdict { kBelieved, kImplausible, kReanchored, kForeign };

enum class GateState { kWaiting, kForwarding, kHolding, kLatched };
const char* gateStateName(GateState s);

class SafetyGate {
 public:
  /// Keeps references to pair and scene (they must outlive the gate). Throws ConfigError for bad params.
  SafetyGate(const RobotPair& pair, const Scene& scene, const SafetyGateParams& params);

  // ---- joint states -----------------------------------------------------------------------------------
  /// One measured sample of an arm, received at now_s, stamped stamp_s by its driver. A sample that jumps
  /// further than the velocity limit allows since the previous believed one is counted and not believed,
  /// until consistent_joint_states samples in a row agree (kReanchored). A believed sample far from what
  /// the gate last sent latches it (tracking) and stops it sending.
  /// It follows one joint-state writer per arm (writer: the DDS publication handle, nonzero): another one's
  /// samples are ignored (kForeign) while the followed one has been heard within joint_state_timeout_s.
  JointStateVerdict observeJointState(int arm, const Eigen::VectorXd& q, double now_s, double stamp_s,
                                      std::uint64_t writer = 1);
  /// Both arms believed, fresh, consistent and at rest: what a start or a reset needs ("" if so).
  std::string notReadyToStart(double now_s) const;

  // ---- start, reset -----------------------------------------------------------------------------------
  /// The first start, once notReadyToStart() is "": from the believed joint states. Returns whether it
  /// started.
  bool startIfReady(double now_s);
  /// An operator's reset request: accepted while latched, or with both arms held at rest, and only from
  /// believed, fresh, consistent joint states of arms at rest. "" if accepted, else why not. A gate latched
  /// on tracking (sending nothing) restarts from the believed joint states -- the drivers hold the arms
  /// there; any other keeps its own configuration, which the joint states must confirm
  /// (reset_tolerance_rad). From a configuration in contact, only commands that deepen no contact and
  /// touch nothing new pass.
  std::string requestReset(double now_s);
  /// Starts from a configuration at rest without any check (tests, simulations).
  void reset(const Eigen::VectorXd& theta, double now_s);
  bool initialized() const { return initialized_; }
  bool latched() const { return latched_; }
  /// Latched and sending nothing (tracking): the driver's timeout holds the arm.
  bool silent() const { return silent_; }
  GateState state() const;

  // ---- commands ---------------------------------------------------------------------------------------
  GateDecision submit(const Command& command, double now_s);
  /// A command on the gate's own clock (stamp = arrival, age 0, writer 1): tests and simulations.
  GateDecision submit(int arm, const Eigen::VectorXd& q, double now_s) {
    return submit(Command{arm, q, now_s, 0.0, 1, {}}, now_s);
  }
  GateDecision submit(int arm, const Eigen::VectorXd& q, double now_s, double stamp_s, double age_s) {
    return submit(Command{arm, q, stamp_s, age_s, 1, {}}, now_s);
  }
  /// A command the caller could not even read (unknown arm, joint names not the model's, a bad stamp): a
  /// content fault from the followed writer, nothing from another one.
  GateDecision refuseMalformed(const std::string& reason, double now_s, std::uint64_t writer = 1);

  /// Sends queued commands whose time has come. Call whenever the caller wakes (nextReleaseS()).
  void poll(double now_s);
  /// poll(), then: an arm without a command sent within the timeout brakes; braking and holding arms get
  /// their command sent. Call at the tick rate.
  void tick(double now_s);
  /// The earliest gate time a queued command can be sent (inf: nothing queued).
  double nextReleaseS() const;

  /// What was sent since the last call, in order.
  std::vector<GateOutput> takeOutputs();

  // ---- state ------------------------------------------------------------------------------------------
  /// The configuration last sent to the arm (or, before anything was sent, where it started).
  Eigen::VectorXd safe(int arm) const;
  const Eigen::VectorXd& safeVelocity(int arm) const { return out_[arm].v; }
  bool holding(int arm) const { return holding_[arm]; }
  long violations() const { return violations_total_; }
  long refusals(Violation v) const { return refusals_[static_cast<int>(v)]; }
  long implausibleJointStates() const { return implausible_joint_states_; }
  long foreignJointStates() const { return foreign_joint_states_; }
  long deferred() const { return deferred_; }
  /// Brakes stopped at once because a braking step would have collided (should stay 0: the stop
  /// configuration of every sent command is checked).
  long brakeDeadStops() const { return brake_dead_stops_; }
  const std::string& lastReason() const { return last_reason_; }
  Violation lastViolation() const { return last_violation_; }
  bool inContact() const { return in_contact_; }

 private:
  struct Queued {
    Eigen::VectorXd q, v_sender;  ///< v_sender: its velocity in the sender's time
    double arrival_s, age_at_arrival_s;
    std::uint64_t seq;
    CommandTag tag;
  };
  struct Sent {
    double t_s;
    Eigen::VectorXd q, v;
  };
  struct OutputState {
    Eigen::VectorXd q, v;
    double t_s = 0.0;
    std::deque<Sent> history;  ///< sent commands of the last history_s_ (real-time velocity windows)
  };
  struct Believed {
    bool have = false;
    Eigen::VectorXd q, v_measured;
    double t_s = 0.0, stamp_s = 0.0;
    int consistent = 0;           ///< believed samples in a row
    Eigen::VectorXd candidate;    ///< implausible samples that agree with each other
    double candidate_t_s = 0.0, candidate_stamp_s = 0.0;
    int candidate_count = 0;
  };

  GateDecision refuse(Violation v, const std::string& reason, double now_s);
  /// Whether q restarts a sender from where the arm is measured: every joint within one longest step
  /// (max_step_time_s at the velocity limit) of a fresh believed joint state, while the sender's previous
  /// command was more than one such step from it on some joint.
  bool restartFromMeasuredArm(int arm, const Eigen::VectorXd& previous, const Eigen::VectorXd& q,
                              double now_s) const;
  GateDecision checkContent(const Command& c, double now_s);
  /// Real-time checks against the arm's output state; "" if q may be sent at now_s (*v_out: its velocity).
  std::string timingFault(int arm, const Eigen::VectorXd& q, double now_s, Eigen::VectorXd* v_out) const;
  /// The checks at the time of sending that waiting cannot pass (collision, the stop path's contacts);
  /// Violation::kNone if fine. Called only after timingFault() passed.
  Violation sendFault(int arm, const Eigen::VectorXd& q, const Eigen::VectorXd& v, std::string* why);
  /// The first joint of the arm that, sent q with velocity v, could not stop before its limits (the
  /// tolerance dropped); -1 if every joint can.
  int jointThatCannotStop(int arm, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  /// One of the sender's longest cycles (max_step_time_s) at the joint's velocity limit (rad): the most any
  /// single step may move it.
  double longestStep(const JointInfo& joint) const;
  void emit(int arm, const Eigen::VectorXd& q, const Eigen::VectorXd& v, double now_s, bool forwarded,
            const CommandTag& tag);
  void release(int arm, double now_s);  ///< sends the arm's queued commands whose time has come
  /// The arm starts to hold at now_s (a refusal, a timeout, a latch): its brake goes on from the last sent
  /// velocity only if the motion is still live then -- a command was sent within the stream's own period.
  void startHolding(int arm, bool rejoin, double now_s);
  /// Velocity of q sent at now_s over the newest sent command at least one tick before (rad/s): two
  /// commands sent within a tick must not hide a fast motion behind a short time.
  Eigen::VectorXd windowVelocity(int arm, const Eigen::VectorXd& q, double now_s) const;
  bool motionLive(int arm, double now_s) const;
  void brake(int arm, double now_s);
  /// Contact-aware collision check of a configuration of both arms: "" if it may be sent. Clear of
  /// everything; or, while the sent configuration is in contact, no contact deeper and none new.
  std::string collisionFault(const Eigen::VectorXd& theta_new);
  /// Where the arm would be t_s into braking from (q, v) (the tolerance dropped at once, then the limit).
  Eigen::VectorXd brakePosition(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double t_s) const;
  void restart(const Eigen::VectorXd& theta, double now_s);
  bool plausible(const Eigen::VectorXd& from, double from_t, double from_stamp, int arm,
                 const Eigen::VectorXd& q, double now_s, double stamp_s) const;
  /// Where a joint at velocity v (rad/s) stops, relative to where it is, braking from now.
  double stoppingDistance(double v) const;
  DistanceReport distances(const Eigen::VectorXd& theta);
  Eigen::VectorXd theta() const;
  const char* armName(int arm) const;

  const RobotPair& pair_;
  SafetyGateParams params_;
  DualArmKinematics kin_;
  CollisionModel collision_;
  double history_s_;

  bool initialized_ = false, latched_ = false, silent_ = false, in_contact_ = false;
  OutputState out_[2];
  bool holding_[2] = {true, true};
  bool brake_fresh_[2] = {false, false};  ///< holding began since the last brake step: drop the tolerance
  bool brake_live_[2] = {false, false};   ///< the motion was live when holding began: brake, else hold
  std::deque<Queued> queue_[2];
  /// The sender's trajectory: its last accepted command (queued or sent).
  bool have_accepted_[2] = {false, false};
  Eigen::VectorXd accepted_q_[2], accepted_v_[2];
  double accepted_stamp_s_[2] = {0.0, 0.0};
  double accepted_dt_s_[2] = {0.0, 0.0};  ///< the sender's step that ended at it
  /// Held after the start or a timeout (not after a refusal): motion faults are rejoin until two commands
  /// in a row were sent.
  bool rejoin_[2] = {true, true};
  int taken_up_[2] = {0, 0};
  double following_since_s_[2] = {0.0, 0.0};  ///< when the arm last went from holding to following
  std::uint64_t next_seq_ = 1, last_sent_seq_[2] = {0, 0};
  GateDecision last_send_refusal_;
  std::uint64_t writer_ = 0;
  std::uint64_t joint_state_writer_[2] = {0, 0};
  double joint_state_writer_last_s_[2] = {-1e18, -1e18};
  double writer_last_s_ = -1e18;
  Believed believed_[2];
  std::vector<GateOutput> outbox_;
  std::vector<double> violation_times_s_;
  long violations_total_ = 0, implausible_joint_states_ = 0, foreign_joint_states_ = 0, deferred_ = 0,
       brake_dead_stops_ = 0;
  long refusals_[static_cast<int>(Violation::kCount)] = {};
  std::string last_reason_;
  Violation last_violation_ = Violation::kNone;
};

}  // namespace vpsc::safety
