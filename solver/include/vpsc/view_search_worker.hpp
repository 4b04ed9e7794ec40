// The viewpoint search (ViewpointSampler + CameraPathPlanner) and the camera arm's recovery planning
// (ViewRecovery) on a background thread with their own kinematics, so that a caller running at the control
// rate (vpsc-arbiter) never waits for them: request a job with a snapshot of the arms, poll for the answer
// in a later update and hand it to the ViewpointArbiter (which accepts a candidate or a plan in any update).
// The thread runs below the caller's priority (Linux nice 10): a planning burst on a small machine delays
// the next plan, not the solver's next cycle.
#pragma once

#include <Eigen/Core>
#include <condition_variable>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/recovery.hpp"
#include "vpsc/viewpoint_arbiter.hpp"
#include "vpsc/visibility.hpp"

namespace vpsc {

/// The viewpoint search and the recovery planner with their own kinematics, synchronous: what the
/// evaluation calls step by step, and what ViewSearchWorker runs on its thread.
class ViewSearch {
 public:
  /// `pair` and `scene` must outlive it.
  ViewSearch(const RobotPair& pair, const Scene& scene, const ViewpointParams& params);
  ViewSearch(const ViewSearch&) = delete;
  ViewSearch& operator=(const ViewSearch&) = delete;
  /// The viewpoint search's best candidate for the arms at theta = [manipulator; camera arm], skipping the
  /// surroundings of `avoid`; ranked by free-space path length (and led along the path) if use_path.
  ViewpointCandidate candidate(const Eigen::VectorXd& theta, const Eigen::Vector3d* avoid, int num_avoid,
                               bool use_path);
  /// (Re)builds the recovery's posture library for this manipulator configuration.
  void buildLibrary(const Eigen::VectorXd& theta_manipulator, std::mt19937_64& rng);
  /// Rebuilds it only if it was not built or was built for a manipulator more than 0.05 rad away.
  void buildLibraryIfMoved(const Eigen::VectorXd& theta_manipulator, std::mt19937_64& rng);
  /// ViewRecovery::plan from theta (the library must be built).
  bool plan(const Eigen::VectorXd& theta, unsigned long long avoided, std::mt19937_64& rng, RecoveryPlan* out,
            const JointHistory* history);
  ViewRecovery& recovery() { return recovery_; }
  const RobotPair& pair() const { return kin_.pair(); }

 private:
  DualArmKinematics kin_;
  CollisionModel collision_;
  VisibilityChecker checker_;
  ViewpointSampler sampler_;
  CameraPathPlanner planner_;
  ViewRecovery recovery_;
  Eigen::VectorXd library_manipulator_;  ///< the manipulator configuration the posture library was built for
};

class ViewSearchWorker {
 public:
  enum class Threading {
    kBackground,   ///< jobs run on the worker's thread (nice 10); answers are polled in a later update
    kSynchronous,  ///< request() runs the job before it returns (deterministic replay: vpsc-arbiter
                   ///< --lockstep)
  };
  /// `pair` and `scene` must outlive the worker. The recovery planner draws from a generator seeded with
  /// `seed`.
  ViewSearchWorker(const RobotPair& pair, const Scene& scene, const ViewpointParams& params,
                   unsigned long seed, Threading threading = Threading::kBackground);
  ~ViewSearchWorker();  ///< waits for a running job to finish
  ViewSearchWorker(const ViewSearchWorker&) = delete;
  ViewSearchWorker& operator=(const ViewSearchWorker&) = delete;

  enum class Job { kNone, kCandidate, kRecovery };
  /// Starts a job for the arms at theta = [manipulator; camera arm], skipping what `out` says was given up
  /// (avoid_W, avoided_postures); `history` is the camera arm's recent path (JointHistory::poses). False if a
  /// job is running or its answer has not been polled yet (ask again later).
  bool request(Job job, const Eigen::VectorXd& theta, const ArbiterOutput& out,
               const std::vector<CameraPosture>& history);

  struct Result {
    Job kind = Job::kNone;
    ViewpointCandidate candidate;  ///< kCandidate: the search's answer (found = false: none)
    RecoveryPlan plan;             ///< kRecovery: the plan (posture_index -1: none)
    double wall_ms = 0.0;          ///< how long the job took
    std::string error;             ///< non-empty if the job failed (an exception); the answer is then empty
  };
  /// The answer of a finished job, once. False while none is ready.
  bool poll(Result* out);
  bool busy() const;
  /// False if the thread's priority could not be lowered (then it competes with the caller).
  bool lowPriority() const;
  /// A new episode (the evaluation's next trial; no job may be running): the recovery's episode state
  /// (ViewRecovery::resetEpisode) and any unpolled answer are dropped, the planner's generator is reseeded.
  void startEpisode(unsigned long seed);
  /// The search itself, for a caller that prepares it between jobs (the evaluation builds the posture
  /// library from its own seed, so that every evaluation thread plans on the same one). No job may be
  /// running.
  ViewSearch& search();

 private:
  void loop();
  Result runJob(Job job);  // on the inputs request() stored

  ViewSearch search_;
  JointHistory history_log_;
  bool use_path_;
  std::mt19937_64 rng_;
  bool low_priority_ = true;  ///< set by the thread before `started_`
  bool started_ = false;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  Job job_ = Job::kNone;  ///< running (or waiting to run)
  bool ready_ = false;    ///< result_ holds an answer not yet polled
  // The job's inputs: written by request() only while no job runs.
  Eigen::VectorXd theta_;
  Eigen::Vector3d avoid_[ArbiterOutput::kMaxAvoid];
  int num_avoid_ = 0;
  unsigned long long avoided_postures_ = 0;
  std::vector<CameraPosture> history_;
  Result result_;
  std::thread thread_;  // started in the constructor body (kBackground), after every member is built
};

}  // namespace vpsc
