#include "vpsc/objectives.hpp"

#include <cmath>

#include "vpsc/errors.hpp"

namespace vpsc {

ChiGradient::ChiGradient(const DualArmKinematics& kin)
    : wrench{BodyWrenches(kin.model(kManipulator).numBodies()),
             BodyWrenches(kin.model(kCameraArm).numBodies())},
      theta(Eigen::VectorXd::Zero(kin.pair().dof())) {}

void ChiGradient::setZero() {
  wrench[0].setZero();
  wrench[1].setZero();
  theta.setZero();
}

namespace {

/// The tool's visual target as the viewpoint terms see it: a function of theta_m, or its previous value.
const Eigen::Vector3d& toolVisualTarget(const ObjectiveContext& ctx, const ViewpointCoupling& coupling) {
  return coupling.moves_manipulator ? ctx.kin.p_W_visual_target : ctx.history.visual_target_prev_W;
}

/// The manipulation vector f_m as the viewpoint terms see it (same rule).
const Eigen::Vector3d& toolManipulationAxis(const ObjectiveContext& ctx, const ViewpointCoupling& coupling) {
  return coupling.moves_manipulator ? ctx.kin.manipulation_axis_W : ctx.history.manipulation_axis_prev_W;
}

Eigen::Vector3d visualTarget(const ObjectiveContext& ctx, const ViewpointCoupling& coupling) {
  return (1.0 - ctx.view.ee_blend) * ctx.view.target_W + ctx.view.ee_blend * toolVisualTarget(ctx, coupling);
}

/// Adds d chi / d t = g for the visual target t (only its end-effector part can depend on theta).
void addVisualTargetGradient(const ObjectiveContext& ctx, const ViewpointCoupling& coupling,
                             const Eigen::Vector3d& g, ChiGradient* grad) {
  if (ctx.view.ee_blend > 0.0 && coupling.moves_manipulator) {
    grad->wrench[kManipulator].addPointGradient(ctx.kin.tipBody(), ctx.kin.p_W_visual_target,
                                                ctx.view.ee_blend * g);
  }
}

/// Angle between two unit vectors, robust near 0 and pi; optional gradients (tangent parts suffice because
/// the vectors are rigid directions).
double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d* d_a,
                    Eigen::Vector3d* d_b) {
  const double s = a.cross(b).norm();
  const double c = a.dot(b);
  if (d_a) {
    if (s > 1e-12) {
      // d(angle) = -(b . da + a . db) / sin(angle) for unit vectors.
      *d_a = -b / s;
      *d_b = -a / s;
    } else {
      d_a->setZero();
      d_b->setZero();
    }
  }
  return std::atan2(s, c);
}

// (1) End-effector position: |p_tip - p_goal|.
class EePosition final : public Objective {
 public:
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const Eigen::Vector3d e = ctx.kin.p_W_tip - ctx.ee_goal.position_W;
    const double n = e.norm();
    if (grad && n > 1e-15)
      grad->wrench[kManipulator].addPointGradient(ctx.kin.tipBody(), ctx.kin.p_W_tip, e / n);
    return n;
  }
};

// (2) End-effector orientation: the full rotation angle (not half of it) between tip and goal, in [0, pi].
class EeOrientation final : public Objective {
 public:
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    // World-frame error rotation R_e = R_tip R_goal^T; its angle's gradient under a world-frame rotation of
    // the tip is exactly its unit axis.
    Eigen::Quaterniond q_err = Eigen::Quaterniond(ctx.kin.R_W_tip) * ctx.ee_goal.orientation_W.conjugate();
    if (q_err.w() < 0.0) q_err.coeffs() = -q_err.coeffs();  // shortest way round: min over +-q
    const double vn = q_err.vec().norm();
    const double angle = 2.0 * std::atan2(vn, q_err.w());
    if (grad && vn > 1e-15)
      grad->wrench[kManipulator].addRotationGradient(ctx.kin.tipBody(), q_err.vec() / vn);
    return angle;
  }
};

// (3)-(5) Smoothness over the full theta: norms of finite differences of the residual motion (the motion
// beyond the feed-forward that the goal's own motion asks for; see SolveHistory), so tracking a moving goal
// is not penalised, only motion the operator did not ask for.
class JointDifference final : public Objective {
 public:
  explicit JointDifference(int order) : order_(order) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const auto& h = ctx.history;
    // Written as one expression per order so that no temporary vector is allocated.
    double n2 = 0.0;
    const Eigen::Index n = ctx.theta.size();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double v = difference(ctx.theta[i], h, i);
      n2 += v * v;
    }
    const double norm = std::sqrt(n2);
    if (grad && norm > 1e-15) {
      for (Eigen::Index i = 0; i < n; ++i) grad->theta[i] += difference(ctx.theta[i], h, i) / norm;
    }
    return norm;
  }

 private:
  double difference(double x, const SolveHistory& h, Eigen::Index i) const {
    const double r0 = x - h.theta1[i] - h.ff0[i];
    switch (order_) {
      case 1:
        return r0;  // velocity
      case 2:
        return r0 - (h.theta1[i] - h.theta2[i] - h.ff1[i]);  // acceleration
      default:                                               // jerk
        return r0 - 2.0 * (h.theta1[i] - h.theta2[i] - h.ff1[i]) + (h.theta2[i] - h.theta3[i] - h.ff2[i]);
    }
  }
  int order_;
};

// (6) Collisions: sum over close pairs of a C2 barrier (1 - clearance / margin)^3, 0 beyond the pair's
// margin, 1 at contact, growing further when penetrating. Normalised so that each touching pair scores 1.
class Collision final : public Objective {
 public:
  explicit Collision(const CollisionTermParams& params) : params_(params) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    double total = 0.0;
    // Decoupled (arm_collision_moves_manipulator false): in manipulator-camera pairs the manipulator is
    // taken as it was at the previous update, so only the camera arm moves to keep them apart.
    const bool decoupled = !params_.arm_collision_moves_manipulator;
    auto add = [&](const Contact& c) {
      const double m = c.margin_m;
      const double u = 1.0 - c.clearance_m / m;
      total += u * u * u;
      if (!grad) return;
      const double dchi_dd = -3.0 * u * u / m;
      const WorldCapsule& a = ctx.kin.capsules[c.capsule];
      const bool cross_arm = c.other_capsule >= 0 && !c.same_arm;
      if (!(decoupled && cross_arm && a.arm == kManipulator)) {
        grad->wrench[a.arm].addPointGradient(a.body, c.point_W, dchi_dd * c.normal_W);
      }
      if (c.other_capsule >= 0) {
        const WorldCapsule& b = ctx.kin.capsules[c.other_capsule];
        if (!(decoupled && cross_arm && b.arm == kManipulator)) {
          grad->wrench[b.arm].addPointGradient(b.body, c.other_point_W, -dchi_dd * c.normal_W);
        }
      }
    };
    if (decoupled) {
      ctx.collision.forEachClosePairManipulatorAt(ctx.kin, params_.margins, ctx.history.capsule_a_prev_W,
                                                  ctx.history.capsule_b_prev_W, add);
    } else {
      ctx.collision.forEachClosePair(ctx.kin, params_.margins, add);
    }
    return total;
  }

 private:
  CollisionTermParams params_;
};

// (7) Camera upright: (image-right axis . world up)^2, zero when the horizon is level.
class CameraUpright final : public Objective {
 public:
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const double s = ctx.kin.camera_side_W.z();
    if (grad) {
      grad->wrench[kCameraArm].addDirectionGradient(ctx.kin.cameraBody(), ctx.kin.camera_side_W,
                                                    Eigen::Vector3d(0.0, 0.0, 2.0 * s));
    }
    return s * s;
  }
};

// (8) Occlusion by the manipulator: sum over its occluder links of exp(-d^2 / (2 sigma^2)), d the distance
// between the line of sight [camera, visual target] and the link's capsule axis.
class ManipulatorOcclusion final : public Objective {
 public:
  ManipulatorOcclusion(const OcclusionParams& occlusion, const ViewpointCoupling& coupling)
      : sigma_m_(occlusion.sigma_m), coupling_(coupling) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const double two_sigma2 = 2.0 * sigma_m_ * sigma_m_;
    const Eigen::Vector3d c = ctx.kin.p_W_camera;
    const Eigen::Vector3d t = visualTarget(ctx, coupling_);
    double total = 0.0;
    const bool coupled = coupling_.moves_manipulator;
    for (int idx : ctx.occluder_capsules) {
      const WorldCapsule& link = ctx.kin.capsules[idx];
      const SegmentSegmentResult r = coupled ? closestSegmentSegment(c, t, link.a_W, link.b_W)
                                             : closestSegmentSegment(c, t, ctx.history.capsule_a_prev_W[idx],
                                                                     ctx.history.capsule_b_prev_W[idx]);
      const double e = std::exp(-r.distance * r.distance / two_sigma2);
      total += e;
      if (!grad || r.distance < 1e-12) continue;
      const double dchi_dd = -2.0 * r.distance / two_sigma2 * e;
      const Eigen::Vector3d n = (r.point_on_p - r.point_on_q) / r.distance;  // d(d)/d(point on sight line)
      grad->wrench[kCameraArm].addPointGradient(ctx.kin.cameraBody(), c, (1.0 - r.s) * dchi_dd * n);
      addVisualTargetGradient(ctx, coupling_, r.s * dchi_dd * n, grad);
      if (coupled) grad->wrench[kManipulator].addPointGradient(link.body, r.point_on_q, -dchi_dd * n);
    }
    return total;
  }

 private:
  double sigma_m_;
  ViewpointCoupling coupling_;
};

// (9) Look-at (paper eq. 5): distance from the visual target to the segment [c, c + gamma f_c]. With the
// target behind the camera (s = (t - c) . f_c < 0) that distance is |t - c| whatever the camera's
// orientation: the paper's term gives a camera facing away no reason to turn. There vpsc uses
// |t - c| + s^2 / |t - c| instead, equal to it (with the same derivative) at s = 0 and growing to 2 |t - c|
// when the camera faces straight away, so the gradient turns the camera towards the target.
class LookAt final : public Objective {
 public:
  LookAt(const LookAtParams& params, const ViewpointCoupling& coupling)
      : params_(params), coupling_(coupling) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const double gamma = params_.ray_length_m;
    const Eigen::Vector3d c = ctx.kin.p_W_camera;
    const Eigen::Vector3d f = ctx.kin.camera_forward_W;
    const Eigen::Vector3d t = visualTarget(ctx, coupling_);
    const Eigen::Vector3d r = t - c;
    const double along = r.dot(f);
    if (along < 0.0) {
      const double len = r.norm();
      if (len < 1e-15) return 0.0;
      if (grad) {
        const Eigen::Vector3d d_t = (1.0 - along * along / (len * len)) * r / len + (2.0 * along / len) * f;
        grad->wrench[kCameraArm].addPointGradient(ctx.kin.cameraBody(), c, -d_t);
        grad->wrench[kCameraArm].addDirectionGradient(ctx.kin.cameraBody(), f, (2.0 * along / len) * r);
        addVisualTargetGradient(ctx, coupling_, d_t, grad);
      }
      return len + along * along / len;
    }
    const double s = std::min(gamma, along);  // distance along the ray, m
    const Eigen::Vector3d diff = t - (c + s * f);
    const double d = diff.norm();
    if (grad && d > 1e-15) {
      const Eigen::Vector3d n = diff / d;
      grad->wrench[kCameraArm].addPointGradient(ctx.kin.cameraBody(), c, -n);
      grad->wrench[kCameraArm].addDirectionGradient(ctx.kin.cameraBody(), f, -s * n);
      addVisualTargetGradient(ctx, coupling_, n, grad);
    }
    return d;
  }

 private:
  LookAtParams params_;
  ViewpointCoupling coupling_;
};

// (10) Visibility cones (paper eq. 2): angle between f_m and f_c minus r_o (outer), or r_i minus it (inner).
class Cone final : public Objective {
 public:
  Cone(bool outer, const ViewpointCoupling& coupling) : outer_(outer), coupling_(coupling) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    Eigen::Vector3d d_fm, d_fc;
    const double angle = angleBetween(toolManipulationAxis(ctx, coupling_), ctx.kin.camera_forward_W,
                                      grad ? &d_fm : nullptr, grad ? &d_fc : nullptr);
    const double sign = outer_ ? 1.0 : -1.0;
    if (grad) {
      if (coupling_.moves_manipulator) {
        grad->wrench[kManipulator].addDirectionGradient(ctx.kin.tipBody(), ctx.kin.manipulation_axis_W,
                                                        sign * d_fm);
      }
      grad->wrench[kCameraArm].addDirectionGradient(ctx.kin.cameraBody(), ctx.kin.camera_forward_W,
                                                    sign * d_fc);
    }
    return outer_ ? angle - ctx.view.outer_cone_rad : ctx.view.inner_cone_rad - angle;
  }

 private:
  bool outer_;
  ViewpointCoupling coupling_;
};

// (11) Camera distance (paper eq. 3): (|p_vt - p_cam| - d)^2, p_vt the tool's visual target point.
class CameraDistance final : public Objective {
 public:
  explicit CameraDistance(const ViewpointCoupling& coupling) : coupling_(coupling) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const Eigen::Vector3d diff = toolVisualTarget(ctx, coupling_) - ctx.kin.p_W_camera;
    const double len = diff.norm();
    const double e = len - ctx.view.goal_distance_m;
    if (grad && len > 1e-15) {
      const Eigen::Vector3d g = 2.0 * e * diff / len;
      if (coupling_.moves_manipulator) {
        grad->wrench[kManipulator].addPointGradient(ctx.kin.tipBody(), ctx.kin.p_W_visual_target, g);
      }
      grad->wrench[kCameraArm].addPointGradient(ctx.kin.cameraBody(), ctx.kin.p_W_camera, -g);
    }
    return e * e;
  }

 private:
  ViewpointCoupling coupling_;
};

// (12) Camera nudge (paper eq. 4): |(c_prev + lambda R_prev g) - p_cam|.
class CameraNudge final : public Objective {
 public:
  explicit CameraNudge(const NudgeParams& params) : params_(params) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const Eigen::Vector3d goal =
        ctx.history.camera_position_prev_W +
        params_.gain_m * (ctx.history.camera_rotation_prev_W * ctx.view.nudge_camera);
    const Eigen::Vector3d diff = ctx.kin.p_W_camera - goal;
    const double n = diff.norm();
    if (grad && n > 1e-15)
      grad->wrench[kCameraArm].addPointGradient(ctx.kin.cameraBody(), ctx.kin.p_W_camera, diff / n);
    return n;
  }

 private:
  NudgeParams params_;
};

// Scene occlusion (not in the paper, whose objective 8 covers only the manipulator's links): sum over scene
// objects of max(0, m - sd), sd the signed distance between the object and the line of sight from the camera
// to the visual target (stopped m short of the target, so that furniture the tool itself is near does not
// count), m the margin. Negative sd means the line of sight passes through the object; its gradient moves
// the camera so the line of sight slips out of the object by the shortest way. Objects further than m from
// the line of sight cost nothing (a bounding-sphere test skips them).
class SceneOcclusion final : public Objective {
 public:
  SceneOcclusion(const OcclusionParams& occlusion, const ViewpointCoupling& coupling)
      : margin_m_(occlusion.scene_margin_m), coupling_(coupling) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const double m = margin_m_;
    const Eigen::Vector3d c = ctx.kin.p_W_camera;
    const Eigen::Vector3d t = visualTarget(ctx, coupling_);
    const double len = (t - c).norm();
    if (len <= 2.0 * m) return 0.0;
    const Eigen::Vector3d end = c + (t - c) * ((len - m) / len);
    double total = 0.0;
    for (const Shape& shape : ctx.collision.scene().objects) {
      const Eigen::Vector3d centre = shape.X_W_shape.translation();
      const double s0 = closestParameterPointSegment(centre, c, end);
      if ((c + s0 * (end - c) - centre).norm() > shape.boundingRadius() + m) continue;
      const SegmentShapeResult r = signedDistanceSegmentShape(shape, c, end);
      if (r.signed_distance >= m) continue;
      total += m - r.signed_distance;
      if (!grad) continue;
      // The closest point is P = c + s (1 - m / len) (t - c) (envelope theorem: s held); differentiate it in
      // c and t, including the shortening's dependence on len = |t - c|.
      const double s_full = r.s * (len - m) / len;
      const Eigen::Vector3d extra = (r.s * m * r.normal_W.dot(t - c) / (len * len * len)) * (t - c);
      grad->wrench[kCameraArm].addPointGradient(ctx.kin.cameraBody(), c,
                                                -((1.0 - s_full) * r.normal_W - extra));
      addVisualTargetGradient(ctx, coupling_, -(s_full * r.normal_W + extra), grad);
    }
    return total;
  }

 private:
  double margin_m_;
  ViewpointCoupling coupling_;
};

// Camera position goal (the ray-cast viewpoint search): |p_cam - candidate| while a candidate is active.
class CameraPosition final : public Objective {
 public:
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    if (!ctx.view.camera_position_goal_active) return 0.0;
    const Eigen::Vector3d diff = ctx.kin.p_W_camera - ctx.view.camera_position_goal_W;
    const double n = diff.norm();
    if (grad && n > 1e-15)
      grad->wrench[kCameraArm].addPointGradient(ctx.kin.cameraBody(), ctx.kin.p_W_camera, diff / n);
    return n;
  }
};

// Camera posture goal (the viewpoint search's recovery): |theta_c - posture| while active, rad.
class CameraPosture final : public Objective {
 public:
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    if (!ctx.view.camera_posture_goal_active) return 0.0;
    const int off = ctx.kin.offset(kCameraArm), n = ctx.kin.pair().cameraDof();
    double sq = 0.0;
    for (int j = 0; j < n; ++j) {
      const double e = ctx.theta[off + j] - ctx.view.camera_posture_goal[j];
      sq += e * e;
    }
    const double norm = std::sqrt(sq);
    if (grad && norm > 1e-15) {
      for (int j = 0; j < n; ++j)
        grad->theta[off + j] += (ctx.theta[off + j] - ctx.view.camera_posture_goal[j]) / norm;
    }
    return norm;
  }
};

// Keep the end effectors apart (the ADC baseline's term, method notes section 5): exp(-d^2 / (2 sigma^2)),
// d the distance between the camera and the tool's visual target, sigma the occlusion width.
class KeepApart final : public Objective {
 public:
  KeepApart(const OcclusionParams& occlusion, const ViewpointCoupling& coupling)
      : sigma_m_(occlusion.sigma_m), coupling_(coupling) {}
  double chi(const ObjectiveContext& ctx, ChiGradient* grad) const override {
    const double two_sigma2 = 2.0 * sigma_m_ * sigma_m_;
    const Eigen::Vector3d diff = ctx.kin.p_W_camera - toolVisualTarget(ctx, coupling_);
    const double e = std::exp(-diff.squaredNorm() / two_sigma2);
    if (grad) {
      const Eigen::Vector3d g = -2.0 * e / two_sigma2 * diff;  // d chi / d p_camera
      grad->wrench[kCameraArm].addPointGradient(ctx.kin.cameraBody(), ctx.kin.p_W_camera, g);
      if (coupling_.moves_manipulator) {
        grad->wrench[kManipulator].addPointGradient(ctx.kin.tipBody(), ctx.kin.p_W_visual_target, -g);
      }
    }
    return e;
  }

 private:
  double sigma_m_;
  ViewpointCoupling coupling_;
};

struct Registration {
  std::string name;
  ObjectiveFactory make;
};

const std::vector<Registration>& registry() {
  using P = ObjectiveTermParams;
  static const std::vector<Registration> r = {
      {"ee_position", [](const P&) { return std::make_unique<EePosition>(); }},
      {"ee_orientation", [](const P&) { return std::make_unique<EeOrientation>(); }},
      {"joint_velocity", [](const P&) { return std::make_unique<JointDifference>(1); }},
      {"joint_acceleration", [](const P&) { return std::make_unique<JointDifference>(2); }},
      {"joint_jerk", [](const P&) { return std::make_unique<JointDifference>(3); }},
      {"collision", [](const P& p) { return std::make_unique<Collision>(p.collision); }},
      {"camera_upright", [](const P&) { return std::make_unique<CameraUpright>(); }},
      {"manipulator_occlusion",
       [](const P& p) { return std::make_unique<ManipulatorOcclusion>(p.occlusion, p.viewpoint); }},
      {"look_at", [](const P& p) { return std::make_unique<LookAt>(p.look_at, p.viewpoint); }},
      {"cone_outer", [](const P& p) { return std::make_unique<Cone>(true, p.viewpoint); }},
      {"cone_inner", [](const P& p) { return std::make_unique<Cone>(false, p.viewpoint); }},
      {"camera_distance", [](const P& p) { return std::make_unique<CameraDistance>(p.viewpoint); }},
      {"camera_nudge", [](const P& p) { return std::make_unique<CameraNudge>(p.nudge); }},
      {"keep_apart", [](const P& p) { return std::make_unique<KeepApart>(p.occlusion, p.viewpoint); }},
      {"scene_occlusion",
       [](const P& p) { return std::make_unique<SceneOcclusion>(p.occlusion, p.viewpoint); }},
      {"camera_position", [](const P&) { return std::make_unique<CameraPosition>(); }},
      {"camera_posture", [](const P&) { return std::make_unique<CameraPosture>(); }},
  };
  return r;
}

}  // namespace

const std::vector<std::string>& registeredObjectiveNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& r : registry()) n.push_back(r.name);
    return n;
  }();
  return names;
}

std::unique_ptr<Objective> makeObjective(const std::string& name, const ObjectiveTermParams& params) {
  for (const auto& r : registry()) {
    if (r.name == name) return r.make(params);
  }
  std::string valid;
  for (const auto& n : registeredObjectiveNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw ConfigError("unknown objective '" + name + "'; registered objectives: " + valid);
}

}  // namespace vpsc
