// View recovery: when the optimisation cannot bring the camera to a view (the camera arm is caught on a wall,
// folded under itself, or the only views need a wide detour), a joint-space motion plan for the camera arm to
// a configuration known to see the end effector. The plan is a reference the solver follows (the
// camera_posture term pulls towards a point a little way along it); the solver keeps every other objective,
// so the manipulator still holds its pose and collisions are still avoided at every update.
//
//  - PostureLibrary: camera-arm configurations that see the end effector fully, upright, collision-free
//    with clearance and away from singularities: IK to the views a free camera has, then random samples.
//  - CameraArmPlanner: RRT-Connect (Kuffner and LaValle 2000) in the camera arm's joint space, manipulator
//    fixed, from the current configuration (and the way the arm came) to any of several goal postures (a
//    multi-root goal tree); every edge checked at a fixed joint resolution; then shortcut.
//  - ViewRecovery: the two together -- goals are postures found from the arm's current joints and the
//    library postures quickest to reach, skipping given-up ones.
//
// Deterministic for a given generator. Allocates, and takes milliseconds to a few hundred (the library
// build, once per episode; a hard plan): it runs only when the viewpoint search has given up, not every
// update.
#pragma once

#include <random>
#include <vector>

#include "vpsc/collision.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/objectives.hpp"
#include "vpsc/visibility.hpp"

namespace vpsc {

/// Smallest clearances, m, of the checked pairs that involve a camera-arm capsule, capped at cap_m (pairs
/// farther apart are not measured): against the manipulator and the scene, and within the camera arm. The
/// manipulator's own pairs and its pairs with the scene do not change while only the camera arm moves, so
/// they do not limit the recovery (in the light-bulb task the UR5's wrist is within 3 cm of its own
/// flange); and links of one arm are structurally close (a Jaco's base and second link are within 3 cm in
/// most configurations), so they get their own, smaller clearance.
struct CameraArmClearances {
  double others_m;
  double self_m;
  double all_m;  ///< over every checked pair, the manipulator's own included (negative: in collision)
};
CameraArmClearances cameraArmClearances(const CollisionModel& collision, const DualArmKinematics& kin,
                                        double cap_m);

/// q with each continuous joint moved by whole turns to the value nearest `near` (the same configuration,
/// reached without unwinding a turn).
CameraPosture nearestEquivalent(const RobotModel& model, const CameraPosture& q, const Eigen::VectorXd& near);

/// The camera arm's manipulability at its tip link (as the solver's floor measures it), after kin.update.
double cameraArmManipulability(const DualArmKinematics& kin, ManipulabilityWorkspace& ws,
                               Eigen::VectorXd& no_gradient);

/// How the library is filled: first by inverse kinematics to upright viewpoints on spheres around the visual
/// target that a free camera would see it from (the views in a refrigerator or under a fixture are a few
/// per cent of all directions: random joint samples almost never land on one), then by random joint samples.
struct PostureLibraryParams {
  int view_directions = 128;  ///< per radius (Fibonacci sphere)
  std::vector<double> view_radii_m = {0.45, 0.6, 0.8};
  int ik_seeds = 2;                  ///< random starts of the IK per viewpoint
  int samples = 2000;                ///< then random camera-arm configurations tried
  int max_postures = 32;             ///< the build stops when it has this many
  double clearance_m = 0.03;         ///< of the camera arm from the manipulator and the scene
  double self_clearance_m = 0.005;   ///< between links of the camera arm
  double max_upright_error = 0.1;    ///< |image-right . world up| at most this
  double min_manipulability = 0.02;  ///< of the camera arm (CameraArmPlannerParams::min_manipulability)
  double min_separation_rad = 0.3;   ///< postures closer than this (joint space) are one
};

class PostureLibrary {
 public:
  PostureLibrary(const RobotPair& pair, PostureLibraryParams params);
  /// Rebuilds for the manipulator at theta_manipulator.
  void build(const Eigen::VectorXd& theta_manipulator, const CollisionModel& collision,
             const VisibilityChecker& checker, std::mt19937_64& rng);
  /// Adds up to max_new postures found by inverse kinematics from the arms' state theta (the camera arm's
  /// joints as the IK start) to the library's views nearest the camera, trying at most max_tries views.
  /// Random starts land anywhere in joint space, and where the collision geometry splits it (a Sawyer
  /// shoulder flipped back past its head cannot swing over it) none may be reachable from where the arm is;
  /// solutions from the current joints usually are. Returns how many were added (the library holds at most
  /// 64).
  int addFrom(const Eigen::VectorXd& theta, int max_new, int max_tries, const CollisionModel& collision,
              const VisibilityChecker& checker);
  /// Drops the postures addFrom added (back to what build() found): for a new episode.
  void dropAdded() { postures_.resize(built_size_); }
  /// Minimum time to reach posture i from q_camera at the joints' velocity limits (the slowest joint counts).
  double timeTo(int i, const Eigen::VectorXd& q_camera) const;
  const CameraPosture& posture(int i) const { return postures_[static_cast<size_t>(i)]; }
  int size() const { return static_cast<int>(postures_.size()); }
  int fromInverseKinematics() const { return from_ik_; }  ///< of size(), found by the IK phase

 private:
  /// Damped least squares on the camera arm from theta (in/out) towards the camera pose, within the limits;
  /// true when it converges (1 mm, 0.01 rad).
  bool solveCameraIk(Eigen::VectorXd& theta, const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R_W);
  /// Upright, not a duplicate, visible, above the manipulability floor, collision-free with the clearances:
  /// then kept.
  bool accept(const Eigen::VectorXd& theta, const CollisionModel& collision,
              const VisibilityChecker& checker);
  const RobotPair& pair_;
  PostureLibraryParams params_;
  DualArmKinematics kin_;
  std::vector<CameraPosture> postures_;
  Eigen::VectorXd max_velocity_;
  Eigen::MatrixXd jacobian_;
  ManipulabilityWorkspace manipulability_ws_;
  int from_ik_ = 0;
  size_t built_size_ = 0;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Matrix3d>> views_;  ///< camera poses that see the target
};

struct CameraArmPlannerParams {
  /// Every configuration on the plan keeps these camera-arm clearances (cameraArmClearances; each capped at
  /// half the start's own, so a start pressed against a wall can still leave it).
  double clearance_m = 0.03;
  double self_clearance_m = 0.005;
  /// Every configuration keeps the camera arm's manipulability (sqrt det J J^T at its tip) at least this
  /// (capped at 0.9 times the start's own): the solver holds a floor on it (solver.yaml
  /// manipulability_min), and a path through a singularity would stop the arm there. Keep it above that
  /// floor.
  double min_manipulability = 0.02;
  /// Longest tree edge, in joint space with each joint scaled by the mean velocity limit over its own.
  double extend_rad = 0.3;
  double resolution_rad = 0.03;  ///< edges are checked at this spacing (largest joint step)
  int max_iterations = 4000;     ///< RRT-Connect iterations before giving up
  int shortcut_rounds = 200;     ///< random shortcut attempts on the found path
};

class CameraArmPlanner {
 public:
  /// `collision` must be built for the same pair and outlive the planner.
  CameraArmPlanner(const RobotPair& pair, const CollisionModel& collision, CameraArmPlannerParams params);
  /// A collision-free path for the camera arm from q_start to one of `goals` with the manipulator fixed at
  /// theta_manipulator: waypoints from q_start to the goal reached. False (path empty) if none was found in
  /// max_iterations, or if the start is in collision. *goal_reached is the index into goals.
  /// `history` (optional, oldest first): configurations the camera arm passed through on its way to
  /// q_start. They join the start tree as a chain back from q_start (each straight edge checked for
  /// collision, with no clearance demanded: the arm came that way), so that an arm that has worked itself
  /// into a pocket -- folded against a wall, where few directions are free -- can be led back out the way it
  /// came.
  bool plan(const Eigen::VectorXd& theta_manipulator, const Eigen::VectorXd& q_start,
            const std::vector<CameraPosture>& goals, std::mt19937_64& rng, std::vector<CameraPosture>* path,
            int* goal_reached, const std::vector<CameraPosture>* history = nullptr);
  /// Configurations checked and RRT iterations of the last plan (0 iterations: a direct edge sufficed).
  long lastChecks() const { return checks_; }
  int lastIterations() const { return iterations_; }
  /// Is the whole straight edge from a to b clear by these camera-arm clearances (checked at resolution_rad)?
  bool edgeClear(const Eigen::VectorXd& theta_manipulator, const CameraPosture& a, const CameraPosture& b,
                 double clearance_m, double self_clearance_m);

 private:
  struct Node {
    CameraPosture q;
    int parent;  ///< -1 for a root
    int root;    ///< the root it grew from (the goal index in the goal tree)
  };
  struct Clearance {
    double others_m, self_m;  ///< camera-arm clearances (cameraArmClearances)
    double manipulability;    ///< floor on cameraArmManipulability
  };
  enum class Extend { kTrapped, kAdvanced, kReached };
  Extend extend(std::vector<Node>& tree, const CameraPosture& target, const Clearance& clearance);
  int nearestNode(const std::vector<Node>& tree, const CameraPosture& q) const;
  bool clear(const CameraPosture& q, const Clearance& clearance);
  bool segmentClear(const CameraPosture& a, const CameraPosture& b, const Clearance& clearance);

  const RobotPair& pair_;
  const CollisionModel& collision_;
  CameraArmPlannerParams params_;
  DualArmKinematics kin_;
  Eigen::VectorXd theta_;
  Eigen::VectorXd lower_, upper_;  ///< sampling box (continuous joints: +-pi, widened to the start and goals)
  ManipulabilityWorkspace manipulability_ws_;
  Eigen::VectorXd no_gradient_;
  Eigen::VectorXd metric_;  ///< per-joint scale of the tree metric: mean velocity limit / the joint's
  long checks_ = 0;
  int iterations_ = 0;
};

/// Time to run the path at the joints' velocity limits, straight segment by segment (each as long as its
/// slowest joint needs), s: what the plan costs the operator at best.
double pathDuration(const RobotModel& model, const std::vector<CameraPosture>& path);

/// The camera arm's recent path, for CameraArmPlanner's start tree: a configuration is kept each time the
/// arm has moved spacing_rad (joint-space distance) from the last kept one. When full, every other one is
/// dropped, so the history still reaches back to the start of the episode at a coarser spacing.
class JointHistory {
 public:
  explicit JointHistory(double spacing_rad = 0.1, int capacity = 256);
  void reset();
  void record(const CameraPosture& q);
  const std::vector<CameraPosture>& poses() const { return poses_; }  ///< oldest first

 private:
  double spacing_rad_;
  size_t capacity_;
  std::vector<CameraPosture> poses_;
};

struct ViewRecoveryParams {
  PostureLibraryParams postures;
  CameraArmPlannerParams planner;
  int goals = 6;           ///< the plan may end at any of the postures this quickest to reach
  int attempts = 3;        ///< plans made (from other samples); the quickest (pathDuration) is kept
  int local_postures = 4;  ///< postures added by IK from the arm's joints before each plan (addFrom) ...
  int local_tries = 24;    ///< ... trying at most this many views
};

/// A recovery plan: waypoints for the camera arm, ending at library posture `posture_index`.
struct RecoveryPlan {
  int posture_index = -1;
  std::vector<CameraPosture> path;
};

class ViewRecovery {
 public:
  ViewRecovery(const RobotPair& pair, const CollisionModel& collision, const VisibilityChecker& checker,
               ViewRecoveryParams params);
  /// (Re)builds the posture library for the manipulator's configuration.
  void build(const Eigen::VectorXd& theta_manipulator, std::mt19937_64& rng);
  bool built() const { return built_; }
  /// Forgets what earlier plans added to the library (a new episode from another start).
  void resetEpisode() { library_.dropAdded(); }
  /// Plans from the arms' state theta = [manipulator; camera arm] to the quickest-to-reach postures not set
  /// in `avoided`. False if the library has none left or no path was found.
  bool plan(const Eigen::VectorXd& theta, unsigned long long avoided, std::mt19937_64& rng, RecoveryPlan* out,
            const JointHistory* history = nullptr);
  const PostureLibrary& library() const { return library_; }
  CameraArmPlanner& planner() { return planner_; }

 private:
  const RobotPair& pair_;
  const CollisionModel& collision_;
  const VisibilityChecker& checker_;
  ViewRecoveryParams params_;
  PostureLibrary library_;
  CameraArmPlanner planner_;
  bool built_ = false;
  std::vector<CameraPosture> goals_;
  std::vector<int> goal_indices_;
  std::vector<CameraPosture> candidate_;
};

}  // namespace vpsc
