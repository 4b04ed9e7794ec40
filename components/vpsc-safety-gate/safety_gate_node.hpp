// vpsc-safety-gate's DDS side: the readers and writers around safety::SafetyGateCycle, the log lines and the
// status text. Every decision is the cycle's (solver/safety/safety_gate_cycle.hpp); this only turns
// messages into its inputs, its outputs into messages, and gives it the gate's clock.
#pragma once

#include <string>

#include "arms.hpp"
#include "node.hpp"
#include "safety_gate_cycle.hpp"

namespace vpsc {

class SafetyGateNode {
 public:
  /// Keeps references to pair and scene (they must outlive it). Joins the DDS domain.
  SafetyGateNode(const RobotPair& pair, const Scene& scene, const safety::SafetyGateNodeParams& params);
  /// Guards the arms until shutdown is requested; returns 0.
  int run();

 private:
  /// Seconds on the steady clock since the node started (the gate's time).
  double gateClock() const;
  void takeJointStates();
  void takeResets();
  void takeCommands();
  void publishOutputs();
  void publishStatus(double now_s);
  void logNotices();

  const RobotPair& pair_;
  const Scene& scene_;
  safety::SafetyGateCycle cycle_;
  dds::Participant participant_;
  node::StatusReporter status_;
  dds::Reader<vpsc_msgs_JointCommand> commands_;
  dds::Reader<vpsc_msgs_JointState> joint_states_;
  dds::Reader<vpsc_msgs_SafetyReset> resets_;
  dds::Writer<vpsc_msgs_JointCommand> safe_commands_;
  dds::Writer<vpsc_msgs_SafetyStatus> safety_status_;
  dds::WaitSet waitset_;
  node::JointMessageBuilder builders_[2];
  node::SteadyClock::time_point start_;
  /// The wall clock at start_: what is sent is stamped with the gate time it was decided at, on it.
  dds_time_t start_wall_ns_;
  Eigen::VectorXd q_;  ///< read buffer
};

/// --send-reset: one reset request (repeated until answered), then the gate's answer on vpsc/safety_status.
/// Returns 0 once it reports unlatched, 1 if it refused or did not answer within timeout_s.
int sendSafetyReset(const std::string& requested_by, double timeout_s);

}  // namespace vpsc
