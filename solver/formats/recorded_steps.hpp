// The recorded cycles of a component (vpsc_msgs::ComponentStep on vpsc/steps) and the input samples they
// list, read from a recording: what the lockstep player sends and what an in-process replay feeds a cycle
// class. DDS-free.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "bag_file.hpp"

namespace vpsc::bag {

/// A recorded stamp (vpsc_msgs::Time) as its two fields, exactly as recorded.
struct RecordedStamp {
  int32_t sec = 0;
  uint32_t nanosec = 0;
  /// sec * 1e9 + nanosec: the form BagFile::stampOf gives, for matching a sample by stamp.
  int64_t ns() const { return static_cast<int64_t>(sec) * 1000000000LL + nanosec; }
};

/// One vpsc_msgs::ComponentStep.
struct RecordedStep {
  struct Input {
    std::string topic;    ///< e.g. "vpsc/ee_goal"
    std::string key;      ///< the sample's instance key; "" for unkeyed topics
    RecordedStamp stamp;  ///< the sample's header.stamp
  };
  size_t message = 0;  ///< index into the file's messages
  std::string component;
  uint64_t index = 0;   ///< the cycle
  RecordedStamp stamp;  ///< header.stamp: the stamp of the cycle's outputs
  double dt_s = 0.0;    ///< the cycle time the component measured, s
  uint32_t events = 0;  ///< STEP_* bits
  uint32_t evaluation_limit = 0;
  std::vector<Input> inputs;
};

/// Every step of `component` on `topic` in log order. Reads the schema the recording carries: recordings
/// made before the IDL renamed the step's `component` member to `component_name` (IDL 4 made `component` a
/// keyword) name it `component`. Throws McapError when `topic` is not in the file or a message on it is not
/// a ComponentStep (a field missing, named).
std::vector<RecordedStep> readComponentSteps(const BagFile& bag, const std::string& topic,
                                             const std::string& component);

/// (topic, key, header.stamp in ns) of a sample.
using SampleId = std::tuple<std::string, std::string, int64_t>;
/// The messages of `topics` by SampleId (index into the file's messages; of equal ids, the last).
std::map<SampleId, size_t> indexSamples(const BagFile& bag, const std::set<std::string>& topics);

}  // namespace vpsc::bag
