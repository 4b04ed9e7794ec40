// An immutable serial-chain robot model built once from a URDF, and its forward kinematics.
//
// The chain from `base_link` to `tip_link` is reduced to bodies joined by movable joints: body 0 is
// everything rigidly attached to the base, body k+1 is everything rigidly attached to the child of movable
// joint k (fixed joints are merged; collision geometry of fixed-attached links, on or off the chain, moves
// into the body frame). Frames: `X_A_B` is the pose of frame B in frame A; `_W` suffixes are world-frame
// quantities; the world pose of the base link is given to the kinematics, so one model serves any mounting.
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "vpsc/geometry.hpp"

namespace vpsc {

enum class JointType { kRevolute, kContinuous, kPrismatic };

const char* jointTypeName(JointType type);
/// The unit of a joint's position: "m" for a prismatic joint, "rad" for the others.
const char* jointUnit(JointType type);

struct JointInfo {
  std::string name;
  JointType type = JointType::kRevolute;
  /// Pose of the joint frame in its parent body frame (joint origin; includes merged fixed joints).
  Eigen::Isometry3d X_parentbody_joint = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          ///< unit axis in the joint frame
  double lower = -std::numeric_limits<double>::infinity();  ///< rad (or m); -inf for continuous joints
  double upper = std::numeric_limits<double>::infinity();   ///< rad (or m); +inf for continuous joints
  double max_velocity = 0.0;                                ///< rad/s (or m/s), > 0
};

/// From this magnitude on (rad or m) formatJointPosition prints 6 significant digits in exponent notation.
constexpr double kLargestFixedPointJointPosition = 1e6;
/// A joint position for messages: at most 6 decimals (1 urad, 1 um), trailing zeros dropped -- "3.5",
/// "-6.283185", "10" --, a magnitude of kLargestFixedPointJointPosition or more with 6 significant digits --
/// "1e+100", "-1.79769e+308" -- and "inf", "-inf", "nan" as such.
std::string formatJointPosition(double q);
/// For a refusal of a position q beyond the joint's limits: the limits and how far beyond them q is,
/// "[-6.283185, 6.283185] by 1.2e-07 rad". The excess (2 significant digits) shows that a value just past a
/// limit, which 6 decimals print like the limit, is past it.
std::string limitsAndExcess(const JointInfo& joint, double q);

/// A named link on (or rigidly attached to) the chain.
struct LinkFrame {
  std::string name;
  int body = 0;  ///< body index, 0..num_joints
  Eigen::Isometry3d X_body_link = Eigen::Isometry3d::Identity();
};

/// A collision capsule with the link it came from (for reports), endpoints in the body frame.
struct BodyCapsule {
  std::string link;
  int body = 0;
  Capsule capsule;  ///< in the body frame
};

class RobotModel {
 public:
  /// Parses `urdf_path` with urdfdom and extracts the chain base_link -> tip_link. Throws ConfigError naming
  /// the file for: a missing/unreadable/malformed file, unknown links, a tip that is not below the base,
  /// revolute/prismatic joints without position limits, moving joints without a positive velocity limit,
  /// floating/planar joints on the chain, zero joint axes, collision geometry other than cylinder/sphere.
  static RobotModel fromUrdfFile(const std::string& urdf_path, const std::string& base_link,
                                 const std::string& tip_link);

  /// Same, for the longest chain of the URDF: from its root link to the leaf with the most movable joints
  /// above it (first in name order on ties). For inspecting a model without knowing its link names.
  static RobotModel fromUrdfFileLongestChain(const std::string& urdf_path);

  const std::string& name() const { return name_; }
  const std::string& sourcePath() const { return source_path_; }
  const std::string& baseLink() const { return base_link_; }
  const std::string& tipLink() const { return tip_link_; }
  int numJoints() const { return static_cast<int>(joints_.size()); }
  int numBodies() const { return numJoints() + 1; }
  const std::vector<JointInfo>& joints() const { return joints_; }
  const std::vector<LinkFrame>& links() const { return links_; }
  const std::vector<BodyCapsule>& capsules() const { return capsules_; }

  /// Finds a link on the chain (or fixed to it); nullptr if unknown.
  const LinkFrame* findLink(const std::string& name) const;
  /// Same, but throws ConfigError naming the model file and listing the known links.
  const LinkFrame& link(const std::string& name) const;
  /// The tip link frame.
  const LinkFrame& tip() const { return link(tip_link_); }

  /// Adds a capsule attached to a link of this model (e.g. a gripper or camera body not in the URDF).
  void addCapsule(const std::string& link_name, const Capsule& capsule_in_link);

  /// Throws ConfigError if q has the wrong size or a joint value is not finite or is outside its limits
  /// (tolerance in rad), naming `what`, the joint and the value.
  void checkConfiguration(const Eigen::VectorXd& q, const std::string& what, double tolerance = 1e-9) const;

  /// A configuration drawn uniformly within the joint limits ([-pi, pi] for continuous joints).
  Eigen::VectorXd sampleConfiguration(std::mt19937_64& rng) const;

 private:
  std::string name_, source_path_, base_link_, tip_link_;
  std::vector<JointInfo> joints_;
  std::vector<LinkFrame> links_;
  std::vector<BodyCapsule> capsules_;
};

/// Preallocated forward-kinematics buffers for one RobotModel (one per thread; no allocation after
/// construction).
struct KinematicsData {
  explicit KinematicsData(const RobotModel& model);
  std::vector<Eigen::Isometry3d> X_W_body;  ///< world pose of each body, size numBodies()
  Eigen::Matrix3Xd joint_axis_W;            ///< unit axis of each joint in world, 3 x numJoints()
  Eigen::Matrix3Xd joint_origin_W;          ///< a point on each joint axis in world, 3 x numJoints()
};

/// Forward kinematics of every body frame. X_W_base: world pose of the base link. q: numJoints() values.
void forwardKinematics(const RobotModel& model, const Eigen::Isometry3d& X_W_base, const Eigen::VectorXd& q,
                       KinematicsData& data);

/// World pose of a link after forwardKinematics.
Eigen::Isometry3d linkPose(const KinematicsData& data, const LinkFrame& link);

/// Geometric Jacobian (6 x numJoints(), rows: linear velocity of point p_W, then angular velocity, both in
/// world) of a point fixed on `body`, after forwardKinematics. Columns of joints that do not move the body
/// are zero. `J` must be preallocated 6 x numJoints().
void pointJacobian(const RobotModel& model, const KinematicsData& data, int body, const Eigen::Vector3d& p_W,
                   Eigen::Ref<Eigen::MatrixXd> J);

/// Gradient accumulator for reverse-mode differentiation through a serial chain. A scalar's gradient with
/// respect to points, directions and orientations carried by bodies is accumulated as a world-frame "virtual
/// wrench" per body (force = dL/dp, torque about the world origin); one backward pass turns it into dL/dq.
/// This is exact for revolute and prismatic joints and costs O(bodies) per scalar.
class BodyWrenches {
 public:
  explicit BodyWrenches(int num_bodies) : force_(3, num_bodies), torque_(3, num_bodies) { setZero(); }
  void setZero() {
    force_.setZero();
    torque_.setZero();
  }
  /// dL/dp_W = g for a point p_W fixed on `body`.
  void addPointGradient(int body, const Eigen::Vector3d& p_W, const Eigen::Vector3d& g) {
    force_.col(body) += g;
    torque_.col(body) += p_W.cross(g);
  }
  /// dL/dv_W = g for a free vector v_W (a direction) fixed on `body`.
  void addDirectionGradient(int body, const Eigen::Vector3d& v_W, const Eigen::Vector3d& g) {
    torque_.col(body) += v_W.cross(g);
  }
  /// dL/dphi = g for an infinitesimal world-frame rotation phi of `body` (e.g. orientation errors).
  void addRotationGradient(int body, const Eigen::Vector3d& g) { torque_.col(body) += g; }
  /// out += scale * (contributions of another accumulator).
  void addScaled(const BodyWrenches& other, double scale) {
    force_ += scale * other.force_;
    torque_ += scale * other.torque_;
  }
  /// dL/dq for all joints, added into grad_q (size model.numJoints()).
  void backpropagate(const RobotModel& model, const KinematicsData& data,
                     Eigen::Ref<Eigen::VectorXd> grad_q) const;

 private:
  Eigen::Matrix3Xd force_;
  Eigen::Matrix3Xd torque_;
};

}  // namespace vpsc

namespace vpsc {

/// Buffers for manipulability(); one per thread.
struct ManipulabilityWorkspace {
  explicit ManipulabilityWorkspace(int num_joints) : J(6, num_joints), dJ(6, num_joints), X(6, num_joints) {}
  Eigen::Matrix<double, 6, Eigen::Dynamic> J, dJ, X;
};

/// Yoshikawa manipulability sqrt(det(J J^T)) of the point p_W fixed on `body` (6-row geometric Jacobian),
/// after forwardKinematics. If grad_q has size numJoints() it receives the exact gradient
/// (d m / d q_k = m * <(J J^T)^-1 J, dJ/dq_k>_F with the closed-form Jacobian derivative). Allocation-free.
double manipulability(const RobotModel& model, const KinematicsData& data, int body,
                      const Eigen::Vector3d& p_W, ManipulabilityWorkspace& ws,
                      Eigen::Ref<Eigen::VectorXd> grad_q);

}  // namespace vpsc
