#include "known_types.hpp"

#include "vpsc_msgs.h"

namespace vpsc::msgs {
extern const char* const kIdlText;  // idl/CMakeLists.txt generates it from idl/vpsc_msgs.idl
}

namespace vpsc::bag {

const dds_topic_descriptor_t* compiledDescriptor(const std::string& type_name) {
  static const dds_topic_descriptor_t* const kDescriptors[] = {
      &vpsc_msgs_OperatorInput_desc,      &vpsc_msgs_EndEffectorGoal_desc, &vpsc_msgs_CameraNudge_desc,
      &vpsc_msgs_ExplorationCommand_desc, &vpsc_msgs_Visibility_desc,      &vpsc_msgs_ViewpointGoal_desc,
      &vpsc_msgs_ModeState_desc,          &vpsc_msgs_JointState_desc,      &vpsc_msgs_JointCommand_desc,
      &vpsc_msgs_CameraPose_desc,         &vpsc_msgs_SolverStatus_desc,    &vpsc_msgs_ComponentStatus_desc,
      &vpsc_msgs_ComponentStep_desc,      &vpsc_msgs_Image_desc,           &vpsc_msgs_MarkerDetection_desc,
      &vpsc_msgs_SafetyStatus_desc,       &vpsc_msgs_SafetyReset_desc,
  };
  for (const dds_topic_descriptor_t* d : kDescriptors) {
    if (type_name == d->m_typename) return d;
  }
  return nullptr;
}

const std::string& projectIdlText() {
  static const std::string text(vpsc::msgs::kIdlText);
  return text;
}

const idl::Definitions& projectDefinitions() {
  static const idl::Definitions defs = idl::Definitions::parse(projectIdlText(), "idl/vpsc_msgs.idl");
  return defs;
}

}  // namespace vpsc::bag
