// vpsc-arbiter's DDS side: readers and writers, the step log, the status text and the message conversions
// around ArbiterCycle (vpsc/arbiter_cycle.hpp), which decides everything.
#pragma once

#include <string>
#include <vector>

#include "arms.hpp"
#include "dds.hpp"
#include "node.hpp"
#include "steps.hpp"
#include "vpsc/arbiter_cycle.hpp"

namespace vpsc::node {

class ArbiterNode {
 public:
  /// `pair` and `scene` must outlive the node. lockstep: run exactly the updates vpsc-bag play --lockstep
  /// sends, with the recorded decisions (the search then runs synchronously).
  ArbiterNode(const ArbiterNodeParams& params, const RobotPair& pair, const Scene& scene,
              const ViewpointParams& viewpoint, bool lockstep);
  /// Runs until shutdown.
  void run();

 private:
  void takeInputs();
  /// Normal operation: the decisions' freshness as StepLog's record of the inputs used.
  void recordInputsUsed(const ArbiterDecisions& d);
  void publishGoal(const ArbiterStep& step, const vpsc_msgs_Time& stamp);
  void publishMode(const ArbiterOutput& out, const vpsc_msgs_Time& stamp);
  void reportStatus(const ArbiterStep& step);
  void log(const ArbiterStep& step);

  const ArbiterNodeParams params_;
  const bool lockstep_;
  const std::string manipulator_key_, camera_key_;
  ArbiterCycle cycle_;
  dds::Participant participant_;
  StatusReporter status_;
  dds::Reader<vpsc_msgs_JointState> joint_states_;
  dds::Reader<vpsc_msgs_Visibility> visibility_;
  dds::Reader<vpsc_msgs_CameraNudge> nudges_;
  dds::Reader<vpsc_msgs_ExplorationCommand> exploration_;
  dds::Writer<vpsc_msgs_ViewpointGoal> goals_;
  dds::Writer<vpsc_msgs_ModeState> mode_;
  StepLog steps_;
  dds::WaitSet waitset_;  ///< normally nothing attached: the loop runs on its timer
  JointStateCache measured_;
  std::string error_;
  // The goal message's sequences point into these.
  std::vector<vpsc_msgs_ObjectiveWeight> weight_msgs_;
  double posture_goal_[vpsc_msgs_MAX_CAMERA_POSTURE_JOINTS];
};

/// A ComponentStep's decisions (the recording's, in lockstep) as ArbiterCycle's.
ArbiterDecisions recordedDecisions(const StepLog& steps, const std::string& manipulator_key,
                                   const std::string& camera_key);

}  // namespace vpsc::node
