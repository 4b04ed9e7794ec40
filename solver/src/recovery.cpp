#include "vpsc/recovery.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace vpsc {

CameraPosture nearestEquivalent(const RobotModel& model, const CameraPosture& q,
                                const Eigen::VectorXd& near) {
  CameraPosture out = q;
  for (int j = 0; j < out.size(); ++j) {
    const JointInfo& joint = model.joints()[size_t(j)];
    if (std::isfinite(joint.lower) || std::isfinite(joint.upper)) continue;
    out[j] = near[j] + std::remainder(q[j] - near[j], 2.0 * M_PI);
  }
  return out;
}

double cameraArmManipulability(const DualArmKinematics& kin, ManipulabilityWorkspace& ws,
                               Eigen::VectorXd& no_gradient) {
  const RobotModel& model = kin.model(kCameraArm);
  const Eigen::Vector3d p_tip = linkPose(kin.data(kCameraArm), model.tip()).translation();
  return manipulability(model, kin.data(kCameraArm), model.tip().body, p_tip, ws, no_gradient);
}

CameraArmClearances cameraArmClearances(const CollisionModel& collision, const DualArmKinematics& kin,
                                        double cap_m) {
  CameraArmClearances out{cap_m, cap_m, cap_m};
  const CollisionMargins margins{cap_m, cap_m, cap_m};
  collision.forEachClosePair(kin, margins, [&](const Contact& c) {
    out.all_m = std::min(out.all_m, c.clearance_m);
    const bool first = kin.capsules[size_t(c.capsule)].arm == kCameraArm;
    const bool second = c.other_capsule >= 0 && kin.capsules[size_t(c.other_capsule)].arm == kCameraArm;
    if (first && second) {
      out.self_m = std::min(out.self_m, c.clearance_m);
    } else if (first || second) {
      out.others_m = std::min(out.others_m, c.clearance_m);
    }
  });
  return out;
}

PostureLibrary::PostureLibrary(const RobotPair& pair, PostureLibraryParams params)
    : pair_(pair),
      params_(std::move(params)),
      kin_(pair),
      max_velocity_(pair.cameraDof()),
      jacobian_(6, pair.cameraDof()),
      manipulability_ws_(pair.cameraDof()) {
  for (int j = 0; j < pair.cameraDof(); ++j)
    max_velocity_[j] = pair.camera_arm.model.joints()[size_t(j)].max_velocity;
}

bool PostureLibrary::solveCameraIk(Eigen::VectorXd& theta, const Eigen::Vector3d& p_W,
                                   const Eigen::Matrix3d& R_W) {
  const RobotModel& model = pair_.camera_arm.model;
  const int off = pair_.manipulatorDof(), n = pair_.cameraDof();
  constexpr double kDamping2 = 1e-3;  // lambda^2 of the damped pseudo-inverse
  for (int iteration = 0; iteration < 200; ++iteration) {
    kin_.update(theta);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = p_W - kin_.p_W_camera;
    const Eigen::AngleAxisd rotation(R_W * kin_.R_W_camera.transpose());
    e.tail<3>() = rotation.angle() * rotation.axis();
    if (e.head<3>().norm() < 1e-3 && e.tail<3>().norm() < 1e-2) return true;
    pointJacobian(model, kin_.data(kCameraArm), kin_.cameraBody(), kin_.p_W_camera, jacobian_);
    const Eigen::Matrix<double, 6, 6> JJt =
        jacobian_ * jacobian_.transpose() + kDamping2 * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::VectorXd dq = jacobian_.transpose() * JJt.ldlt().solve(e);
    const double norm = dq.norm();
    if (norm > 0.3) dq *= 0.3 / norm;  // small steps: the linearisation holds
    for (int j = 0; j < n; ++j) {
      const JointInfo& joint = model.joints()[size_t(j)];
      theta[off + j] = std::clamp(theta[off + j] + dq[j], joint.lower, joint.upper);
    }
  }
  return false;
}

bool PostureLibrary::accept(const Eigen::VectorXd& theta, const CollisionModel& collision,
                            const VisibilityChecker& checker) {
  kin_.update(theta);
  if (std::abs(kin_.camera_side_W.z()) > params_.max_upright_error) return false;  // cheapest test first
  const CameraPosture q = theta.tail(pair_.cameraDof());
  for (const CameraPosture& p : postures_) {
    if ((p - q).norm() < params_.min_separation_rad) return false;
  }
  if (!checker.check(kin_).visible) return false;
  Eigen::VectorXd no_gradient;
  if (cameraArmManipulability(kin_, manipulability_ws_, no_gradient) < params_.min_manipulability)
    return false;
  const CameraArmClearances c = cameraArmClearances(collision, kin_, params_.clearance_m);
  if (c.all_m < 0.0) return false;  // in collision (any pair)
  if (c.others_m < params_.clearance_m || c.self_m < params_.self_clearance_m) return false;
  postures_.push_back(q);
  return true;
}

void PostureLibrary::build(const Eigen::VectorXd& theta_manipulator, const CollisionModel& collision,
                           const VisibilityChecker& checker, std::mt19937_64& rng) {
  postures_.clear();
  built_size_ = 0;
  from_ik_ = 0;
  const int n = pair_.cameraDof();
  const auto full = [&] { return static_cast<int>(postures_.size()) >= params_.max_postures; };
  Eigen::VectorXd theta(pair_.dof());
  theta.head(pair_.manipulatorDof()) = theta_manipulator;
  theta.tail(n) = pair_.camera_arm.model.sampleConfiguration(rng);
  kin_.update(theta);
  const Eigen::Vector3d target = kin_.p_W_visual_target;
  // Viewpoints a free camera sees the target from, in a seeded random order (so that a full library is not
  // all from one side of the sphere).
  views_.clear();
  for (double r : params_.view_directions > 0 ? params_.view_radii_m : std::vector<double>{}) {
    for (const Eigen::Vector3d& u : fibonacciSphere(params_.view_directions)) {
      const Eigen::Vector3d p = target + r * u;
      const Eigen::Matrix3d R = uprightLookRotation(-u);
      if (checker.checkFrom(kin_, p, R, false).visible) views_.emplace_back(p, R);
    }
  }
  std::shuffle(views_.begin(), views_.end(), rng);
  for (const auto& [p, R] : views_) {
    for (int s = 0; s < params_.ik_seeds && !full(); ++s) {
      theta.tail(n) = pair_.camera_arm.model.sampleConfiguration(rng);
      if (solveCameraIk(theta, p, R) && accept(theta, collision, checker)) {
        ++from_ik_;
        break;
      }
    }
    if (full()) break;
  }
  for (int i = 0; i < params_.samples && !full(); ++i) {
    theta.tail(n) = pair_.camera_arm.model.sampleConfiguration(rng);
    accept(theta, collision, checker);
  }
  built_size_ = postures_.size();
}

int PostureLibrary::addFrom(const Eigen::VectorXd& theta_now, int max_new, int max_tries,
                            const CollisionModel& collision, const VisibilityChecker& checker) {
  kin_.update(theta_now);
  const Eigen::Vector3d camera = kin_.p_W_camera;
  std::vector<size_t> order(views_.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return (views_[a].first - camera).squaredNorm() < (views_[b].first - camera).squaredNorm();
  });
  int added = 0;
  Eigen::VectorXd theta(theta_now.size());
  for (size_t k = 0; k < order.size() && k < size_t(std::max(0, max_tries)) && added < max_new; ++k) {
    if (size() >= 64) break;  // avoidance bits
    theta = theta_now;
    if (solveCameraIk(theta, views_[order[k]].first, views_[order[k]].second) &&
        accept(theta, collision, checker)) {
      ++added;
    }
  }
  return added;
}

double PostureLibrary::timeTo(int i, const Eigen::VectorXd& q_camera) const {
  const CameraPosture goal = nearestEquivalent(pair_.camera_arm.model, postures_[size_t(i)], q_camera);
  return ((goal - q_camera).cwiseAbs().cwiseQuotient(max_velocity_)).maxCoeff();
}

CameraArmPlanner::CameraArmPlanner(const RobotPair& pair, const CollisionModel& collision,
                                   CameraArmPlannerParams params)
    : pair_(pair),
      collision_(collision),
      params_(params),
      kin_(pair),
      theta_(pair.dof()),
      manipulability_ws_(pair.cameraDof()),
      metric_(pair.cameraDof()) {
  // Joint distances in units of the mean velocity limit's time: the trees grow towards quick motions (a
  // Sawyer wrist joint is 3.5 times faster than its shoulder).
  double mean = 0.0;
  for (const JointInfo& j : pair.camera_arm.model.joints()) mean += j.max_velocity;
  mean /= pair.cameraDof();
  for (int j = 0; j < pair.cameraDof(); ++j)
    metric_[j] = mean / pair.camera_arm.model.joints()[size_t(j)].max_velocity;
}

bool CameraArmPlanner::clear(const CameraPosture& q, const Clearance& clearance) {
  ++checks_;
  theta_.tail(pair_.cameraDof()) = q;
  kin_.update(theta_);
  if (cameraArmManipulability(kin_, manipulability_ws_, no_gradient_) < clearance.manipulability)
    return false;
  const CameraArmClearances c =
      cameraArmClearances(collision_, kin_, std::max(clearance.others_m, clearance.self_m));
  return c.others_m >= clearance.others_m && c.self_m >= clearance.self_m;
}

bool CameraArmPlanner::segmentClear(const CameraPosture& a, const CameraPosture& b,
                                    const Clearance& clearance) {
  // Checked from the far end back (a is already known clear): a blocked edge usually fails near its end.
  const double span = (b - a).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(span / params_.resolution_rad)));
  for (int s = steps; s >= 1; --s) {
    const CameraPosture q = a + (b - a) * (double(s) / steps);
    if (!clear(q, clearance)) return false;
  }
  return true;
}

bool CameraArmPlanner::edgeClear(const Eigen::VectorXd& theta_manipulator, const CameraPosture& a,
                                 const CameraPosture& b, double clearance_m, double self_clearance_m) {
  theta_.head(pair_.manipulatorDof()) = theta_manipulator;
  const Clearance clearance{clearance_m, self_clearance_m, params_.min_manipulability};
  return clear(a, clearance) && segmentClear(a, b, clearance);
}

int CameraArmPlanner::nearestNode(const std::vector<Node>& tree, const CameraPosture& q) const {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < tree.size(); ++i) {
    const double d = (tree[i].q - q).cwiseProduct(metric_).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

CameraArmPlanner::Extend CameraArmPlanner::extend(std::vector<Node>& tree, const CameraPosture& target,
                                                  const Clearance& clearance) {
  const int near = nearestNode(tree, target);
  const CameraPosture from = tree[size_t(near)].q;
  const CameraPosture delta = target - from;
  const double len = delta.cwiseProduct(metric_).norm();
  const bool reaches = len <= params_.extend_rad;
  const CameraPosture to = reaches ? target : CameraPosture(from + delta * (params_.extend_rad / len));
  // Walk out from the tree and keep the last clear point: in a narrow passage the full step is rarely
  // clear, a part of it often is.
  const double span = (to - from).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(span / params_.resolution_rad)));
  int clear_steps = 0;
  while (clear_steps < steps &&
         clear(CameraPosture(from + (to - from) * (double(clear_steps + 1) / steps)), clearance)) {
    ++clear_steps;
  }
  if (clear_steps == 0) return Extend::kTrapped;
  if (clear_steps < steps) {
    tree.push_back(
        {CameraPosture(from + (to - from) * (double(clear_steps) / steps)), near, tree[size_t(near)].root});
    return Extend::kAdvanced;  // partly: a connect stops at the next trapped step
  }
  tree.push_back({to, near, tree[size_t(near)].root});
  return reaches ? Extend::kReached : Extend::kAdvanced;
}

bool CameraArmPlanner::plan(const Eigen::VectorXd& theta_manipulator, const Eigen::VectorXd& q_start,
                            const std::vector<CameraPosture>& goals, std::mt19937_64& rng,
                            std::vector<CameraPosture>* path, int* goal_reached,
                            const std::vector<CameraPosture>* history) {
  path->clear();
  checks_ = 0;
  iterations_ = 0;
  const int n = pair_.cameraDof();
  theta_.head(pair_.manipulatorDof()) = theta_manipulator;
  theta_.tail(n) = q_start;
  kin_.update(theta_);
  const CameraArmClearances start_clearance =
      cameraArmClearances(collision_, kin_, std::max(params_.clearance_m, params_.self_clearance_m));
  if (start_clearance.all_m < 0.0 || goals.empty()) return false;
  // An arm near a wall or a singularity must be able to leave it: the start's own margins cap the demands.
  const double start_manipulability = cameraArmManipulability(kin_, manipulability_ws_, no_gradient_);
  const Clearance clearance{std::min(params_.clearance_m, 0.5 * start_clearance.others_m),
                            std::min(params_.self_clearance_m, 0.5 * start_clearance.self_m),
                            std::min(params_.min_manipulability, 0.9 * start_manipulability)};

  lower_.resize(n);
  upper_.resize(n);
  for (int j = 0; j < n; ++j) {
    const JointInfo& joint = pair_.camera_arm.model.joints()[size_t(j)];
    lower_[j] = std::isfinite(joint.lower) ? joint.lower : std::min(-M_PI, q_start[j]);
    upper_[j] = std::isfinite(joint.upper) ? joint.upper : std::max(M_PI, q_start[j]);
  }
  std::vector<Node> start_tree{{CameraPosture(q_start), -1, 0}};
  if (history != nullptr) {
    for (auto h = history->rbegin(); h != history->rend(); ++h) {
      if (h->size() != n || !segmentClear(start_tree.back().q, *h, Clearance{0.0, 0.0, 0.0})) break;
      start_tree.push_back({*h, static_cast<int>(start_tree.size()) - 1, 0});
    }
  }
  std::vector<Node> goal_tree;
  for (size_t g = 0; g < goals.size(); ++g) {
    if (goals[g].size() != n || !clear(goals[g], clearance)) continue;
    goal_tree.push_back({goals[g], -1, static_cast<int>(g)});
    for (int j = 0; j < n; ++j) {  // continuous joints: a goal beyond +-pi widens the sampling box
      lower_[j] = std::min(lower_[j], goals[g][j]);
      upper_[j] = std::max(upper_[j], goals[g][j]);
    }
  }
  if (goal_tree.empty()) return false;

  // Direct edges first: often the arm only has to swing through free space, from where it is or from where
  // it came (the oldest history configuration, reached back along the history).
  const int oldest = static_cast<int>(start_tree.size()) - 1;
  const int origins[2] = {0, oldest};
  for (int o = 0; o < (oldest > 0 ? 2 : 1) && path->empty(); ++o) {
    const int from = origins[o];
    for (const Node& g : goal_tree) {
      if (!segmentClear(start_tree[size_t(from)].q, g.q, clearance)) continue;
      for (int k = 0; k <= from; ++k) path->push_back(start_tree[size_t(k)].q);
      path->push_back(g.q);
      *goal_reached = g.root;
      break;
    }
  }

  std::vector<Node>* a = &start_tree;
  std::vector<Node>* b = &goal_tree;
  CameraPosture sample(n);
  for (int iteration = 1; path->empty() && iteration <= params_.max_iterations; ++iteration) {
    iterations_ = iteration;
    for (int j = 0; j < n; ++j) sample[j] = std::uniform_real_distribution<double>(lower_[j], upper_[j])(rng);
    if (extend(*a, sample, clearance) != Extend::kTrapped) {
      const CameraPosture reached = a->back().q;
      Extend e;
      do {
        e = extend(*b, reached, clearance);
      } while (e == Extend::kAdvanced);
      if (e == Extend::kReached) {
        // The newest node of each tree is the meeting configuration: start root ... meeting ... goal root.
        const bool a_is_start = a == &start_tree;
        const std::vector<Node>& s = a_is_start ? *a : *b;
        const std::vector<Node>& g = a_is_start ? *b : *a;
        for (int k = static_cast<int>(s.size()) - 1; k >= 0; k = s[size_t(k)].parent)
          path->push_back(s[size_t(k)].q);
        std::reverse(path->begin(), path->end());
        *goal_reached = g.back().root;
        for (int k = g.back().parent; k >= 0; k = g[size_t(k)].parent) path->push_back(g[size_t(k)].q);
        break;
      }
    }
    std::swap(a, b);
  }
  if (path->empty()) return false;

  // Shortcuts: replace the stretch between two random waypoints by a straight edge where that is clear.
  for (int r = 0; r < params_.shortcut_rounds && path->size() > 2; ++r) {
    const int m = static_cast<int>(path->size());
    int i = std::uniform_int_distribution<int>(0, m - 1)(rng);
    int j = std::uniform_int_distribution<int>(0, m - 1)(rng);
    if (i > j) std::swap(i, j);
    if (j - i < 2) continue;
    if (segmentClear((*path)[size_t(i)], (*path)[size_t(j)], clearance))
      path->erase(path->begin() + i + 1, path->begin() + j);
  }
  return true;
}

double pathDuration(const RobotModel& model, const std::vector<CameraPosture>& path) {
  double total = 0.0;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    double segment = 0.0;
    for (int j = 0; j < path[k].size(); ++j) {
      segment =
          std::max(segment, std::abs(path[k + 1][j] - path[k][j]) / model.joints()[size_t(j)].max_velocity);
    }
    total += segment;
  }
  return total;
}

JointHistory::JointHistory(double spacing_rad, int capacity)
    : spacing_rad_(spacing_rad), capacity_(static_cast<size_t>(std::max(2, capacity))) {
  poses_.reserve(capacity_);
}

void JointHistory::reset() {
  poses_.clear();
}

void JointHistory::record(const CameraPosture& q) {
  if (!q.allFinite()) return;
  if (!poses_.empty() && poses_.back().size() != q.size()) poses_.clear();  // another arm: start over
  if (!poses_.empty() && (poses_.back() - q).norm() < spacing_rad_) return;
  if (poses_.size() == capacity_) {  // keep every other one, oldest included
    size_t kept = 0;
    for (size_t i = 0; i < poses_.size(); i += 2) poses_[kept++] = poses_[i];
    poses_.resize(kept);
  }
  poses_.push_back(q);
}

ViewRecovery::ViewRecovery(const RobotPair& pair, const CollisionModel& collision,
                           const VisibilityChecker& checker, ViewRecoveryParams params)
    : pair_(pair),
      collision_(collision),
      checker_(checker),
      params_(params),
      library_(pair, params.postures),
      planner_(pair, collision, params.planner) {}

void ViewRecovery::build(const Eigen::VectorXd& theta_manipulator, std::mt19937_64& rng) {
  library_.build(theta_manipulator, collision_, checker_, rng);
  built_ = true;
}

bool ViewRecovery::plan(const Eigen::VectorXd& theta, unsigned long long avoided, std::mt19937_64& rng,
                        RecoveryPlan* out, const JointHistory* history) {
  out->posture_index = -1;
  out->path.clear();
  if (!built_) return false;
  const Eigen::VectorXd q = theta.tail(pair_.cameraDof());
  const int first_local = library_.size();
  library_.addFrom(theta, params_.local_postures, params_.local_tries, collision_, checker_);
  goal_indices_.clear();
  for (int i = first_local; i < library_.size(); ++i) goal_indices_.push_back(i);  // reachable first
  const size_t num_local = goal_indices_.size();
  for (int i = 0; i < first_local; ++i) {
    if (i >= 64 || !((avoided >> i) & 1ull)) goal_indices_.push_back(i);
  }
  std::sort(goal_indices_.begin() + long(num_local), goal_indices_.end(),
            [&](int x, int y) { return library_.timeTo(x, q) < library_.timeTo(y, q); });
  const size_t max_goals = num_local + size_t(params_.goals);
  if (goal_indices_.size() > max_goals) goal_indices_.resize(max_goals);
  if (goal_indices_.empty()) return false;
  goals_.clear();
  for (int i : goal_indices_)
    goals_.push_back(nearestEquivalent(pair_.camera_arm.model, library_.posture(i), q));
  // Several plans, the quickest kept: RRT-Connect returns the first connection it finds, to whichever goal,
  // and with many goals that is sometimes a long way round (a Jaco, at 0.63 rad/s, then runs out of time).
  const std::vector<CameraPosture>* past = history != nullptr ? &history->poses() : nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < std::max(1, params_.attempts); ++attempt) {
    int reached = -1;
    if (!planner_.plan(theta.head(pair_.manipulatorDof()), q, goals_, rng, &candidate_, &reached, past)) {
      break;  // not found within the budget: another attempt would most likely fail as well
    }
    const double duration = pathDuration(pair_.camera_arm.model, candidate_);
    if (duration < best) {
      best = duration;
      out->path = candidate_;
      out->posture_index = goal_indices_[size_t(reached)];
    }
    if (planner_.lastIterations() == 0) break;  // a direct edge: nothing quicker to find
  }
  return out->posture_index >= 0;
}

}  // namespace vpsc
