// vpsc-solver's DDS side around SolverCycle (vpsc/solver_cycle.hpp): the readers and writers, the step log
// (live: records the cycle's decisions; lockstep: gives back the recorded ones), the status heartbeat, and
// the conversions between the messages and the cycle's core types.
#pragma once

#include <string>

#include "arms.hpp"
#include "node.hpp"
#include "steps.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/solver_cycle.hpp"

namespace vpsc::solver_node {

/// The arbiter's goal message -> the solver's goal and weight overrides. False (with *error, and *goal and
/// *weights untouched) if it does not fit this pair: a camera posture goal of another length than the
/// camera arm's joints, a weight negative or not finite.
bool viewpointGoalFromMsg(const vpsc_msgs_ViewpointGoal& m, int camera_dof, ViewpointGoal* goal,
                          WeightOverrides* weights, std::string* error);

/// The solver state a SolveStatus is published as.
vpsc_msgs_SolverState stateOf(SolveStatus status);

inline Stamp fromMsg(const vpsc_msgs_Time& t) {
  return {t.sec, t.nanosec};
}
inline vpsc_msgs_Time toMsg(const Stamp& s) {
  return {s.sec, s.nanosec};
}

/// The decisions a recorded step (lockstep) gives: the listed inputs were fresh, its re-sync, evaluation
/// limit, stamp and cycle time.
SolverDecisions recordedDecisions(const node::StepLog& steps);

class SolverNode {
 public:
  /// `pair` and `scene` must outlive the node. lockstep: run the cycles vpsc-bag play --lockstep sends.
  SolverNode(const RobotPair& pair, const Scene& scene, SolverParams solver_params,
             const SolverNodeParams& params, bool lockstep);
  /// Runs until shutdown (or the end of a lockstep replay's steps). Returns the exit code.
  int run();

 private:
  void takeInputs();
  void publish(const SolverDecisions& decisions, const SolverCycleOutput& out);

  const RobotPair& pair_;
  const Scene& scene_;
  bool lockstep_;
  SolverCycle cycle_;
  int nm_, nc_;
  dds::Participant participant_;
  node::StatusReporter status_;
  dds::Reader<vpsc_msgs_JointState> joint_states_;
  dds::Reader<vpsc_msgs_EndEffectorGoal> ee_goals_;
  dds::Reader<vpsc_msgs_ViewpointGoal> view_goals_;
  dds::Reader<vpsc_msgs_SafetyStatus> safety_status_;
  dds::Writer<vpsc_msgs_JointCommand> commands_;
  dds::Writer<vpsc_msgs_CameraPose> camera_pose_;
  dds::Writer<vpsc_msgs_SolverStatus> solver_status_;
  node::StepLog steps_;
  dds::WaitSet waitset_;
  node::JointMessageBuilder builders_[2];
  std::vector<vpsc_msgs_ObjectiveValue> objective_values_;
  std::string input_error_;  // the last input refused since the last solve, for the status heartbeat
  Eigen::VectorXd q_;        // one arm's joints, as received
  ViewpointGoal view_goal_;
  WeightOverrides weights_;
};

}  // namespace vpsc::solver_node
