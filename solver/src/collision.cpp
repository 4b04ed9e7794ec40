#include "vpsc/collision.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace vpsc {
namespace {

constexpr int kPairSamples = 500;
constexpr double kAlwaysInContactFraction = 0.95;
constexpr double kRigidVariation_m = 1e-6;

Eigen::VectorXd randomConfiguration(const RobotPair& pair, std::mt19937_64& rng) {
  Eigen::VectorXd q(pair.dof());
  int i = 0;
  for (const RobotModel* m : {&pair.manipulator.model, &pair.camera_arm.model}) {
    for (const JointInfo& j : m->joints()) {
      const double lo = std::isfinite(j.lower) ? j.lower : -M_PI;
      const double hi = std::isfinite(j.upper) ? j.upper : M_PI;
      q[i++] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
  }
  return q;
}

}  // namespace

CollisionModel::CollisionModel(const DualArmKinematics& kin, const Scene& scene) : scene_(scene) {
  const auto& caps = kin.capsules;
  std::vector<ArmPair> arm_candidates;
  for (int i = 0; i < static_cast<int>(caps.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(caps.size()); ++j) {
      const WorldCapsule& a = caps[i];
      const WorldCapsule& b = caps[j];
      if (a.arm == b.arm && std::abs(a.body - b.body) <= 1) continue;  // same or adjacent bodies
      arm_candidates.push_back({i, j, a.arm == b.arm});
    }
  }
  std::vector<ScenePair> scene_candidates;
  for (int i = 0; i < static_cast<int>(caps.size()); ++i) {
    if (caps[i].body == 0) continue;  // rigidly fixed to the world
    for (int o = 0; o < static_cast<int>(scene.objects.size()); ++o) scene_candidates.push_back({i, o});
  }

  // Sample to find pairs that are rigid or always in contact.
  DualArmKinematics sampler(kin.pair());
  std::mt19937_64 rng(20190521);
  const size_t n_arm = arm_candidates.size();
  const size_t n_all = n_arm + scene_candidates.size();
  std::vector<int> contacts(n_all, 0);
  std::vector<bool> contact_at_start(n_all, false);
  std::vector<double> lo(n_all, 1e9), hi(n_all, -1e9);
  constexpr double kHuge = 1e9;
  Contact c;
  for (int s = 0; s < kPairSamples; ++s) {
    sampler.update(s == 0 ? kin.pair().startConfiguration() : randomConfiguration(kin.pair(), rng));
    for (size_t k = 0; k < n_all; ++k) {
      const bool found = k < n_arm ? armPairContact(sampler, arm_candidates[k], kHuge, &c)
                                   : scenePairContact(sampler, scene_candidates[k - n_arm], kHuge, &c);
      const double d = found ? c.clearance_m : kHuge;
      lo[k] = std::min(lo[k], d);
      hi[k] = std::max(hi[k], d);
      if (d < 0.0) ++contacts[k];
      if (s == 0 && d < 0.0) contact_at_start[k] = true;
    }
  }
  for (size_t k = 0; k < n_all; ++k) {
    const bool rigid = hi[k] - lo[k] < kRigidVariation_m;
    const bool always = contacts[k] >= kAlwaysInContactFraction * kPairSamples;
    const bool self_default = k < n_arm && arm_candidates[k].same_arm && contact_at_start[k];
    std::string name;
    if (k < n_arm) {
      name = capsuleName(kin, arm_candidates[k].a) + " <-> " + capsuleName(kin, arm_candidates[k].b);
    } else {
      name = capsuleName(kin, scene_candidates[k - n_arm].capsule) + " <-> " +
             scene.objects[scene_candidates[k - n_arm].object].name;
    }
    if (rigid || always || self_default) {
      const char* why = rigid    ? " (rigidly related"
                        : always ? " (in contact in >= 95% of samples"
                                 : " (one arm, in contact in the start configuration";
      dropped_.push_back(name + why + std::string(rigid && lo[k] < 0.0 ? ", in contact)" : ")"));
    } else if (k < n_arm) {
      arm_pairs_.push_back(arm_candidates[k]);
    } else {
      scene_pairs_.push_back(scene_candidates[k - n_arm]);
    }
  }
}

std::string CollisionModel::capsuleName(const DualArmKinematics& kin, int capsule) const {
  const WorldCapsule& w = kin.capsules[capsule];
  return std::string(w.arm == kManipulator ? "manipulator/" : "camera_arm/") +
         kin.model(w.arm).capsules()[w.model_index].link;
}

bool CollisionModel::armPairContact(const DualArmKinematics& kin, const ArmPair& p, double margin_m,
                                    Contact* c, const std::vector<Eigen::Vector3d>* manipulator_a_W,
                                    const std::vector<Eigen::Vector3d>* manipulator_b_W) const {
  const WorldCapsule& a = kin.capsules[p.a];
  const WorldCapsule& b = kin.capsules[p.b];
  const bool override_a = manipulator_a_W && a.arm == kManipulator;
  const bool override_b = manipulator_a_W && b.arm == kManipulator;
  const Eigen::Vector3d& a0 = override_a ? (*manipulator_a_W)[p.a] : a.a_W;
  const Eigen::Vector3d& a1 = override_a ? (*manipulator_b_W)[p.a] : a.b_W;
  const Eigen::Vector3d& b0 = override_b ? (*manipulator_a_W)[p.b] : b.a_W;
  const Eigen::Vector3d& b1 = override_b ? (*manipulator_b_W)[p.b] : b.b_W;
  const SegmentSegmentResult r = closestSegmentSegment(a0, a1, b0, b1);
  const double clearance = r.distance - a.radius - b.radius;
  if (clearance >= margin_m) return false;
  c->clearance_m = clearance;
  c->margin_m = margin_m;
  c->capsule = p.a;
  c->point_W = r.point_on_p;
  c->other_capsule = p.b;
  c->same_arm = p.same_arm;
  c->object = -1;
  c->other_point_W = r.point_on_q;
  const Eigen::Vector3d diff = r.point_on_p - r.point_on_q;
  // Axes that touch exactly have no defined normal; any unit vector is a valid subgradient there.
  c->normal_W = r.distance > 1e-12 ? Eigen::Vector3d(diff / r.distance) : Eigen::Vector3d::UnitZ();
  return true;
}

bool CollisionModel::scenePairContact(const DualArmKinematics& kin, const ScenePair& p, double margin_m,
                                      Contact* c) const {
  const WorldCapsule& a = kin.capsules[p.capsule];
  const Shape& shape = scene_.objects[p.object];
  // Broad phase: the capsule's bounding sphere against the shape itself. The signed distance is 1-Lipschitz,
  // so no point of the capsule is closer than sd(mid) - (half length + radius). A bounding sphere of the
  // shape would be useless for large flat objects such as a table.
  const Eigen::Vector3d mid = 0.5 * (a.a_W + a.b_W);
  const double capsule_bound = 0.5 * (a.b_W - a.a_W).norm() + a.radius;
  const double centre_distance = (mid - shape.X_W_shape.translation()).norm() - shape.boundingRadius();
  if (centre_distance - capsule_bound >= margin_m) return false;  // cheapest test first
  if (signedDistancePointShape(shape, mid).signed_distance - capsule_bound >= margin_m) return false;
  const SegmentShapeResult r = signedDistanceSegmentShape(shape, a.a_W, a.b_W);
  const double clearance = r.signed_distance - a.radius;
  if (clearance >= margin_m) return false;
  c->clearance_m = clearance;
  c->margin_m = margin_m;
  c->capsule = p.capsule;
  c->point_W = r.point_on_segment_W;
  c->normal_W = r.normal_W;
  c->other_capsule = -1;
  c->same_arm = false;
  c->object = p.object;
  c->other_point_W = r.point_on_segment_W - r.normal_W * r.signed_distance;
  return true;
}

DistanceReport CollisionModel::distances(const DualArmKinematics& kin) const {
  DistanceReport report;
  Contact c;
  constexpr double kNoMargin = 1e9;
  auto note = [&](const Contact& k) {
    if (k.clearance_m < 0.0) report.total_penetration_m -= k.clearance_m;
    if (k.object < 0) {
      if (k.clearance_m < report.min_arm_arm_m) {
        report.min_arm_arm_m = k.clearance_m;
        report.arm_arm_capsules[0] = k.capsule;
        report.arm_arm_capsules[1] = k.other_capsule;
      }
    } else if (k.clearance_m < report.min_arm_scene_m) {
      report.min_arm_scene_m = k.clearance_m;
      report.arm_scene_capsule = k.capsule;
      report.arm_scene_object = k.object;
    }
  };
  for (const ArmPair& p : arm_pairs_) {
    if (armPairContact(kin, p, kNoMargin, &c)) note(c);
  }
  // Scene pairs: the exact distance is needed only where the broad-phase bound says the pair could be the new
  // minimum or penetrate (the exact search costs about 100 times the bound).
  for (const ScenePair& p : scene_pairs_) {
    const double bound = std::max(0.0, report.min_arm_scene_m);
    if (scenePairContact(kin, p, bound, &c)) note(c);
  }
  return report;
}

std::string CollisionModel::describe(const DualArmKinematics& kin, const DistanceReport& r) const {
  char buf[64];
  std::string out = "arm-arm ";
  if (r.arm_arm_capsules[0] >= 0) {
    std::snprintf(buf, sizeof buf, "%.4f m", r.min_arm_arm_m);
    out += buf + std::string(" (") + capsuleName(kin, r.arm_arm_capsules[0]) + " <-> " +
           capsuleName(kin, r.arm_arm_capsules[1]) + ")";
  } else {
    out += "(no pairs)";
  }
  out += ", arm-scene ";
  if (r.arm_scene_capsule >= 0) {
    std::snprintf(buf, sizeof buf, "%.4f m", r.min_arm_scene_m);
    out += buf + std::string(" (") + capsuleName(kin, r.arm_scene_capsule) + " <-> " +
           scene_.objects[r.arm_scene_object].name + ")";
  } else {
    out += "(no objects)";
  }
  return out;
}

}  // namespace vpsc
