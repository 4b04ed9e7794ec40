// Joint-state and joint-command messages of the two arms (one keyed instance per arm): building them from a
// robot pair's joint order, and checking received ones against it (names, sizes, finite values).
#pragma once

#include <Eigen/Core>
#include <string>

#include "node.hpp"
#include "vpsc/dual_arm.hpp"
#include "vpsc/robot_pair.hpp"

namespace vpsc::node {

/// The key of each arm's instance: "manipulator" (kManipulator) and "camera_arm" (kCameraArm).
const char* armKey(int arm);
/// kManipulator / kCameraArm for a key, -1 for anything else.
int armFromKey(const char* key);

/// Fills joint messages for one arm of a pair; the buffers live here, so the messages are valid until the
/// next call.
class JointMessageBuilder {
 public:
  JointMessageBuilder(const RobotPair& pair, int arm);
  const vpsc_msgs_JointState& state(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                    const vpsc_msgs_Time& stamp);
  const vpsc_msgs_JointCommand& command(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                        const vpsc_msgs_Time& stamp, const vpsc_msgs_Time& source_stamp,
                                        unsigned long long cycle);

 private:
  void fillSequences(const Eigen::VectorXd& q, const Eigen::VectorXd& v);
  int arm_;
  int n_;
  char names_[vpsc_msgs_MAX_JOINTS][64];  // 64: string<63> and its terminating zero
  double position_[vpsc_msgs_MAX_JOINTS], velocity_[vpsc_msgs_MAX_JOINTS];
  vpsc_msgs_JointState state_{};
  vpsc_msgs_JointCommand command_{};
};

/// Checks a received message's joints against the pair's arm `arm` (names in URDF order, one position per
/// joint, all finite) and copies the positions into q (resized). On failure returns false with *error set.
bool readJoints(const RobotPair& pair, int arm, const dds_sequence_string63& names,
                const dds_sequence_double& positions, Eigen::VectorXd* q, std::string* error);

/// The latest joint state of each arm and when it arrived (receiver's steady clock).
class JointStateCache {
 public:
  explicit JointStateCache(const RobotPair& pair);
  /// Takes one message; returns false (with *error) for a malformed one, which is ignored.
  bool add(const vpsc_msgs_JointState& msg, std::string* error);
  /// Both arms received at least once.
  bool complete() const { return received_[0] && received_[1]; }
  /// Seconds since the older of the two arms' latest messages (inf before both arrived).
  double ageSeconds() const;
  /// [manipulator; camera arm], rad. Valid once complete().
  const Eigen::VectorXd& theta() const { return theta_; }
  vpsc_msgs_Time stamp() const { return stamp_; }

 private:
  const RobotPair& pair_;
  Eigen::VectorXd theta_;
  Eigen::VectorXd q_;
  bool received_[2] = {false, false};
  SteadyClock::time_point when_[2];
  vpsc_msgs_Time stamp_{};
};

}  // namespace vpsc::node
