// What vpsc-safety-gate decides around its core, DDS-free: which received message goes where (dropped before
// the start, refused as unreadable, submitted), the start from the measured arms, reset requests, when the
// control tick is due and when the node must wake, which events are worth a log line, and when
// vpsc/safety_status must be published. Like SafetyGate it never reads a clock: every call takes the gate's
// time (s, monotonic, 0 at the node's start) from its caller. The node (components/vpsc-safety-gate) only
// reads and writes DDS messages and words the status text.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "safety_gate.hpp"

namespace vpsc {
class YamlMap;
}

namespace vpsc::safety {

/// params/nodes/safety-gate.yaml (`pair` and `scene` are the node's: they are paths, resolved by the node).
struct SafetyGateNodeParams {
  /// Braking / holding commands per second (Hz); gate.tick_s is its period.
  double rate_hz = 250.0;
  SafetyGateParams gate;
  /// Every key, each checked against its range; an unknown, missing or out-of-range one throws ConfigError
  /// naming the file, the key, the value and what is valid.
  static SafetyGateNodeParams fromYaml(const YamlMap& map);
};

/// A joint-state sample as the node read it (names and sizes already checked against the pair).
struct ReceivedJointState {
  int arm = 0;               ///< kManipulator / kCameraArm
  Eigen::VectorXd q;         ///< rad, URDF order
  double stamp_s = 0.0;      ///< the driver's stamp (s; only differences count)
  std::uint64_t writer = 1;  ///< DDS publication handle, nonzero
};

/// A joint command as the node read it. `unreadable` says why it could not be read (unknown arm, invalid
/// stamp, joint names or counts not the model's); "" means `command` is filled -- a command with non-finite
/// positions is filled as it came, for the core to refuse and count as not finite.
struct ReceivedCommand {
  Command command;
  std::string unreadable;
};

/// One line for the node's log.
struct GateNotice {
  enum class Level { kInfo, kWarn, kError };
  Level level = Level::kInfo;
  std::string text;
};

/// Everything vpsc/safety_status carries, and what the node's status text is made of.
struct GateStatus {
  GateState state = GateState::kWaiting;
  bool initialized = false, latched = false, silent = false;
  bool holding[2] = {true, true};
  unsigned long long forwarded = 0;
  long refused = 0;  ///< every refusal, of every kind
  Violation last_violation = Violation::kNone;
  std::string last_reason;
  long refusals[static_cast<int>(Violation::kCount)] = {};
  long deferred = 0, implausible_joint_states = 0, foreign_joint_states = 0, brake_dead_stops = 0;
  /// Before the start: what it waits for (else "").
  std::string waiting_for;
  /// Commands dropped because the gate had not started (nothing to check them against).
  unsigned long long dropped_before_start = 0;
  /// Sending to the arms: started and not latched on tracking.
  bool sending() const { return initialized && !silent; }
};

class SafetyGateCycle {
 public:
  /// Keeps references to pair and scene (they must outlive it). Throws ConfigError for bad params.
  SafetyGateCycle(const RobotPair& pair, const Scene& scene, const SafetyGateNodeParams& params);

  /// A joint-state sample received at now_s. Then call startIfReady().
  void onJointState(const ReceivedJointState& sample, double now_s);
  /// After the joint states of a wake-up: the warning about samples not believed (at most one a second),
  /// and the first start once both arms are believed, fresh and at rest.
  void startIfReady(double now_s);
  /// A vpsc/safety_reset request from `requested_by`; every request is answered on vpsc/safety_status.
  void onReset(const std::string& requested_by, double now_s);
  /// A joint command received at now_s: dropped and counted before the start, refused as malformed when
  /// unreadable, else checked by the core.
  void onCommand(const ReceivedCommand& received, double now_s);
  /// Once per wake-up, after the inputs: the control tick when it is due (braking, holds, timeouts), else
  /// the release of deferred commands whose time has come. Returns whether it was a tick.
  bool step(double now_s);
  /// When the node must wake next (gate time): the next tick, or a deferred command's release if sooner.
  double nextWakeS() const;

  /// What to send on vpsc/safe_joint_commands since the last call, in order.
  std::vector<GateOutput> takeOutputs();
  /// Log lines since the last call, in order.
  std::vector<GateNotice> takeNotices();

  /// vpsc/safety_status is due: something the solver re-syncs on changed (state, holds, sending), a reset
  /// was answered, the start, a new refusal reason -- or a second since the last one.
  bool statusDue(double now_s) const;
  /// The status to publish; marks it published at now_s.
  GateStatus publishStatus(double now_s);
  GateStatus status() const;

  const SafetyGate& gate() const { return gate_; }
  unsigned long long forwarded() const { return forwarded_; }
  unsigned long long droppedBeforeStart() const { return dropped_before_start_; }

 private:
  /// A new refusal reason: logged once, and on the status at once.
  void noteReason();
  void notice(GateNotice::Level level, std::string text) { notices_.push_back({level, std::move(text)}); }

  SafetyGateNodeParams params_;
  SafetyGate gate_;
  double tick_s_;
  double next_tick_s_ = 0.0;  ///< the first tick is due at once
  unsigned long long forwarded_ = 0, dropped_before_start_ = 0;
  std::vector<GateOutput> outputs_;
  std::vector<GateNotice> notices_;
  std::string said_reason_, waiting_for_;
  bool status_dirty_ = true;
  double last_status_s_ = -std::numeric_limits<double>::infinity();
  GateState published_state_ = GateState::kWaiting;
  bool published_holding_[2] = {true, true}, published_silent_ = false;
  long said_implausible_ = 0, said_foreign_ = 0;
  double last_implausible_warning_s_ = -std::numeric_limits<double>::infinity();
};

}  // namespace vpsc::safety
