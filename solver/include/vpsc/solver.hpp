// The dual-arm viewpoint solver: one NLopt SLSQP optimisation over theta = [theta_m; theta_c] per update,
// with the objective terms of objectives.hpp, the per-update joint-velocity clamp folded into the bounds, a
// manipulability floor per arm as inequality constraints, and a safety check of every result.
//
// Real-time contract: after construction and reset(), solve() and evaluate() do not allocate in the project's
// own code (NLopt allocates its SLSQP work arrays per call), never throw, and never return a configuration
// outside the joint limits, beyond the velocity clamp or the acceleration bound, non-finite, or in collision
// when the previous one was not (they brake to a hold instead and say why in the status). A hold brakes
// within the acceleration bound; only a braking step that would itself collide stops the arm at once.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "vpsc/collision.hpp"
#include "vpsc/objectives.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/solver_params.hpp"

struct nlopt_opt_s;

namespace vpsc {

enum class SolveStatus {
  kConverged,        ///< SLSQP met its tolerance
  kBudgetExhausted,  ///< stopped at the evaluation or time budget; the result is valid and safe
  kInvalidGoal,      ///< a goal was NaN/Inf/unnormalised or out of range; previous solution held
  kOptimizerFailed,  ///< NLopt failed or produced non-finite values; previous solution held
  kCollisionHeld,    ///< the result would collide; the previous (collision-free) solution held
  kInCollision,      ///< already in collision before this update; best effort to move out
  kInputsStale,      ///< the caller's inputs are stale (brakeToHold); braking to a hold
};
const char* solveStatusName(SolveStatus status);

/// Objective weights that replace the solver params' (a viewpoint mode's term set): (objective name, weight).
using WeightOverrides = std::vector<std::pair<std::string, double>>;

struct ObjectiveValue {
  const std::string* name = nullptr;
  double chi = 0.0;       ///< the term's raw value
  double loss = 0.0;      ///< groove(chi)
  double weighted = 0.0;  ///< weight * loss
};

struct SolveResult {
  SolveStatus status = SolveStatus::kConverged;
  const char* message = "";                ///< why the status (for logs); valid until the solver's next call
  Eigen::VectorXd theta;                   ///< the configuration to command, [theta_m; theta_c], rad
  int evaluations = 0;                     ///< objective evaluations used
  bool stopped_by_time = false;            ///< the wall-clock budget (time_budget_ms) ended the optimisation
  double solve_time_us = 0.0;              ///< wall clock of solve(), microseconds
  double objective = 0.0;                  ///< total weighted loss at theta
  std::vector<ObjectiveValue> objectives;  ///< per term at theta, in params order
  int joints_at_velocity_clamp = 0;        ///< joints that moved by their full v_max * dt
  double manipulability[2] = {0.0, 0.0};
  bool below_manipulability_floor = false;
  DistanceReport distances;  ///< clearances at theta
  bool held() const {
    return status == SolveStatus::kInvalidGoal || status == SolveStatus::kOptimizerFailed ||
           status == SolveStatus::kCollisionHeld || status == SolveStatus::kInputsStale;
  }
};

class DualArmSolver {
 public:
  /// `pair` and `scene` must outlive the solver. Throws ConfigError if the pair's occlusion links have no
  /// capsules or params are inconsistent. Starts at the pair's start configuration.
  DualArmSolver(const RobotPair& pair, const Scene& scene, SolverParams params);
  ~DualArmSolver();
  DualArmSolver(const DualArmSolver&) = delete;
  DualArmSolver& operator=(const DualArmSolver&) = delete;

  /// Sets the current configuration (e.g. measured joint states) and clears the history to it. Throws
  /// ConfigError if theta has the wrong size or violates the joint limits.
  void reset(const Eigen::VectorXd& theta);

  /// One update. Never throws.
  const SolveResult& solve(const EeGoal& ee_goal, const ViewpointGoal& view_goal);
  /// One update without goals (the caller's inputs are stale): the arms brake from their commanded velocity
  /// within the acceleration bound and then stay put. Status kInputsStale with `message` (static text).
  const SolveResult& brakeToHold(const char* message);
  /// The commanded joint velocity of the last update, rad/s ([manipulator; camera arm]).
  const Eigen::VectorXd& commandedVelocity() const { return velocity_; }

  /// Scales one objective's weight from now on (the arbiter's per-mode term set); 0 disables it.
  /// Throws ConfigError for a name not in the params' objective list.
  void setObjectiveWeight(const std::string& name, double weight);
  /// Sets every objective to its weight in the params file, then the overrides for the terms this solver
  /// has (overrides for terms not in its set are skipped: e.g. the ADC set has no cones). Allocation-free;
  /// throws ConfigError for a weight that is negative or not finite.
  void applyWeightOverrides(const WeightOverrides& overrides);
  double objectiveWeight(const std::string& name) const;

  /// The time to the previous solve's command, s: from now on each joint moves at most v_max * dt_s per solve
  /// (default and initial value: 1 / params.update_rate_hz). An event-driven caller (a cycle per new goal)
  /// sets the real elapsed time, so the commands keep within the velocity limits whatever the spacing.
  /// Allocation-free; throws ConfigError for dt_s outside (0, 1].
  void setCycleTime(double dt_s);
  double cycleTime() const { return cycle_dt_; }

  /// Caps the objective evaluations of the following solves at n (0: the params' max_evaluations again).
  /// Deterministic replay uses it to cut a solve where the recorded one was cut by its time budget.
  void setEvaluationLimit(int n);

  /// Freezes one arm (kManipulator or kCameraArm) at its current configuration from now on: the
  /// optimisation moves only the other arm (the ADC baseline, whose camera arm runs in its own optimisation
  /// and only reacts to the manipulator).
  void setArmFrozen(int arm, bool frozen);
  bool armFrozen(int arm) const { return frozen_[arm]; }

  // ---- Introspection, for tests and benchmarks ----
  /// Sets the goals used by evaluate() (solve() sets them itself). Returns false if they are invalid.
  bool setGoals(const EeGoal& ee_goal, const ViewpointGoal& view_goal);
  /// Total weighted objective at theta for the current goals and history; gradient into grad (size dof) if
  /// non-null, analytic or by central differences per params.gradient_mode.
  double evaluate(const Eigen::VectorXd& theta, Eigen::VectorXd* grad);
  /// One term's chi at theta (and d chi / d theta if grad is non-null), for gradient tests.
  double evaluateChi(int objective_index, const Eigen::VectorXd& theta, Eigen::VectorXd* grad);
  /// Manipulability of one arm at theta, with its gradient with respect to the full theta if grad non-null.
  double evaluateManipulability(int arm, const Eigen::VectorXd& theta, Eigen::VectorXd* grad);

  const SolverParams& params() const { return params_; }
  const RobotPair& pair() const { return pair_; }
  const SolveHistory& history() const { return history_; }
  const DualArmKinematics& kinematics() const { return kin_; }
  const CollisionModel& collision() const { return collision_; }

 private:
  static double nloptObjective(unsigned n, const double* z, double* grad, void* data);
  static double nloptManipulability(unsigned n, const double* z, double* grad, void* data);
  void thetaFromStep(const double* z);  ///< theta_eval_ = theta1 + max_step .* z
  double evaluateAnalytic(const Eigen::VectorXd& theta, double* grad);
  double evaluateValue(const Eigen::VectorXd& theta) { return evaluateAnalytic(theta, nullptr); }
  /// Value, and the gradient into grad (if non-null) analytically or by central differences per params.
  double evaluateInMode(const Eigen::VectorXd& theta, double* grad);
  /// Per-objective values, manipulability and `distances` (already computed at theta) into result_.
  /// Precondition: kin_ is at theta.
  void fillResult(const Eigen::VectorXd& theta, const DistanceReport& distances);
  /// Shifts the history by theta. Precondition: kin_ is at theta.
  void pushHistory(const Eigen::VectorXd& theta);
  /// Damped-least-squares joint step of the manipulator at theta1 for a world-frame twist (dp; dphi).
  void manipulatorDlsStep(const Eigen::Matrix<double, 6, 1>& twist, Eigen::Ref<Eigen::VectorXd> dq);
  void updateFeedforward(const EeGoal& goal);
  /// Brakes to a hold (see brakeToHold) with the given status.
  const SolveResult& hold(SolveStatus status, const char* message, std::chrono::steady_clock::time_point t0);
  /// Shifts the history by theta and records the velocity that moved there. Precondition: kin_ is at theta.
  void commit(const Eigen::VectorXd& theta);

  const RobotPair& pair_;
  SolverParams params_;
  DualArmKinematics kin_;
  CollisionModel collision_;
  std::vector<std::unique_ptr<Objective>> objectives_;
  std::vector<double> weights_;
  std::vector<int> occluder_capsules_;
  SolveHistory history_;
  EeGoal ee_goal_;
  EeGoal previous_goal_;
  bool has_previous_goal_ = false;
  ViewpointGoal view_goal_;
  ChiGradient scratch_;
  BodyWrenches total_wrench_[2];
  Eigen::VectorXd theta_eval_, grad_eval_, fd_theta_, lower_, upper_, x_, max_step_, ff_step_;
  /// SLSQP's scaled variables (theta - theta1) / max_step, and their bounds.
  Eigen::VectorXd z_, z_lower_, z_upper_;
  ManipulabilityWorkspace manip_ws_[2];
  Eigen::VectorXd no_grad_;  // size 0: "no gradient wanted"
  struct ConstraintData {
    DualArmSolver* solver;
    int arm;
    /// This update's floor: the params' floor, or the arm's manipulability at the previous solution if that
    /// is lower (a start below the floor may not get worse, but is not forced back in one step).
    double floor;
  } constraint_data_[2];
  struct NloptDeleter {
    void operator()(nlopt_opt_s* opt) const;
  };
  std::unique_ptr<nlopt_opt_s, NloptDeleter> opt_;
  SolveResult result_;
  /// result_.message for an invalid goal that names a joint (no allocation in solve()).
  char invalid_goal_text_[256] = "";
  int evaluations_ = 0;
  bool frozen_[2] = {false, false};
  double cycle_dt_ = 0.008;  ///< s, the velocity clamp's time step (setCycleTime)
  Eigen::VectorXd max_velocity_, xtol_step_;
  Eigen::VectorXd velocity_;  ///< rad/s, the commanded velocity of the last update (theta1 - theta2) / dt
};

}  // namespace vpsc
