#include "vpsc/solver.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vpsc/errors.hpp"

namespace vpsc {

const char* solveStatusName(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kBudgetExhausted:
      return "budget_exhausted";
    case SolveStatus::kInvalidGoal:
      return "invalid_goal";
    case SolveStatus::kOptimizerFailed:
      return "optimizer_failed";
    case SolveStatus::kCollisionHeld:
      return "collision_held";
    case SolveStatus::kInCollision:
      return "in_collision";
    case SolveStatus::kInputsStale:
      return "inputs_stale";
  }
  return "unknown";
}

namespace {

constexpr double kCentralDifferenceStep = 1e-6;  // rad
constexpr double kQuaternionNormTolerance = 1e-3;
constexpr double kMaxNudgeNorm = 10.0;

/// nullptr if the goals are valid, else why not: static text, or `text` (of `size` chars) where the reason
/// names a camera-arm joint.
const char* validateGoals(const EeGoal& ee, const ViewpointGoal& v, const RobotModel& camera_arm, char* text,
                          size_t size) {
  if (!ee.position_W.allFinite()) return "end-effector goal position is not finite";
  if (!ee.orientation_W.coeffs().allFinite()) return "end-effector goal orientation is not finite";
  if (std::abs(ee.orientation_W.norm() - 1.0) > kQuaternionNormTolerance) {
    return "end-effector goal quaternion is not normalised (|q| must be 1 within 1e-3)";
  }
  if (!v.target_W.allFinite()) return "visual target is not finite";
  if (v.camera_position_goal_active && !v.camera_position_goal_W.allFinite())
    return "camera position goal is not finite";
  if (v.camera_posture_goal_active) {
    if (v.camera_posture_goal.size() != camera_arm.numJoints()) {
      std::snprintf(text, size, "camera posture goal has %ld joint values, the camera arm %d",
                    static_cast<long>(v.camera_posture_goal.size()), camera_arm.numJoints());
      return text;
    }
    for (int j = 0; j < camera_arm.numJoints(); ++j) {
      if (!std::isfinite(v.camera_posture_goal[j])) {
        const double value = v.camera_posture_goal[j];
        std::snprintf(text, size, "camera posture goal: camera arm joint %d '%s' = %s is not finite", j,
                      camera_arm.joints()[size_t(j)].name.c_str(),
                      std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf"));
        return text;
      }
    }
  }
  if (!(v.ee_blend >= 0.0 && v.ee_blend <= 1.0)) return "visual target ee_blend must be in [0, 1]";
  if (!(v.inner_cone_rad >= 0.0 && v.inner_cone_rad <= M_PI))
    return "inner cone radius must be in [0, pi] rad";
  if (!(v.outer_cone_rad >= v.inner_cone_rad && v.outer_cone_rad <= M_PI)) {
    return "outer cone radius must be in [inner cone radius, pi] rad";
  }
  if (!(v.goal_distance_m > 0.0 && std::isfinite(v.goal_distance_m)))
    return "camera goal distance must be > 0 m";
  if (!v.nudge_camera.allFinite() || v.nudge_camera.norm() > kMaxNudgeNorm) {
    return "camera nudge must be finite with norm <= 10";
  }
  return nullptr;
}

}  // namespace

DualArmSolver::DualArmSolver(const RobotPair& pair, const Scene& scene, SolverParams params)
    : pair_(pair),
      params_(std::move(params)),
      kin_(pair),
      collision_(kin_, scene),
      scratch_(kin_),
      total_wrench_{BodyWrenches(pair.manipulator.model.numBodies()),
                    BodyWrenches(pair.camera_arm.model.numBodies())},
      theta_eval_(Eigen::VectorXd::Zero(pair.dof())),
      grad_eval_(Eigen::VectorXd::Zero(pair.dof())),
      fd_theta_(Eigen::VectorXd::Zero(pair.dof())),
      lower_(Eigen::VectorXd::Zero(pair.dof())),
      upper_(Eigen::VectorXd::Zero(pair.dof())),
      x_(Eigen::VectorXd::Zero(pair.dof())),
      max_step_(Eigen::VectorXd::Zero(pair.dof())),
      ff_step_(Eigen::VectorXd::Zero(pair.manipulatorDof())),
      z_(Eigen::VectorXd::Zero(pair.dof())),
      z_lower_(Eigen::VectorXd::Zero(pair.dof())),
      z_upper_(Eigen::VectorXd::Zero(pair.dof())),
      manip_ws_{ManipulabilityWorkspace(pair.manipulatorDof()), ManipulabilityWorkspace(pair.cameraDof())} {
  if (params_.objectives.empty())
    throw ConfigError(params_.file + ": objectives: at least one objective is required");
  for (const ObjectiveSettings& s : params_.objectives) {
    objectives_.push_back(makeObjective(s.name, params_.terms));
    weights_.push_back(s.weight);
  }
  for (const std::string& link : pair.occlusion_links) {
    bool found = false;
    for (int i = 0; i < static_cast<int>(kin_.capsules.size()); ++i) {
      const WorldCapsule& w = kin_.capsules[i];
      if (w.arm == kManipulator && pair.manipulator.model.capsules()[w.model_index].link == link) {
        occluder_capsules_.push_back(i);
        found = true;
      }
    }
    if (!found) {
      throw ConfigError(pair.file + ": manipulator.occlusion_links: link '" + link +
                        "' has no collision capsule, so it cannot occlude; give it geometry or remove it");
    }
  }
  max_velocity_.resize(pair.dof());
  xtol_step_.resize(pair.dof());
  int k = 0;
  for (const RobotModel* m : {&pair.manipulator.model, &pair.camera_arm.model}) {
    for (const JointInfo& j : m->joints()) max_velocity_[k++] = j.max_velocity;
  }
  cycle_dt_ = params_.dt();
  max_step_ = max_velocity_ * cycle_dt_;

  result_.theta = Eigen::VectorXd::Zero(pair.dof());
  result_.objectives.resize(params_.objectives.size());
  for (size_t i = 0; i < params_.objectives.size(); ++i)
    result_.objectives[i].name = &params_.objectives[i].name;

  opt_.reset(nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(pair.dof())));
  if (!opt_) throw ConfigError("NLopt could not create an SLSQP optimiser");
  nlopt_opt opt = opt_.get();
  nlopt_set_min_objective(opt, &DualArmSolver::nloptObjective, this);
  nlopt_set_xtol_rel(opt, params_.xtol_rel);
  xtol_step_ = params_.xtol_abs * max_step_.cwiseInverse();  // rad -> scaled step units
  nlopt_set_xtol_abs(opt, xtol_step_.data());
  nlopt_set_maxeval(opt, params_.max_evaluations);
  nlopt_set_maxtime(opt, params_.time_budget_ms * 1e-3);
  const double floors[2] = {params_.manipulability_min_manipulator, params_.manipulability_min_camera_arm};
  for (int arm = 0; arm < 2; ++arm) {
    constraint_data_[arm] = ConstraintData{this, arm, floors[arm]};
    if (floors[arm] > 0.0) {
      nlopt_add_inequality_constraint(opt, &DualArmSolver::nloptManipulability, &constraint_data_[arm], 1e-8);
    }
  }
  reset(pair.startConfiguration());
}

DualArmSolver::~DualArmSolver() = default;

void DualArmSolver::setEvaluationLimit(int n) {
  nlopt_set_maxeval(opt_.get(), n > 0 ? std::min(n, params_.max_evaluations) : params_.max_evaluations);
}

void DualArmSolver::NloptDeleter::operator()(nlopt_opt_s* opt) const {
  nlopt_destroy(opt);
}

void DualArmSolver::reset(const Eigen::VectorXd& theta) {
  if (theta.size() != pair_.dof()) {
    throw ConfigError("reset: expected " + std::to_string(pair_.dof()) + " joint values, got " +
                      std::to_string(theta.size()));
  }
  pair_.manipulator.model.checkConfiguration(theta.head(pair_.manipulatorDof()), "reset (manipulator)");
  pair_.camera_arm.model.checkConfiguration(theta.tail(pair_.cameraDof()), "reset (camera arm)");
  history_.theta1 = history_.theta2 = history_.theta3 = theta;
  velocity_ = Eigen::VectorXd::Zero(pair_.dof());
  history_.capsule_a_prev_W.resize(kin_.capsules.size());
  history_.capsule_b_prev_W.resize(kin_.capsules.size());
  history_.ff0 = history_.ff1 = history_.ff2 = Eigen::VectorXd::Zero(pair_.dof());
  has_previous_goal_ = false;
  kin_.update(theta);
  pushHistory(theta);
  ee_goal_.position_W = kin_.p_W_tip;
  ee_goal_.orientation_W = Eigen::Quaterniond(kin_.R_W_tip);
  view_goal_ = ViewpointGoal();
  result_.theta = theta;
  result_.distances = collision_.distances(kin_);
  for (int arm = 0; arm < 2; ++arm) {  // the next update's manipulability floors start from here
    const RobotModel& model = kin_.model(arm);
    const Eigen::Vector3d p_tip = linkPose(kin_.data(arm), model.tip()).translation();
    result_.manipulability[arm] =
        manipulability(model, kin_.data(arm), model.tip().body, p_tip, manip_ws_[arm], no_grad_);
  }
}

void DualArmSolver::setObjectiveWeight(const std::string& name, double weight) {
  for (size_t i = 0; i < params_.objectives.size(); ++i) {
    if (params_.objectives[i].name == name) {
      if (!(weight >= 0.0 && std::isfinite(weight)))
        throw ConfigError("objective weight must be finite and >= 0");
      weights_[i] = weight;
      return;
    }
  }
  throw ConfigError("objective '" + name + "' is not in the objective list of " + params_.file);
}

void DualArmSolver::applyWeightOverrides(const WeightOverrides& overrides) {
  for (const ObjectiveSettings& o : params_.objectives) {
    double weight = o.weight;
    for (const auto& [name, w] : overrides) {
      if (name == o.name) weight = w;
    }
    setObjectiveWeight(o.name, weight);
  }
}

void DualArmSolver::setCycleTime(double dt_s) {
  if (!(dt_s > 0.0 && dt_s <= 1.0)) {
    throw ConfigError("solver cycle time must be in (0, 1] s, got " + std::to_string(dt_s));
  }
  if (dt_s == cycle_dt_) return;
  cycle_dt_ = dt_s;
  max_step_ = max_velocity_ * cycle_dt_;
  xtol_step_ = params_.xtol_abs * max_step_.cwiseInverse();
  nlopt_set_xtol_abs(opt_.get(), xtol_step_.data());
}

void DualArmSolver::setArmFrozen(int arm, bool frozen) {
  frozen_[arm == kManipulator ? 0 : 1] = frozen;
}

double DualArmSolver::objectiveWeight(const std::string& name) const {
  for (size_t i = 0; i < params_.objectives.size(); ++i) {
    if (params_.objectives[i].name == name) return weights_[i];
  }
  throw ConfigError("objective '" + name + "' is not in the objective list of " + params_.file);
}

bool DualArmSolver::setGoals(const EeGoal& ee_goal, const ViewpointGoal& view_goal) {
  if (validateGoals(ee_goal, view_goal, pair_.camera_arm.model, invalid_goal_text_,
                    sizeof invalid_goal_text_))
    return false;
  ee_goal_ = ee_goal;
  ee_goal_.orientation_W.normalize();
  view_goal_ = view_goal;
  return true;
}

double DualArmSolver::evaluateAnalytic(const Eigen::VectorXd& theta, double* grad) {
  kin_.update(theta);
  const ObjectiveContext ctx{kin_, collision_, ee_goal_, view_goal_, history_, theta, occluder_capsules_};
  if (grad) {
    total_wrench_[0].setZero();
    total_wrench_[1].setZero();
    grad_eval_.setZero();
  }
  double total = 0.0;
  for (size_t i = 0; i < objectives_.size(); ++i) {
    const double w = weights_[i];
    if (w == 0.0) continue;
    if (grad) scratch_.setZero();
    const double chi = objectives_[i]->chi(ctx, grad ? &scratch_ : nullptr);
    double dloss = 0.0;
    total += w * groove(chi, params_.objectives[i].groove, grad ? &dloss : nullptr);
    if (grad) {
      total_wrench_[0].addScaled(scratch_.wrench[0], w * dloss);
      total_wrench_[1].addScaled(scratch_.wrench[1], w * dloss);
      grad_eval_ += (w * dloss) * scratch_.theta;
    }
  }
  if (grad) {
    const int n0 = pair_.manipulatorDof();
    total_wrench_[0].backpropagate(pair_.manipulator.model, kin_.data(0), grad_eval_.head(n0));
    total_wrench_[1].backpropagate(pair_.camera_arm.model, kin_.data(1), grad_eval_.tail(pair_.cameraDof()));
    std::copy(grad_eval_.data(), grad_eval_.data() + grad_eval_.size(), grad);
  }
  return total;
}

double DualArmSolver::evaluateInMode(const Eigen::VectorXd& theta, double* grad) {
  if (!grad || params_.gradient_mode == GradientMode::kAnalytic) return evaluateAnalytic(theta, grad);
  fd_theta_ = theta;
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    fd_theta_[i] = theta[i] + kCentralDifferenceStep;
    const double fp = evaluateValue(fd_theta_);
    fd_theta_[i] = theta[i] - kCentralDifferenceStep;
    const double fm = evaluateValue(fd_theta_);
    fd_theta_[i] = theta[i];
    grad[i] = (fp - fm) / (2.0 * kCentralDifferenceStep);
  }
  return evaluateValue(theta);
}

double DualArmSolver::evaluate(const Eigen::VectorXd& theta, Eigen::VectorXd* grad) {
  return evaluateInMode(theta, grad ? grad->data() : nullptr);
}

double DualArmSolver::evaluateChi(int objective_index, const Eigen::VectorXd& theta, Eigen::VectorXd* grad) {
  kin_.update(theta);
  const ObjectiveContext ctx{kin_, collision_, ee_goal_, view_goal_, history_, theta, occluder_capsules_};
  scratch_.setZero();
  const double chi = objectives_.at(objective_index)->chi(ctx, grad ? &scratch_ : nullptr);
  if (grad) {
    *grad = scratch_.theta;
    scratch_.wrench[0].backpropagate(pair_.manipulator.model, kin_.data(0),
                                     grad->head(pair_.manipulatorDof()));
    scratch_.wrench[1].backpropagate(pair_.camera_arm.model, kin_.data(1), grad->tail(pair_.cameraDof()));
  }
  return chi;
}

double DualArmSolver::evaluateManipulability(int arm, const Eigen::VectorXd& theta, Eigen::VectorXd* grad) {
  kin_.update(theta);
  const RobotModel& model = kin_.model(arm);
  const Eigen::Vector3d p_tip = linkPose(kin_.data(arm), model.tip()).translation();
  if (!grad) {
    return manipulability(model, kin_.data(arm), model.tip().body, p_tip, manip_ws_[arm], no_grad_);
  }
  grad->setZero(theta.size());
  return manipulability(model, kin_.data(arm), model.tip().body, p_tip, manip_ws_[arm],
                        grad->segment(kin_.offset(arm), model.numJoints()));
}

// NLopt works on the scaled step z = (theta - theta1) / max_step, so every variable's box is [-1, 1] whatever
// the joint's velocity limit (the Sawyer's differ 3.5x, and the UR5's are twice the Sawyer's): SLSQP starts
// each update from an identity Hessian, which is only a sensible guess when the variables have comparable
// scales.
void DualArmSolver::thetaFromStep(const double* z) {
  for (Eigen::Index i = 0; i < theta_eval_.size(); ++i)
    theta_eval_[i] = history_.theta1[i] + max_step_[i] * z[i];
}

double DualArmSolver::nloptObjective(unsigned n, const double* z, double* grad, void* data) {
  auto* self = static_cast<DualArmSolver*>(data);
  ++self->evaluations_;
  self->thetaFromStep(z);
  const double f = self->evaluateInMode(self->theta_eval_, grad);
  if (grad) {
    for (unsigned i = 0; i < n; ++i) grad[i] *= self->max_step_[i];  // chain rule for the scaling
  }
  return f;
}

double DualArmSolver::nloptManipulability(unsigned n, const double* z, double* grad, void* data) {
  const auto* cd = static_cast<const ConstraintData*>(data);
  DualArmSolver* self = cd->solver;
  const int arm = cd->arm;
  self->thetaFromStep(z);
  self->kin_.update(self->theta_eval_);
  const RobotModel& model = self->kin_.model(arm);
  const Eigen::Vector3d p_tip = linkPose(self->kin_.data(arm), model.tip()).translation();
  const double floor = cd->floor;
  double m;
  if (grad) {
    self->grad_eval_.setZero();
    m = manipulability(model, self->kin_.data(arm), model.tip().body, p_tip, self->manip_ws_[arm],
                       self->grad_eval_.segment(self->kin_.offset(arm), model.numJoints()));
    for (unsigned i = 0; i < n; ++i) grad[i] = -self->grad_eval_[i] * self->max_step_[i];
  } else {
    m = manipulability(model, self->kin_.data(arm), model.tip().body, p_tip, self->manip_ws_[arm],
                       self->no_grad_);
  }
  return floor - m;  // NLopt's form: constraint(x) <= 0
}

void DualArmSolver::fillResult(const Eigen::VectorXd& theta, const DistanceReport& distances) {
  const ObjectiveContext ctx{kin_, collision_, ee_goal_, view_goal_, history_, theta, occluder_capsules_};
  double total = 0.0;
  for (size_t i = 0; i < objectives_.size(); ++i) {
    ObjectiveValue& v = result_.objectives[i];
    v.chi = objectives_[i]->chi(ctx, nullptr);
    v.loss = groove(v.chi, params_.objectives[i].groove, nullptr);
    v.weighted = weights_[i] * v.loss;
    total += v.weighted;
  }
  result_.objective = total;
  for (int arm = 0; arm < 2; ++arm) {
    const RobotModel& model = kin_.model(arm);
    const Eigen::Vector3d p_tip = linkPose(kin_.data(arm), model.tip()).translation();
    result_.manipulability[arm] =
        manipulability(model, kin_.data(arm), model.tip().body, p_tip, manip_ws_[arm], no_grad_);
  }
  result_.below_manipulability_floor =
      result_.manipulability[0] < params_.manipulability_min_manipulator - 1e-6 ||
      result_.manipulability[1] < params_.manipulability_min_camera_arm - 1e-6;
  result_.distances = distances;
}

void DualArmSolver::pushHistory(const Eigen::VectorXd& theta) {
  history_.ff2 = history_.ff1;
  history_.ff1 = history_.ff0;
  history_.ff0.setZero();  // until the next update computes its own
  history_.theta3 = history_.theta2;
  history_.theta2 = history_.theta1;
  history_.theta1 = theta;
  history_.camera_position_prev_W = kin_.p_W_camera;
  history_.camera_rotation_prev_W = kin_.R_W_camera;
  history_.visual_target_prev_W = kin_.p_W_visual_target;
  history_.manipulation_axis_prev_W = kin_.manipulation_axis_W;
  for (size_t i = 0; i < kin_.capsules.size(); ++i) {
    history_.capsule_a_prev_W[i] = kin_.capsules[i].a_W;
    history_.capsule_b_prev_W[i] = kin_.capsules[i].b_W;
  }
}

void DualArmSolver::manipulatorDlsStep(const Eigen::Matrix<double, 6, 1>& twist,
                                       Eigen::Ref<Eigen::VectorXd> dq) {
  constexpr double kDamping = 0.02;  // keeps the step bounded near singularities
  kin_.update(history_.theta1);
  auto& J = manip_ws_[kManipulator].J;
  pointJacobian(pair_.manipulator.model, kin_.data(kManipulator), kin_.tipBody(), kin_.p_W_tip, J);
  Eigen::Matrix<double, 6, 6> A = J * J.transpose();
  A.diagonal().array() += kDamping * kDamping;
  const Eigen::Matrix<double, 6, 1> y = A.ldlt().solve(twist);
  dq.noalias() = J.transpose() * y;
}

void DualArmSolver::updateFeedforward(const EeGoal& goal) {
  history_.ff0.setZero();
  if (params_.feedforward_max_speed_m_s > 0.0 && has_previous_goal_) {
    Eigen::Matrix<double, 6, 1> twist;
    twist.head<3>() = goal.position_W - previous_goal_.position_W;
    const Eigen::AngleAxisd rot(goal.orientation_W.toRotationMatrix() *
                                previous_goal_.orientation_W.toRotationMatrix().transpose());
    twist.tail<3>() = rot.angle() * rot.axis();
    // Cap the goal's speed (1 rad counted like 1 m): a jump is then smoothed like the paper's term would.
    const double step = twist.norm(), max_step = params_.feedforward_max_speed_m_s * cycle_dt_;
    if (step > max_step) twist *= max_step / step;
    manipulatorDlsStep(twist, ff_step_);
    history_.ff0.head(pair_.manipulatorDof()) = ff_step_;
  }
  previous_goal_ = goal;
  has_previous_goal_ = true;
}

void DualArmSolver::commit(const Eigen::VectorXd& theta) {
  velocity_ = (theta - history_.theta1) / cycle_dt_;
  pushHistory(theta);
}

const SolveResult& DualArmSolver::brakeToHold(const char* message) {
  const auto t0 = std::chrono::steady_clock::now();
  evaluations_ = 0;
  return hold(SolveStatus::kInputsStale, message, t0);
}

const SolveResult& DualArmSolver::hold(SolveStatus status, const char* message,
                                       std::chrono::steady_clock::time_point t0) {
  result_.status = status;
  result_.message = message;
  // Brake: every joint's speed falls by the acceleration bound per second (a stop at once would be an
  // acceleration of v / dt -- hundreds of rad/s^2 -- which the arms cannot do and the safety gate refuses).
  const double dv = params_.max_joint_acceleration_rad_s2 * cycle_dt_;
  x_ = history_.theta1;
  int k = 0;
  for (int arm = 0; arm < 2; ++arm) {
    for (const JointInfo& j : kin_.model(arm).joints()) {
      const double v = velocity_[k];
      const double slower = std::copysign(std::max(0.0, std::abs(v) - dv), v);
      x_[k] = std::clamp(history_.theta1[k] + slower * cycle_dt_, j.lower, j.upper);
      ++k;
    }
  }
  kin_.update(x_);
  DistanceReport d = collision_.distances(kin_);
  const double threshold = params_.collision_clearance_m;
  const bool was_clear = result_.distances.minClearance() >= threshold;  // the previous update's
  if (d.minClearance() < threshold &&
      (was_clear || d.total_penetration_m > result_.distances.total_penetration_m + 1e-9)) {
    // Braking would run into something (or deeper in): stop where the arm is.
    x_ = history_.theta1;
    kin_.update(x_);
    d = collision_.distances(kin_);
  }
  result_.theta = x_;
  result_.joints_at_velocity_clamp = 0;
  fillResult(result_.theta, d);
  commit(result_.theta);
  result_.evaluations = evaluations_;
  result_.solve_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return result_;
}

const SolveResult& DualArmSolver::solve(const EeGoal& ee_goal, const ViewpointGoal& view_goal) {
  const auto t0 = std::chrono::steady_clock::now();
  evaluations_ = 0;
  if (const char* why = validateGoals(ee_goal, view_goal, pair_.camera_arm.model, invalid_goal_text_,
                                      sizeof invalid_goal_text_))
    return hold(SolveStatus::kInvalidGoal, why, t0);
  setGoals(ee_goal, view_goal);
  updateFeedforward(ee_goal_);

  // Per-update bounds: joint limits intersected with the velocity clamp and the acceleration bound around
  // the previous command's velocity, and no faster towards a position limit than the arm could stop at it.
  const double a = params_.max_joint_acceleration_rad_s2, dt = cycle_dt_;
  int k = 0;
  for (int arm = 0; arm < 2; ++arm) {
    for (const JointInfo& j : kin_.model(arm).joints()) {
      if (frozen_[arm]) {
        lower_[k] = upper_[k] = history_.theta1[k];
        ++k;
        continue;
      }
      // Largest speed v with which, after this step (v dt), braking at a still stops before the limit:
      // v dt + v^2 / (2 a) = room.
      auto stoppable = [&](double room) {
        return a * (std::sqrt(dt * dt + 2.0 * std::max(0.0, room) / a) - dt);
      };
      const double v_max_up = std::min(max_velocity_[k], stoppable(j.upper - history_.theta1[k]));
      const double v_max_down = std::min(max_velocity_[k], stoppable(history_.theta1[k] - j.lower));
      double v_lo = std::max(-v_max_down, velocity_[k] - a * dt);
      double v_hi = std::min(v_max_up, velocity_[k] + a * dt);
      if (v_lo > v_hi) v_lo = v_hi = std::clamp(velocity_[k], -v_max_down, v_max_up);  // limits first
      lower_[k] = std::max(j.lower, history_.theta1[k] + v_lo * dt);
      upper_[k] = std::min(j.upper, history_.theta1[k] + v_hi * dt);
      ++k;
    }
  }
  z_lower_ = (lower_ - history_.theta1).cwiseQuotient(max_step_);
  z_upper_ = (upper_ - history_.theta1).cwiseQuotient(max_step_);
  nlopt_set_lower_bounds(opt_.get(), z_lower_.data());
  nlopt_set_upper_bounds(opt_.get(), z_upper_.data());

  // Below a manipulability floor (a random start can be): SLSQP would take its whole step to restore the
  // constraint, whatever the objective -- straight into the table, every update, each one held. Instead
  // the arm may not get worse than it is, and the objective is free to raise it.
  const double floors[2] = {params_.manipulability_min_manipulator, params_.manipulability_min_camera_arm};
  for (int arm = 0; arm < 2; ++arm) {
    constraint_data_[arm].floor = std::min(floors[arm], result_.manipulability[arm]);
  }
  const double previous_clearance = result_.distances.minClearance();
  const double previous_penetration = result_.distances.total_penetration_m;
  // Start where the previous command's velocity leads (the middle of the acceleration box; the previous
  // solution itself may be outside it), within the bounds.
  z_ = (velocity_ * cycle_dt_).cwiseQuotient(max_step_).cwiseMax(z_lower_).cwiseMin(z_upper_);
  double min_objective = 0.0;
  const nlopt_result rc = nlopt_optimize(opt_.get(), z_.data(), &min_objective);
  x_ = history_.theta1 + max_step_.cwiseProduct(z_);
  if ((rc < 0 && rc != NLOPT_ROUNDOFF_LIMITED) || !x_.allFinite()) {
    return hold(SolveStatus::kOptimizerFailed, "NLopt SLSQP failed or returned non-finite joint values", t0);
  }
  // SLSQP keeps to the bounds up to round-off; make it exact.
  x_ = x_.cwiseMax(lower_).cwiseMin(upper_);

  kin_.update(x_);
  const DistanceReport d = collision_.distances(kin_);
  result_.stopped_by_time = rc == NLOPT_MAXTIME_REACHED;
  SolveStatus status = rc == NLOPT_MAXEVAL_REACHED || rc == NLOPT_MAXTIME_REACHED
                           ? SolveStatus::kBudgetExhausted
                           : SolveStatus::kConverged;
  const char* message =
      status == SolveStatus::kConverged ? "converged" : "stopped at the evaluation/time budget";
  const double threshold = params_.collision_clearance_m;
  if (d.minClearance() < threshold) {
    if (previous_clearance >= threshold) {
      return hold(SolveStatus::kCollisionHeld,
                  "the optimised configuration would collide; holding the previous one", t0);
    }
    // Already in contact: accept only motion that does not deepen the total penetration.
    if (d.total_penetration_m > previous_penetration + 1e-9) {
      return hold(SolveStatus::kInCollision,
                  "in collision before this update and the result penetrates deeper; holding", t0);
    }
    status = SolveStatus::kInCollision;
    message = "in collision before this update; moving out";
  }

  result_.status = status;
  result_.message = message;
  result_.theta = x_;
  result_.joints_at_velocity_clamp = 0;
  for (Eigen::Index i = 0; i < x_.size(); ++i) {
    if (std::abs(x_[i] - history_.theta1[i]) >= max_step_[i] * (1.0 - 1e-6))
      ++result_.joints_at_velocity_clamp;
  }
  fillResult(x_, d);
  commit(x_);
  result_.evaluations = evaluations_;
  result_.solve_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return result_;
}

}  // namespace vpsc
