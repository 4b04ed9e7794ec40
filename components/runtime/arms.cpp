#include "arms.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "vpsc/errors.hpp"

namespace vpsc::node {

const char* armKey(int arm) {
  return arm == kManipulator ? "manipulator" : "camera_arm";
}

int armFromKey(const char* key) {
  if (std::strcmp(key, "manipulator") == 0) return kManipulator;
  if (std::strcmp(key, "camera_arm") == 0) return kCameraArm;
  return -1;
}

namespace {
const RobotModel& modelOf(const RobotPair& pair, int arm) {
  return arm == kManipulator ? pair.manipulator.model : pair.camera_arm.model;
}
}  // namespace

JointMessageBuilder::JointMessageBuilder(const RobotPair& pair, int arm) : arm_(arm) {
  const RobotModel& model = modelOf(pair, arm);
  n_ = model.numJoints();
  if (n_ > static_cast<int>(vpsc_msgs_MAX_JOINTS)) {
    throw ConfigError(model.sourcePath() + ": more than " + std::to_string(vpsc_msgs_MAX_JOINTS) +
                      " joints do not fit the JointState message");
  }
  for (int i = 0; i < n_; ++i) copyString(names_[i], model.joints()[i].name);
  for (auto* names : {&state_.name, &command_.name}) {
    names->_buffer = names_;
    names->_length = names->_maximum = static_cast<uint32_t>(n_);
    names->_release = false;
  }
  for (auto* seq : {&state_.position, &command_.position}) seq->_buffer = position_;
  for (auto* seq : {&state_.velocity, &command_.velocity}) seq->_buffer = velocity_;
  copyString(state_.arm, armKey(arm));
  copyString(command_.arm, armKey(arm));
}

void JointMessageBuilder::fillSequences(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  for (int i = 0; i < n_; ++i) {
    position_[i] = q[i];
    velocity_[i] = v.size() == n_ ? v[i] : 0.0;
  }
  for (auto* seq : {&state_.position, &command_.position, &state_.velocity, &command_.velocity}) {
    seq->_length = seq->_maximum = static_cast<uint32_t>(n_);
    seq->_release = false;
  }
}

const vpsc_msgs_JointState& JointMessageBuilder::state(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                       const vpsc_msgs_Time& stamp) {
  fillSequences(q, v);
  fillHeader(state_.header, "", stamp);
  state_.effort = {0, 0, nullptr, false};
  return state_;
}

const vpsc_msgs_JointCommand& JointMessageBuilder::command(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                           const vpsc_msgs_Time& stamp,
                                                           const vpsc_msgs_Time& source_stamp,
                                                           unsigned long long cycle) {
  fillSequences(q, v);
  fillHeader(command_.header, "", stamp);
  command_.source_stamp = source_stamp;
  command_.cycle = cycle;
  return command_;
}

bool readJoints(const RobotPair& pair, int arm, const dds_sequence_string63& names,
                const dds_sequence_double& positions, Eigen::VectorXd* q, std::string* error) {
  const RobotModel& model = modelOf(pair, arm);
  const int n = model.numJoints();
  if (static_cast<int>(positions._length) != n || static_cast<int>(names._length) != n) {
    *error = std::string(armKey(arm)) + ": expected " + std::to_string(n) + " joints (" + model.name() +
             "), got " + std::to_string(names._length) + " names and " + std::to_string(positions._length) +
             " positions";
    return false;
  }
  q->resize(n);
  for (int i = 0; i < n; ++i) {
    if (model.joints()[i].name != names._buffer[i]) {
      *error = std::string(armKey(arm)) + ": joint " + std::to_string(i) + " is '" + names._buffer[i] +
               "', expected '" + model.joints()[i].name + "'";
      return false;
    }
    if (!std::isfinite(positions._buffer[i])) {
      *error = std::string(armKey(arm)) + ": joint '" + model.joints()[i].name +
               "' position is not finite (" + formatJointPosition(positions._buffer[i]) + ")";
      return false;
    }
    (*q)[i] = positions._buffer[i];
  }
  return true;
}

JointStateCache::JointStateCache(const RobotPair& pair) : pair_(pair), theta_(pair.startConfiguration()) {}

bool JointStateCache::add(const vpsc_msgs_JointState& msg, std::string* error) {
  const int arm = armFromKey(msg.arm);
  if (arm < 0) {
    *error =
        std::string("joint state for unknown arm '") + msg.arm + "' (expected manipulator or camera_arm)";
    return false;
  }
  if (!readJoints(pair_, arm, msg.name, msg.position, &q_, error)) return false;
  const int offset = arm == kManipulator ? 0 : pair_.manipulatorDof();
  theta_.segment(offset, q_.size()) = q_;
  received_[arm] = true;
  when_[arm] = SteadyClock::now();
  stamp_ = msg.header.stamp;
  return true;
}

double JointStateCache::ageSeconds() const {
  if (!complete()) return std::numeric_limits<double>::infinity();
  return std::max(secondsSince(when_[0]), secondsSince(when_[1]));
}

}  // namespace vpsc::node
