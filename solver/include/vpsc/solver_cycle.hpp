// One cycle of the vpsc-solver node, DDS-free: everything the node decides around DualArmSolver -- when a
// cycle is due (timer or a cycle per EE goal), which inputs are fresh, when to re-sync to the measured
// joints, holding position (saying which input is stale), the solve and what to publish. Inputs arrive as
// core types with their receive time; every time is passed in by the caller (seconds on the caller's
// monotonic clock), none is read here. vpsc-solver wraps it in DDS; tests and the in-process replay drive it
// directly.
//
// A cycle is decide() -- the timing-dependent decisions (SolverDecisions, what the step log records) -- then
// run(decisions). Deterministic replay skips decide() and runs the recorded decisions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

#include "vpsc/dual_arm.hpp"
#include "vpsc/solver.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {

/// params/nodes/solver.yaml (the node's own settings; the objectives are in the `solver` file).
struct SolverNodeParams {
  enum class Trigger {
    kTimer,   ///< cycles at rate_hz
    kEeGoal,  ///< a cycle as soon as a new EE goal arrives (at most 1 kHz), the timer while none do
  };
  std::string file;         ///< the params file it was loaded from
  std::string solver_file;  ///< `solver`: the objectives file, resolved relative to `file`
  double rate_hz = 125.0;   ///< timer: cycles per second; ee_goal: the cycle rate while no goals arrive
  Trigger trigger = Trigger::kEeGoal;
  double ee_goal_timeout_s = 0.25;         ///< no EE goal received for this long: hold position
  double viewpoint_goal_timeout_s = 0.25;  ///< no viewpoint goal received for this long: hold position
  double joint_state_timeout_s = 0.1;      ///< the older arm's joint state this old: hold position
  double resync_tolerance_rad = 0.1;       ///< arms this far from the last command: restart from them

  /// Reads and validates a node params map (keys: pair, scene, solver, rate_hz, trigger and the timeouts;
  /// `pair` and `scene` are the node's and are not read here). Throws ConfigError naming the file, the key,
  /// the value and the valid range.
  static SolverNodeParams load(const YamlMap& m);
  static SolverNodeParams loadFile(const std::string& path) { return load(YamlMap::loadFile(path)); }
};

/// A message stamp (vpsc_msgs::Time) as received: compared field by field, never normalised.
struct Stamp {
  int32_t sec = 0;
  uint32_t nanosec = 0;
  bool operator==(const Stamp& o) const { return sec == o.sec && nanosec == o.nanosec; }
  bool operator!=(const Stamp& o) const { return !(*this == o); }
};

/// The decisions of one cycle: exactly what the step log records (vpsc_msgs::ComponentStep), and what a
/// replay gives back to run() instead of deciding again.
struct SolverDecisions {
  unsigned long long cycle = 0;     ///< the cycle's index (JointCommand.cycle)
  Stamp stamp;                      ///< the stamp of the cycle's outputs
  double dt_s = 0.0;                ///< the cycle time measured (a re-sync solves with one period instead)
  bool joint_states_fresh = false;  ///< both arms' joint states (listed as two inputs)
  bool ee_goal_fresh = false;
  bool viewpoint_goal_fresh = false;
  bool resync = false;  ///< restart from the measured joints (STEP_RESYNC); the first cycle always does
  /// Replay: cut the solve at this many objective evaluations, where the recorded one was cut by its time
  /// budget (0: not cut). decide() leaves it 0; run() reports the live cut in SolverCycleOutput.
  uint32_t evaluation_limit = 0;
};

/// Which input made the cycle hold position (none: it solved).
enum class SolverHold {
  kNone,
  kWaitingForJointStates,  ///< not yet a joint state of both arms: nothing is commanded
  kJointStatesStale,
  kEeGoalStale,
  kViewpointGoalStale,
};

/// Why a cycle re-synced to the measured joints.
enum class SolverResync {
  kNone,
  kStart,        ///< the first cycle with both arms' joint states
  kOffset,       ///< the arms were more than resync_tolerance_rad from the last command
  kGateHolding,  ///< the safety gate holds the arms, more than kGateResyncToleranceRad from it
  kRecorded,     ///< replay: the recorded step says so
};

/// What one cycle publishes, and what it decided while running.
struct SolverCycleOutput {
  SolverHold hold = SolverHold::kNone;
  /// Status text: while holding, "<why>: holding position"; after a solve, the solver's message.
  std::string message;
  /// The solve's status (kInputsStale while holding; meaningless while waiting for joint states).
  SolveStatus status = SolveStatus::kInputsStale;
  /// Both arms' commands are to be published (false only before the first joint states of both arms).
  bool has_commands = false;
  Eigen::VectorXd command_rad;     ///< [manipulator; camera arm], rad
  Eigen::VectorXd velocity_rad_s;  ///< [manipulator; camera arm], rad/s
  Stamp source_stamp;              ///< the operator sample behind a new goal; zero otherwise
  /// The camera pose is published (after a solve, not while holding). World frame.
  bool has_camera_pose = false;
  Eigen::Vector3d p_W_camera = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_W_camera = Eigen::Quaterniond::Identity();
  /// After a solve: the solver's result (valid until the next cycle), and the tip's errors to the EE goal.
  const SolveResult* result = nullptr;
  double ee_position_error_m = 0.0;
  double ee_orientation_error_rad = 0.0;
  // Decisions taken while running, for the step log and the log lines.
  SolverResync resync = SolverResync::kNone;
  double resync_offset_rad = 0.0;  ///< max |measured - last command| when it re-synced
  /// The time budget cut the solve at this many evaluations (0: it did not): the step's evaluation_limit.
  uint32_t evaluation_limit = 0;
};

class SolverCycle {
 public:
  /// Held by the safety gate, the arms are where its hold commands put them (to round-off): an offset above
  /// this from the last command means the commands are not being followed -- re-sync at once.
  static constexpr double kGateResyncToleranceRad = 0.002;
  /// ee_goal trigger: at most one cycle per ms (1 kHz), whatever the goal rate.
  static constexpr double kMinCycleSpacingS = 0.001;
  /// ee_goal trigger: the cycle time the velocity clamp uses is the elapsed time, at least this (a burst of
  /// goals) and at most two periods (a pause: the first step after it is not a leap).
  static constexpr double kMinCycleTimeS = 0.001;
  static constexpr double kMaxCycleTimePeriods = 2.0;
  /// The goal interval estimate: a gap this long (the first goal, a pause) restarts it; otherwise it is
  /// smoothed with this weight on the newest interval (about ten goals' memory).
  static constexpr double kGoalIntervalRestartS = 0.25;
  static constexpr double kGoalIntervalSmoothing = 0.1;
  /// Goals count as flowing while the last one came within this; then the timer waits this many goal
  /// intervals (half an interval late) before it runs a cycle without a new goal.
  static constexpr double kGoalsFlowingS = 0.1;
  static constexpr double kOverdueGoalIntervals = 1.5;
  /// Replay: the per-solve time budget, ms. A replay must not depend on this machine's speed: evaluations
  /// alone bound each solve, and one the recording's budget cut is cut at its recorded evaluation count.
  static constexpr double kReplayTimeBudgetMs = 1000.0;

  /// `pair` and `scene` must outlive the cycle. The solver's update_rate_hz is replaced by the node's
  /// rate_hz (the velocity clamp per cycle follows the node's rate). `replay`: the solves are bounded by
  /// evaluations only (kReplayTimeBudgetMs). Throws ConfigError (see DualArmSolver).
  SolverCycle(const RobotPair& pair, const Scene& scene, SolverParams solver_params, SolverNodeParams params,
              bool replay = false);

  /// Starts the timing: the first cycle is due a period after now_s.
  void start(double now_s);

  // ---- inputs, each with its receive time (s, the caller's monotonic clock) ----
  /// One arm's measured joints (URDF order, checked by the caller), rad.
  void takeJointState(int arm, const Eigen::VectorXd& q_rad, double received_s);
  /// The EE goal with its header stamp and the operator sample behind it (source stamp).
  void takeEeGoal(const EeGoal& goal, const Stamp& stamp, const Stamp& source_stamp, double received_s);
  /// The arbiter's viewpoint goal and its weight overrides.
  void takeViewpointGoal(const ViewpointGoal& goal, const WeightOverrides& weights, double received_s);
  /// The safety gate's latest status (vpsc/safety_status). While it has started and holds an arm or is
  /// latched (its start, a timeout, a refusal, a latch), the arms do not follow the commands, so the cycle
  /// re-syncs at the tighter kGateResyncToleranceRad. Before the gate has started it holds nothing yet.
  struct GateState {
    bool initialized = false;
    bool latched = false;
    bool holding_manipulator = false;
    bool holding_camera_arm = false;
  };
  void takeSafetyStatus(const GateState& gate) {
    gate_holding_ = gate.initialized && (gate.latched || gate.holding_manipulator || gate.holding_camera_arm);
  }
  bool gateHolding() const { return gate_holding_; }

  // ---- the cycle ----
  /// When the next cycle is due at the latest (s): the caller waits until then or a new EE goal.
  double deadline_s() const { return deadline_s_; }
  /// The decisions of a cycle at now_s, with `stamp` for its outputs (the wall-clock stamp taken with now_s),
  /// or nothing when no cycle is due yet (then wait until deadline_s() again).
  std::optional<SolverDecisions> decide(double now_s, const Stamp& stamp);
  /// Runs the cycle the decisions describe (decide()'s, or a recording's). Never throws.
  const SolverCycleOutput& run(const SolverDecisions& decisions);

  // ---- state ----
  bool jointStatesComplete() const { return received_[0] && received_[1]; }
  const Eigen::VectorXd& measuredTheta() const { return theta_measured_; }
  const DualArmSolver& solver() const { return solver_; }
  const SolverNodeParams& params() const { return params_; }
  unsigned long long cycles() const { return cycle_; }

 private:
  SolverParams withNodeRate(SolverParams p, bool replay) const;

  SolverNodeParams params_;
  const RobotPair& pair_;
  DualArmSolver solver_;
  DualArmKinematics kin_;
  int nm_, nc_;
  double period_s_;
  std::string stale_messages_[3];  // joint states, EE goal, viewpoint goal: "<why>: holding position"

  // Inputs.
  Eigen::VectorXd theta_measured_;
  bool received_[2] = {false, false};
  double joint_state_received_s_[2] = {0.0, 0.0};
  EeGoal ee_goal_;
  Stamp ee_goal_stamp_, ee_goal_source_stamp_, last_cycle_ee_goal_stamp_;
  double ee_goal_received_s_ = -1e300, viewpoint_goal_received_s_ = -1e300;  // never
  ViewpointGoal viewpoint_goal_;
  WeightOverrides weights_, applied_weights_;
  bool weights_applied_ = false;
  bool gate_holding_ = false;
  bool new_ee_goal_ = false;

  // Timing.
  double last_cycle_s_ = 0.0, last_goal_cycle_s_ = -1.0, deadline_s_ = 0.0;
  double goal_interval_s_ = 0.0;  // measured EE goal interval (ee_goal trigger), 0: none yet

  // Commands.
  bool synced_ = false;
  Eigen::VectorXd command_;
  unsigned long long cycle_ = 0;
  SolverCycleOutput out_;
};

}  // namespace vpsc
