// The project's own topic types, compiled in: the recorder's fallback when a writer publishes no type
// information, and the IDL text stored as their MCAP schema.
#pragma once

#include <dds/dds.h>

#include <string>

#include "omgidl.hpp"

namespace vpsc::bag {

/// The compiled-in descriptor of a vpsc_msgs type ("vpsc_msgs::JointState"), or nullptr.
const dds_topic_descriptor_t* compiledDescriptor(const std::string& type_name);
/// idl/vpsc_msgs.idl as compiled in.
const std::string& projectIdlText();
/// Its parsed definitions.
const idl::Definitions& projectDefinitions();

}  // namespace vpsc::bag
