// What vpsc-arbiter decides every update, DDS-free and clock-free: which inputs are fresh, the
// ViewpointArbiter's input assembled from them, the viewpoint search and recovery requests and answers
// through a ViewSearchWorker, the goal and mode to publish. The node (components/vpsc-arbiter) only moves
// samples in and messages out; vpsc-eval-occlusion drives the same class in simulated time.
//
// Time: every call takes the caller's monotonic time in seconds (`now_s`, `received_s`); nothing here reads a
// clock (the worker measures its jobs' wall time for the logs only).
//
// Deterministic replay: decide() is the only place timing enters (freshness by receive time, dt, the update
// index); the search events are the worker's. A replay passes the recorded ArbiterDecisions to update()
// instead of decide()'s -- with the recorded search events, which the synchronous worker then follows.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "vpsc/dual_arm.hpp"
#include "vpsc/recovery.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/view_search_worker.hpp"
#include "vpsc/viewpoint_arbiter.hpp"

namespace vpsc {

class YamlMap;

/// How old (receiver's clock) an input may be and still be used.
struct ArbiterTimeouts {
  /// No visibility report for this long: the tool is assumed visible (search off), the status warns.
  double visibility_s = 0.25;
  /// No nudge / exploration command for this long: none.
  double operator_s = 0.25;
  /// No joint states (of the older arm) for this long: no viewpoint goal (the solver then holds).
  double joint_state_s = 0.2;
};

/// params/nodes/arbiter.yaml.
struct ArbiterNodeParams {
  std::string file;
  std::string pair_file, scene_file, viewpoint_file;  ///< resolved relative to `file`
  double rate_hz = 125.0;                             ///< viewpoint goals per second
  ArbiterTimeouts timeouts;
  unsigned long seed = 1;  ///< the recovery planner's random samples

  /// Validates every key (unknown ones refused); throws ConfigError naming the file, key, value and the
  /// valid range. Path keys are resolved relative to m.file().
  static ArbiterNodeParams load(const YamlMap& m);
  static ArbiterNodeParams loadFile(const std::string& path);
};

/// When the viewpoint search and the recovery planning run, and on which arms.
enum class SearchTiming {
  /// On the worker's thread: a request takes this update's arms, its answer goes into the first update after
  /// it is ready (the node: the goal stream never waits for a search).
  kBackground,
  /// Synchronously at the request, on this update's arms; the answer is taken in a later update (the next
  /// one, or the one the recorded decisions say: the node's --lockstep replay).
  kSynchronous,
  /// Simulated time (vpsc-eval-occlusion): the search takes no time -- a request of update k runs at the
  /// start of update k + 1, on that update's arms, and its answer is used in that update.
  kAtNextUpdate,
};

/// The viewpoint search's events in one update (vpsc_msgs::ComponentStep events).
struct SearchEvents {
  bool started = false;       ///< a search or recovery job was started
  bool answer_taken = false;  ///< a job's answer was taken (and given to the arbiter if still hidden)
};

/// Everything about one update that depends on timing: what StepLog records, and a replay passes back.
struct ArbiterDecisions {
  unsigned long long update = 0;  ///< the update's index (1, 2, ... in a run)
  double dt_s = 0.0;              ///< the arbiter's time step
  bool joints_fresh = false;      ///< both arms' joint states received within the timeout
  bool visibility_fresh = false;
  bool nudge_fresh = false;
  bool exploration_fresh = false;
  /// Unset (decide()): the worker decides -- a job starts when it is free, an answer is taken when ready.
  /// Set (a replay): only where the recording did (the worker must be synchronous).
  std::optional<SearchEvents> recorded_search;
};

/// What one update publishes, and what it did.
struct ArbiterStep {
  ArbiterDecisions decisions;  ///< as used (recorded_search as given)
  SearchEvents search;         ///< what the search did in this update (StepLog's events)
  /// Both arms' joint states have been received at least once (else the node is still waiting for them).
  bool joints_complete = false;
  /// False when the joint states are not fresh: nothing is published and the arbiter did not run.
  bool goal_published = false;
  /// The arbiter's output (valid when goal_published; the same object until the next update).
  const ArbiterOutput* output = nullptr;
  /// The mode, recovering or returning flag changed (or nothing was published before): publish vpsc/mode.
  bool mode_changed = false;
  /// The answer taken in this update while the tool was still hidden (given to the arbiter unless it is an
  /// error); its error, the plan's size and wall time are for the log. nullptr: none.
  const ViewSearchWorker::Result* answer = nullptr;
  /// Replay only: the recording started a search in this update but the arbiter asks for none.
  bool replay_diverged = false;
};

class ArbiterCycle {
 public:
  /// The longest step the arbiter integrates (s): after a stall (a suspended process, a long lockstep pause)
  /// the cone, distance and nudge rates must not jump by more than this much time's worth at once.
  static constexpr double kMaxDtS = 0.1;

  /// `pair` and `scene` must outlive the cycle. `seed` seeds the recovery planner; `period_s` is the
  /// first update's dt (there is no previous update to measure it from).
  ArbiterCycle(const RobotPair& pair, const Scene& scene, const ViewpointParams& viewpoint,
               const ArbiterTimeouts& timeouts, unsigned long seed, SearchTiming timing, double period_s);
  ArbiterCycle(const ArbiterCycle&) = delete;
  ArbiterCycle& operator=(const ArbiterCycle&) = delete;

  // ---- inputs, each with its receive time (s, the caller's monotonic clock) ----
  void takeVisibility(bool visible, double received_s);
  /// The operator's nudge direction, camera optical frame (the arbiter rejects non-finite ones and scales
  /// down long ones).
  void takeNudge(const Eigen::Vector3d& direction_camera, double received_s);
  /// Exploration on/off and the look-at point's velocity input, camera optical frame.
  void takeExploration(bool enabled, const Eigen::Vector3d& target_velocity_camera, double received_s);
  /// Both arms' joints [manipulator; camera arm] (rad), once both have been received; `received_s` is the
  /// older arm's latest sample's receive time. Throws std::invalid_argument for another size than the pair's.
  void takeJointStates(const Eigen::VectorXd& theta, double received_s);

  /// The decisions of an update at now_s from the inputs taken so far: freshness by receive time, dt since
  /// the previous decide() (at most kMaxDtS), the next update index.
  ArbiterDecisions decide(double now_s);
  /// Runs one update with `decisions` (decide()'s, or recorded ones).
  const ArbiterStep& update(const ArbiterDecisions& decisions);

  /// A new episode (the evaluation's next trial): the arbiter back to auto, the camera arm's history and any
  /// pending request forgotten, the recovery planner reseeded with `seed`. Not with kBackground timing.
  void reset(unsigned long seed);

  /// The job a kAtNextUpdate cycle will run at the start of the next update (kNone: none).
  ViewSearchWorker::Job pendingJob() const { return pending_; }
  ViewSearchWorker& worker() { return worker_; }
  const ViewpointArbiter& arbiter() const { return arbiter_; }
  long searchesStarted() const { return searches_; }
  long recoveryPlansStarted() const { return plans_; }

 private:
  bool startJob(ViewSearchWorker::Job job, const ArbiterOutput& out);

  const ArbiterTimeouts timeouts_;
  const SearchTiming timing_;
  const double period_s_;
  DualArmKinematics kin_;
  ViewpointArbiter arbiter_;
  ViewSearchWorker worker_;
  JointHistory history_;

  bool visible_ = false;
  Eigen::Vector3d nudge_camera_ = Eigen::Vector3d::Zero();
  bool explore_ = false;
  Eigen::Vector3d look_camera_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd theta_;
  bool joints_complete_ = false;
  // Receive times; -inf until the first sample (never fresh).
  double visibility_at_s_, nudge_at_s_, exploration_at_s_, joints_at_s_;

  double last_decide_s_;  ///< NaN before the first decide()
  unsigned long long next_update_ = 1;
  bool want_candidate_ = false, want_recovery_ = false;  ///< asked for, not started yet (worker busy)
  ViewSearchWorker::Job pending_ = ViewSearchWorker::Job::kNone;  ///< kAtNextUpdate
  ViewSearchWorker::Result found_;
  bool mode_published_ = false;
  ViewpointMode last_mode_ = ViewpointMode::kAuto;
  bool last_recovering_ = false, last_returning_ = false;
  long searches_ = 0, plans_ = 0;
  ArbiterStep step_;
};

}  // namespace vpsc
