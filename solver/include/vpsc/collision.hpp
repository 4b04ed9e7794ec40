// Collision model of the pair: capsules of both arms against each other and against the static scene.
//
// Which pairs are checked is decided once: every capsule pair of different arms; pairs of one arm whose
// bodies are neither the same nor adjacent in the chain; every capsule on a moving body against every scene
// object. Pairs are then dropped if sampling 500 random configurations (seeded) shows they can never change
// (rigidly related, e.g. two bases) or are in contact in >= 95% of samples, and pairs of one arm that are in
// contact in the pair file's start configuration (MoveIt's "default" rule: the enclosing capsules of compact
// wrists overlap where the real housings do not). No motion can make such pairs better; keeping them would
// only distort the penalty. Each kind of pair has its own penalty margin (see CollisionMargins): links of one
// arm are structurally close, and links near a base are always near the surface the arm stands on.
#pragma once

#include <string>
#include <vector>

#include "vpsc/dual_arm.hpp"
#include "vpsc/scene.hpp"

namespace vpsc {

/// Clearances below which the collision penalty is active, per kind of pair, m.
struct CollisionMargins {
  double arm_arm_m = 0.1;  ///< a link of one arm and a link of the other
  double self_m = 0.03;    ///< two links of one arm
  double scene_m = 0.05;   ///< a link and a scene object
};

/// One close pair after a query. Clearance is the surface-to-surface distance (negative when penetrating).
struct Contact {
  double clearance_m = 0.0;
  int capsule = 0;                ///< index into DualArmKinematics::capsules
  Eigen::Vector3d point_W;        ///< closest point on that capsule's axis
  Eigen::Vector3d normal_W;       ///< d(clearance)/d(point_W): unit, pointing away from the other body
  int other_capsule = -1;         ///< the other arm capsule, or -1 for a scene object
  bool same_arm = false;          ///< both capsules on one arm
  double margin_m = 0.0;          ///< the margin that applied to this pair
  int object = -1;                ///< scene object index, or -1
  Eigen::Vector3d other_point_W;  ///< closest point on the other capsule's axis (arm pairs)
};

/// Smallest clearances over all checked pairs (allocation-free; CollisionModel::describe names them).
struct DistanceReport {
  double min_arm_arm_m = 1e9;        ///< smallest clearance between capsules of the two arms or of one arm
  double min_arm_scene_m = 1e9;      ///< smallest clearance between a capsule and a scene object
  double total_penetration_m = 0.0;  ///< sum over pairs of max(0, -clearance)
  int arm_arm_capsules[2] = {-1, -1};
  int arm_scene_capsule = -1;
  int arm_scene_object = -1;
  double minClearance() const { return min_arm_arm_m < min_arm_scene_m ? min_arm_arm_m : min_arm_scene_m; }
  bool inCollision(double clearance_m = 0.0) const {
    return min_arm_arm_m < clearance_m || min_arm_scene_m < clearance_m;
  }
};

class CollisionModel {
 public:
  /// `kin` gives the capsule layout; `scene` must outlive this object.
  CollisionModel(const DualArmKinematics& kin, const Scene& scene);

  /// Calls f(const Contact&) for every checked pair with clearance below its kind's margin (after update()).
  /// Allocation-free.
  template <class F>
  void forEachClosePair(const DualArmKinematics& kin, const CollisionMargins& margins, F&& f) const;

  /// Same, except that in pairs of a manipulator capsule and a camera-arm capsule the manipulator capsule is
  /// taken at the given world endpoints (indexed like kin.capsules; e.g. the previous update's) instead of
  /// kin's: the camera arm yields to a manipulator that does not move for it.
  template <class F>
  void forEachClosePairManipulatorAt(const DualArmKinematics& kin, const CollisionMargins& margins,
                                     const std::vector<Eigen::Vector3d>& manipulator_a_W,
                                     const std::vector<Eigen::Vector3d>& manipulator_b_W, F&& f) const;

  /// Exact smallest clearances over all checked pairs.
  DistanceReport distances(const DualArmKinematics& kin) const;

  int numArmPairs() const { return static_cast<int>(arm_pairs_.size()); }
  int numScenePairs() const { return static_cast<int>(scene_pairs_.size()); }
  /// Pairs dropped by the sampling rule, as "link_a <-> link_b (reason)" lines (for vpsc-kin pair;
  /// docs/robots.md#vpsc-kin).
  const std::vector<std::string>& droppedPairs() const { return dropped_; }
  std::string capsuleName(const DualArmKinematics& kin, int capsule) const;
  /// "arm-arm 0.123 m (a <-> b), arm-scene 0.045 m (c <-> table)".
  std::string describe(const DualArmKinematics& kin, const DistanceReport& report) const;
  const Scene& scene() const { return scene_; }

 private:
  struct ArmPair {
    int a, b;
    bool same_arm;
  };
  struct ScenePair {
    int capsule, object;
  };
  bool armPairContact(const DualArmKinematics& kin, const ArmPair& p, double margin_m, Contact* c,
                      const std::vector<Eigen::Vector3d>* manipulator_a_W = nullptr,
                      const std::vector<Eigen::Vector3d>* manipulator_b_W = nullptr) const;
  bool scenePairContact(const DualArmKinematics& kin, const ScenePair& p, double margin_m, Contact* c) const;

  const Scene& scene_;
  std::vector<ArmPair> arm_pairs_;
  std::vector<ScenePair> scene_pairs_;
  std::vector<std::string> dropped_;
};

template <class F>
void CollisionModel::forEachClosePair(const DualArmKinematics& kin, const CollisionMargins& margins,
                                      F&& f) const {
  Contact c;
  for (const ArmPair& p : arm_pairs_) {
    if (armPairContact(kin, p, p.same_arm ? margins.self_m : margins.arm_arm_m, &c)) f(c);
  }
  for (const ScenePair& p : scene_pairs_) {
    if (scenePairContact(kin, p, margins.scene_m, &c)) f(c);
  }
}

template <class F>
void CollisionModel::forEachClosePairManipulatorAt(const DualArmKinematics& kin,
                                                   const CollisionMargins& margins,
                                                   const std::vector<Eigen::Vector3d>& manipulator_a_W,
                                                   const std::vector<Eigen::Vector3d>& manipulator_b_W,
                                                   F&& f) const {
  Contact c;
  for (const ArmPair& p : arm_pairs_) {
    if (p.same_arm ? armPairContact(kin, p, margins.self_m, &c)
                   : armPairContact(kin, p, margins.arm_arm_m, &c, &manipulator_a_W, &manipulator_b_W)) {
      f(c);
    }
  }
  for (const ScenePair& p : scene_pairs_) {
    if (scenePairContact(kin, p, margins.scene_m, &c)) f(c);
  }
}

}  // namespace vpsc
