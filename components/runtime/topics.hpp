// Every topic of the vpsc graph in one place: its name, type and QoS profile. Readers and writers are made
// from these specs only (components/runtime/dds.hpp), so both ends of a topic always share one QoS -- a
// best-effort writer never meets a reliable reader. The table in docs/topics.md lists the same.
#pragma once

#include <dds/dds.h>

#include "vpsc_msgs.h"

namespace vpsc::dds {

enum class QosProfile {
  /// Streams at the control rate (goals, joint states and commands): BEST_EFFORT, KEEP_LAST 1 (per
  /// instance), VOLATILE. A late sample is worse than none; receivers time out on their own clock.
  kControlStream,
  /// State that changes rarely and that late joiners need (mode, component status): RELIABLE,
  /// TRANSIENT_LOCAL, KEEP_LAST 1 (per instance) on both sides.
  kLatched,
  /// Per-cycle records that must not be lost but must never block the sender (vpsc/steps, vpsc/lockstep):
  /// RELIABLE, KEEP_LAST 256 (per instance), VOLATILE. A reader more than 256 cycles behind loses the oldest.
  kStepLog,
};

struct TopicSpec {
  const char* name;
  const dds_topic_descriptor_t* descriptor;
  QosProfile qos;
};

namespace topics {
inline const TopicSpec kOperatorInput{"vpsc/operator_input", &vpsc_msgs_OperatorInput_desc,
                                      QosProfile::kControlStream};
inline const TopicSpec kEeGoal{"vpsc/ee_goal", &vpsc_msgs_EndEffectorGoal_desc, QosProfile::kControlStream};
inline const TopicSpec kCameraNudge{"vpsc/camera_nudge", &vpsc_msgs_CameraNudge_desc,
                                    QosProfile::kControlStream};
inline const TopicSpec kExploration{"vpsc/exploration", &vpsc_msgs_ExplorationCommand_desc,
                                    QosProfile::kControlStream};
inline const TopicSpec kVisibility{"vpsc/visibility", &vpsc_msgs_Visibility_desc, QosProfile::kControlStream};
inline const TopicSpec kViewpointGoal{"vpsc/viewpoint_goal", &vpsc_msgs_ViewpointGoal_desc,
                                      QosProfile::kControlStream};
inline const TopicSpec kMode{"vpsc/mode", &vpsc_msgs_ModeState_desc, QosProfile::kLatched};
inline const TopicSpec kJointStates{"vpsc/joint_states", &vpsc_msgs_JointState_desc,
                                    QosProfile::kControlStream};
inline const TopicSpec kJointCommands{"vpsc/joint_commands", &vpsc_msgs_JointCommand_desc,
                                      QosProfile::kControlStream};
inline const TopicSpec kCameraPose{"vpsc/camera_pose", &vpsc_msgs_CameraPose_desc,
                                   QosProfile::kControlStream};
inline const TopicSpec kSolverStatus{"vpsc/solver_status", &vpsc_msgs_SolverStatus_desc,
                                     QosProfile::kControlStream};
inline const TopicSpec kComponentStatus{"vpsc/component_status", &vpsc_msgs_ComponentStatus_desc,
                                        QosProfile::kLatched};
/// What the solver and the arbiter used each cycle (published in normal operation; recorded for replay).
inline const TopicSpec kSteps{"vpsc/steps", &vpsc_msgs_ComponentStep_desc, QosProfile::kStepLog};
/// The cycles a component started with --lockstep must run (sent by vpsc-bag play --lockstep).
inline const TopicSpec kLockstep{"vpsc/lockstep", &vpsc_msgs_ComponentStep_desc, QosProfile::kStepLog};
/// Camera images (raw, uncompressed: the marker detector needs every pixel, and on the solver host there is
/// no network hop to save).
inline const TopicSpec kCameraImage{"vpsc/camera/image", &vpsc_msgs_Image_desc, QosProfile::kControlStream};
/// The marker backend's detection per image (corners, size, pose), beside its verdict on vpsc/visibility.
inline const TopicSpec kMarkerDetection{"vpsc/marker_detection", &vpsc_msgs_MarkerDetection_desc,
                                        QosProfile::kControlStream};
/// What vpsc-safety-gate lets through to the arm drivers / vpsc-robot-sim (same type as the solver's).
inline const TopicSpec kSafeJointCommands{"vpsc/safe_joint_commands", &vpsc_msgs_JointCommand_desc,
                                          QosProfile::kControlStream};
inline const TopicSpec kSafetyStatus{"vpsc/safety_status", &vpsc_msgs_SafetyStatus_desc,
                                     QosProfile::kLatched};
/// Reliable so that a reset is not lost, volatile so that a restarted gate never sees an old one.
inline const TopicSpec kSafetyReset{"vpsc/safety_reset", &vpsc_msgs_SafetyReset_desc, QosProfile::kStepLog};
/// Every topic of the graph.
inline const TopicSpec* const kAll[] = {&kOperatorInput,
                                        &kEeGoal,
                                        &kCameraNudge,
                                        &kExploration,
                                        &kVisibility,
                                        &kViewpointGoal,
                                        &kMode,
                                        &kJointStates,
                                        &kJointCommands,
                                        &kCameraPose,
                                        &kSolverStatus,
                                        &kComponentStatus,
                                        &kSteps,
                                        &kLockstep,
                                        &kCameraImage,
                                        &kMarkerDetection,
                                        &kSafeJointCommands,
                                        &kSafetyStatus,
                                        &kSafetyReset};
}  // namespace topics

}  // namespace vpsc::dds
