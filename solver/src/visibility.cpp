#include "vpsc/visibility.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vpsc/errors.hpp"

namespace vpsc {
namespace {

constexpr int kMaxPoints = 32;            // the pair loader allows at most 32 visibility points
constexpr double kEndClearance_m = 1e-3;  // rays stop 1 mm short of their point (it lies on the excluded EE)
constexpr double kNearPlane_m = 0.01;     // points closer to the lens than this are not in view

/// Clips the parameter interval [*t0, *t1] of p(t) = o + t d to the slab |p_axis| <= h; false if empty.
bool clipSlab(double o, double d, double h, double* t0, double* t1) {
  if (std::abs(d) < 1e-15) return std::abs(o) <= h;
  double a = (-h - o) / d, b = (h - o) / d;
  if (a > b) std::swap(a, b);
  *t0 = std::max(*t0, a);
  *t1 = std::min(*t1, b);
  return *t0 <= *t1;
}

}  // namespace

bool segmentIntersectsShape(const Shape& shape, const Eigen::Vector3d& p0_W, const Eigen::Vector3d& p1_W) {
  if (shape.type == ShapeType::kSphere) {
    const Eigen::Vector3d centre = shape.X_W_shape.translation();
    const double s = closestParameterPointSegment(centre, p0_W, p1_W);
    return (p0_W + s * (p1_W - p0_W) - centre).norm() <= shape.radius;
  }
  // Boxes and cylinders in the shape's frame: p(t) = o + t d, t in [0, 1].
  const Eigen::Vector3d o = shape.X_W_shape.inverse() * p0_W;
  const Eigen::Vector3d d = shape.X_W_shape.linear().transpose() * (p1_W - p0_W);
  double t0 = 0.0, t1 = 1.0;
  if (shape.type == ShapeType::kBox) {
    for (int i = 0; i < 3; ++i) {
      if (!clipSlab(o[i], d[i], shape.half_extents[i], &t0, &t1)) return false;
    }
    return true;
  }
  if (!clipSlab(o.z(), d.z(), shape.half_length, &t0, &t1)) return false;
  // Radial: |o_xy + t d_xy|^2 <= r^2, i.e. a t^2 + 2 b t + c <= 0.
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = o.x() * d.x() + o.y() * d.y();
  const double c = o.x() * o.x() + o.y() * o.y() - shape.radius * shape.radius;
  if (a < 1e-30) return c <= 0.0;
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  t0 = std::max(t0, (-b - root) / a);
  t1 = std::min(t1, (-b + root) / a);
  return t0 <= t1;
}

VisibilityChecker::VisibilityChecker(const DualArmKinematics& kin, const Scene& scene) : scene_(scene) {
  for (size_t i = 0; i < kin.capsules.size(); ++i) {
    const WorldCapsule& w = kin.capsules[i];
    if (w.arm == kManipulator && w.body == kin.tipBody()) continue;  // the end effector itself
    if (w.arm == kCameraArm && w.body == kin.cameraBody()) {
      // Rigid with the camera: check once that the optical centre is outside it.
      const SegmentSegmentResult r = closestSegmentSegment(kin.p_W_camera, kin.p_W_camera, w.a_W, w.b_W);
      if (r.distance <= w.radius) {
        throw ConfigError(
            kin.pair().file + ": camera.position lies inside a collision capsule of link '" +
            kin.pair().camera_link +
            "' (every line of sight would be blocked); move the optical centre out of the housing");
      }
    }
    blocking_capsules_.push_back(static_cast<int>(i));
  }
  for (const Shape& s : scene.objects) object_bound_radius_.push_back(s.boundingRadius());
}

bool VisibilityChecker::segmentBlocked(const DualArmKinematics& kin, const Eigen::Vector3d& from_W,
                                       const Eigen::Vector3d& to_W, bool include_camera_arm, int* object,
                                       int* capsule) const {
  for (size_t i = 0; i < scene_.objects.size(); ++i) {
    const Shape& shape = scene_.objects[i];
    const Eigen::Vector3d centre = shape.X_W_shape.translation();
    const double s = closestParameterPointSegment(centre, from_W, to_W);
    if ((from_W + s * (to_W - from_W) - centre).norm() > object_bound_radius_[i]) continue;  // broad phase
    if (segmentIntersectsShape(shape, from_W, to_W)) {
      *object = static_cast<int>(i);
      return true;
    }
  }
  for (int idx : blocking_capsules_) {
    const WorldCapsule& w = kin.capsules[idx];
    if (w.arm == kCameraArm && !include_camera_arm) continue;
    if (closestSegmentSegment(from_W, to_W, w.a_W, w.b_W).distance <= w.radius) {
      *capsule = idx;
      return true;
    }
  }
  return false;
}

VisibilityReport VisibilityChecker::check(const DualArmKinematics& kin) const {
  return checkFrom(kin, kin.p_W_camera, kin.R_W_camera, true);
}

VisibilityReport VisibilityChecker::checkRays(const DualArmKinematics& kin,
                                              std::vector<VisibilityRay>* rays) const {
  rays->clear();
  return checkImpl(kin, kin.p_W_camera, kin.R_W_camera, true, rays);
}

VisibilityReport VisibilityChecker::checkFrom(const DualArmKinematics& kin, const Eigen::Vector3d& p_W_camera,
                                              const Eigen::Matrix3d& R_W_camera,
                                              bool include_camera_arm) const {
  return checkImpl(kin, p_W_camera, R_W_camera, include_camera_arm, nullptr);
}

VisibilityReport VisibilityChecker::checkImpl(const DualArmKinematics& kin, const Eigen::Vector3d& p_W_camera,
                                              const Eigen::Matrix3d& R_W_camera, bool include_camera_arm,
                                              std::vector<VisibilityRay>* rays) const {
  const RobotPair& pair = kin.pair();
  const CameraIntrinsics& intr = pair.camera_intrinsics;
  const double tan_x = intr.tanHalfFovX(), tan_y = intr.tanHalfFovY(), f_px = intr.focalLengthPx();
  VisibilityReport report;
  report.num_points = std::min(kMaxPoints, static_cast<int>(pair.visibility_points_tip.size()));
  for (int k = 0; k < report.num_points; ++k) {
    const Eigen::Vector3d p_W = kin.p_W_tip + kin.R_W_tip * pair.visibility_points_tip[k];
    const Eigen::Vector3d p_C = R_W_camera.transpose() * (p_W - p_W_camera);
    const bool in_view = p_C.z() > kNearPlane_m && std::abs(p_C.x()) <= tan_x * p_C.z() &&
                         std::abs(p_C.y()) <= tan_y * p_C.z();
    if (k == 0) {
      report.target_in_view = in_view;
      if (p_C.z() > 1e-9) {
        report.target_pixel = Eigen::Vector2d(0.5 * intr.width_px + f_px * p_C.x() / p_C.z(),
                                              0.5 * intr.height_px + f_px * p_C.y() / p_C.z());
      }
    }
    if (rays) {
      VisibilityRay ray;
      ray.point_W = ray.end_W = p_W;
      ray.in_view = in_view;
      rays->push_back(ray);
    }
    if (!in_view) continue;
    ++report.points_in_view;
    const double length = (p_W - p_W_camera).norm();
    const Eigen::Vector3d end_W =
        p_W_camera + (p_W - p_W_camera) * std::max(0.0, 1.0 - kEndClearance_m / length);
    int object = -1, capsule = -1;
    const bool blocked = segmentBlocked(kin, p_W_camera, end_W, include_camera_arm, &object, &capsule);
    if (rays) {
      VisibilityRay& ray = rays->back();
      ray.end_W = end_W;
      ray.blocked = blocked;
      ray.blocking_object = blocked ? object : -1;
      ray.blocking_capsule = blocked ? capsule : -1;
    }
    if (blocked) {
      if (report.blocking_object < 0 && report.blocking_capsule < 0) {
        report.blocking_object = object;
        report.blocking_capsule = capsule;
      }
      continue;
    }
    ++report.clear_rays;
  }
  report.clear_fraction = report.num_points > 0 ? double(report.clear_rays) / report.num_points : 0.0;
  report.visible = report.num_points > 0 && report.clear_rays == report.num_points;
  return report;
}

std::string VisibilityChecker::describeBlocker(const DualArmKinematics& kin,
                                               const VisibilityReport& report) const {
  if (report.blocking_object >= 0)
    return "scene object '" + scene_.objects[report.blocking_object].name + "'";
  if (report.blocking_capsule >= 0) {
    const WorldCapsule& w = kin.capsules[report.blocking_capsule];
    return std::string(w.arm == kManipulator ? "manipulator" : "camera arm") + " link '" +
           kin.model(w.arm).capsules()[w.model_index].link + "'";
  }
  if (report.points_in_view < report.num_points) return "out of view";
  return "nothing";
}

std::vector<Eigen::Vector3d> fibonacciSphere(int n) {
  std::vector<Eigen::Vector3d> directions;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  n = std::max(1, n);
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    directions.emplace_back(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
  }
  return directions;
}

Eigen::Matrix3d uprightLookRotation(const Eigen::Vector3d& forward) {
  const Eigen::Vector3d ref =
      std::abs(forward.z()) > 0.99 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up = (ref - ref.dot(forward) * forward).normalized();
  Eigen::Matrix3d R;
  R.col(0) = forward.cross(up);
  R.col(1) = -up;
  R.col(2) = forward;
  return R;
}

ViewpointSampler::ViewpointSampler(const DualArmKinematics& kin, const VisibilityChecker& checker,
                                   const Scene& scene, ViewpointSamplerParams params)
    : checker_(checker), scene_(scene), params_(std::move(params)) {
  directions_ = fibonacciSphere(params_.directions);
  // Reach: the chain's joint-to-joint offsets from the first joint on, plus the camera's offset.
  const RobotModel& cam = kin.model(kCameraArm);
  const auto& joints = cam.joints();
  p_W_shoulder_ = kin.basePose(kCameraArm) * joints.front().X_parentbody_joint.translation();
  for (size_t j = 1; j < joints.size(); ++j) reach_m_ += joints[j].X_parentbody_joint.translation().norm();
  const LinkFrame& link = cam.link(kin.pair().camera_link);
  reach_m_ += (link.X_body_link * kin.pair().camera_position_link).norm();
}

bool ViewpointSampler::segmentClear(const DualArmKinematics& kin, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b) const {
  const double c = params_.clearance_m;
  for (const Shape& s : scene_.objects) {
    const double bound =
        (0.5 * (a + b) - s.X_W_shape.translation()).norm() - s.boundingRadius() - 0.5 * (b - a).norm();
    if (bound >= c) continue;
    const double sd = a == b ? signedDistancePointShape(s, a).signed_distance
                             : signedDistanceSegmentShape(s, a, b).signed_distance;
    if (sd < c) return false;
  }
  for (const WorldCapsule& w : kin.capsules) {
    // The manipulator, and the camera arm's base and first link (which the arm cannot move out of the way).
    if (w.arm == kCameraArm && w.body > 1) continue;
    if (closestSegmentSegment(a, b, w.a_W, w.b_W).distance < w.radius + params_.arm_clearance_m) return false;
  }
  return true;
}

ViewpointCandidate ViewpointSampler::best(const DualArmKinematics& kin, const Eigen::Vector3d* avoid,
                                          int num_avoid, const CameraPathPlanner* planner) const {
  ViewpointCandidate best;
  double best_cost = 1e18;
  const Eigen::Vector3d target = kin.p_W_visual_target;
  const Eigen::Vector3d behind = -kin.manipulation_axis_W;  // the approach direction, seen from the target
  const double max_reach = params_.reach_fraction * reach_m_;
  for (double r : params_.radii_m) {
    for (const Eigen::Vector3d& u : directions_) {
      const Eigen::Vector3d p = target + r * u;
      if ((p - p_W_shoulder_).norm() > max_reach) continue;
      const double angle = std::acos(std::clamp(u.dot(behind), -1.0, 1.0));
      const double travel = planner ? planner->pathLength(p) : (p - kin.p_W_camera).norm();
      const double cost = travel + params_.approach_weight_m_per_rad * angle;
      if (!(cost < best_cost)) continue;  // cheap tests first: ray casting only for would-be winners
      bool avoided = false;
      for (int a = 0; a < num_avoid; ++a) avoided = avoided || (avoid[a] - p).norm() < params_.avoid_radius_m;
      if (avoided) continue;
      if (!segmentClear(kin, p, p)) continue;
      if (params_.wrist_length_m > 0.0 && !segmentClear(kin, p, p + params_.wrist_length_m * u)) continue;
      ++best.evaluated;
      if (!checker_.checkFrom(kin, p, uprightLookRotation(-u), false).visible) continue;
      // Robustness: the view must also hold from points around the candidate (the camera will not stop
      // exactly on it), or it is a sliver between obstacles.
      if (params_.robust_offset_m > 0.0) {
        const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
        bool robust = true;
        for (const Eigen::Vector3d& e : {e1, Eigen::Vector3d(-e1), e2, Eigen::Vector3d(-e2)}) {
          const Eigen::Vector3d q = p + params_.robust_offset_m * e;
          if (!checker_.checkFrom(kin, q, uprightLookRotation((target - q).normalized()), false).visible) {
            robust = false;
            break;
          }
        }
        if (!robust) continue;
      }
      best_cost = cost;
      best.found = true;
      best.position_W = p;
      best.angle_from_approach_rad = angle;
      best.distance_m = r;
      best.path_length_m = travel;
    }
  }
  best.waypoint_W = best.found && planner ? planner->carrot(best.position_W) : best.position_W;
  return best;
}

CameraPathPlanner::CameraPathPlanner(const Scene& scene, const Eigen::Vector3d& p_W_centre, double reach_m,
                                     CameraPathParams params)
    : scene_(scene), params_(params) {
  n_ = std::max(2, static_cast<int>(std::ceil(2.0 * reach_m / params_.cell_m)));
  origin_W_ = p_W_centre - Eigen::Vector3d::Constant(0.5 * n_ * params_.cell_m);
  const size_t cells = static_cast<size_t>(n_) * n_ * n_;
  cost_.assign(cells, 1.0f);
  dist_.assign(cells, 0.0f);
  parent_.assign(cells, -1);
  heap_.reserve(cells * 4);
}

int CameraPathPlanner::cellIndex(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d g = (p_W - origin_W_) / params_.cell_m;
  const int i = static_cast<int>(std::floor(g.x())), j = static_cast<int>(std::floor(g.y())),
            k = static_cast<int>(std::floor(g.z()));
  if (i < 0 || j < 0 || k < 0 || i >= n_ || j >= n_ || k >= n_) return -1;
  return (k * n_ + j) * n_ + i;
}

Eigen::Vector3d CameraPathPlanner::cellCentre(int index) const {
  const int i = index % n_, j = (index / n_) % n_, k = index / (n_ * n_);
  return origin_W_ + params_.cell_m * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
}

void CameraPathPlanner::update(const DualArmKinematics& kin, const Eigen::Vector3d& p_W_from) {
  const double c = params_.clearance_m;
  const double half_diag = 0.5 * std::sqrt(3.0) * params_.cell_m;
  for (size_t idx = 0; idx < cost_.size(); ++idx) {
    const Eigen::Vector3d p = cellCentre(static_cast<int>(idx));
    double nearest = 1e9;
    for (const Shape& s : scene_.objects) {
      if ((p - s.X_W_shape.translation()).norm() - s.boundingRadius() > c + half_diag) continue;
      nearest = std::min(nearest, signedDistancePointShape(s, p).signed_distance);
    }
    for (const WorldCapsule& w : kin.capsules) {
      if (w.arm != kManipulator) continue;
      const double t = closestParameterPointSegment(p, w.a_W, w.b_W);
      nearest = std::min(nearest, (w.a_W + t * (w.b_W - w.a_W) - p).norm() - w.radius);
    }
    cost_[idx] = nearest < 0.0 ? -1.0f
                 : nearest < c ? static_cast<float>(params_.occupied_cost_factor)
                               : 1.0f;
  }
  std::fill(dist_.begin(), dist_.end(), std::numeric_limits<float>::infinity());
  std::fill(parent_.begin(), parent_.end(), -1);
  start_ = cellIndex(p_W_from);
  if (start_ < 0) return;
  // Dijkstra (a binary heap in a preallocated vector; stale entries are skipped).
  heap_.clear();
  dist_[static_cast<size_t>(start_)] = 0.0f;
  heap_.emplace_back(0.0f, start_);
  auto cmp = [](const std::pair<float, int>& a, const std::pair<float, int>& b) { return a.first > b.first; };
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const auto [d, u] = heap_.back();
    heap_.pop_back();
    if (d > dist_[static_cast<size_t>(u)]) continue;
    const int ui = u % n_, uj = (u / n_) % n_, uk = u / (n_ * n_);
    for (int dk = -1; dk <= 1; ++dk) {
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          if (!di && !dj && !dk) continue;
          const int vi = ui + di, vj = uj + dj, vk = uk + dk;
          if (vi < 0 || vj < 0 || vk < 0 || vi >= n_ || vj >= n_ || vk >= n_) continue;
          const int v = (vk * n_ + vj) * n_ + vi;
          const float cv = cost_[static_cast<size_t>(v)];
          if (cv < 0.0f) continue;  // inside an obstacle
          const float step =
              static_cast<float>(params_.cell_m * std::sqrt(double(di * di + dj * dj + dk * dk)));
          const float nd =
              d + step * std::max(
                             cv, cost_[static_cast<size_t>(u)] < 0.0f ? 1.0f : cost_[static_cast<size_t>(u)]);
          if (nd < dist_[static_cast<size_t>(v)]) {
            dist_[static_cast<size_t>(v)] = nd;
            parent_[static_cast<size_t>(v)] = u;
            if (heap_.size() < heap_.capacity()) {
              heap_.emplace_back(nd, v);
              std::push_heap(heap_.begin(), heap_.end(), cmp);
            }
          }
        }
      }
    }
  }
}

double CameraPathPlanner::pathLength(const Eigen::Vector3d& p_W) const {
  const int idx = cellIndex(p_W);
  if (idx < 0 || start_ < 0) return std::numeric_limits<double>::infinity();
  return dist_[static_cast<size_t>(idx)];
}

Eigen::Vector3d CameraPathPlanner::carrot(const Eigen::Vector3d& p_W) const {
  int idx = cellIndex(p_W);
  if (idx < 0 || start_ < 0 || !std::isfinite(dist_[static_cast<size_t>(idx)])) return p_W;
  // Walk back from the goal to the first cell within carrot_m (geometric length) of the start.
  Eigen::Vector3d start = cellCentre(start_);
  if ((p_W - start).norm() <= params_.carrot_m) return p_W;
  Eigen::Vector3d best = p_W;
  for (int guard = 0; idx >= 0 && guard < numCells(); ++guard) {
    const Eigen::Vector3d c = cellCentre(idx);
    best = c;
    if ((c - start).norm() <= params_.carrot_m) break;
    idx = parent_[static_cast<size_t>(idx)];
  }
  return best;
}

}  // namespace vpsc
