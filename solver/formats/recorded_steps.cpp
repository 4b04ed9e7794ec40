#include "recorded_steps.hpp"

namespace vpsc::bag {

std::vector<RecordedStep> readComponentSteps(const BagFile& bag, const std::string& topic,
                                             const std::string& component) {
  const McapFile& f = bag.file();
  const Channel* channel = f.channelOf(topic);
  if (!channel) throw McapError(f.path + ": no '" + topic + "' topic");
  std::vector<RecordedStep> steps;
  for (size_t i = 0; i < f.messages.size(); ++i) {
    if (f.messages[i].channel_id != channel->id) continue;
    const std::vector<idl::Field> fields = bag.decode(i);
    // The recording's own schema names the fields (decoded by name, not by the compiled-in type).
    auto field = [&](const std::string& path) -> const std::string& {
      const idl::Field* found = idl::findField(fields, path);
      if (!found) {
        throw McapError(f.path + ": message " + std::to_string(i) + " on " + topic + " has no field '" +
                        path + "': its schema is not a vpsc_msgs::ComponentStep");
      }
      return found->text;
    };
    // Recorded before the IDL's `component` members were renamed (IDL 4 keyword), a step names its
    // component in `component`; the bytes are the same.
    const bool old_schema = !idl::findField(fields, "component_name") && idl::findField(fields, "component");
    if (field(old_schema ? "component" : "component_name") != component) continue;
    auto stamp = [&](const std::string& prefix) {
      return RecordedStamp{static_cast<int32_t>(std::stol(field(prefix + "sec"))),
                           static_cast<uint32_t>(std::stoul(field(prefix + "nanosec")))};
    };
    RecordedStep s;
    s.message = i;
    s.component = component;
    s.index = std::stoull(field("index"));
    s.stamp = stamp("header.stamp.");
    s.dt_s = std::stod(field("dt_s"));  // written with 17 significant digits: the recorded double exactly
    s.events = static_cast<uint32_t>(std::stoul(field("events")));
    s.evaluation_limit = static_cast<uint32_t>(std::stoul(field("evaluation_limit")));
    for (int k = 0;; ++k) {
      const std::string p = "inputs[" + std::to_string(k) + "].";
      const idl::Field* input_topic = idl::findField(fields, p + "topic");
      if (!input_topic) break;
      s.inputs.push_back({input_topic->text, field(p + "key"), stamp(p + "stamp.")});
    }
    steps.push_back(std::move(s));
  }
  return steps;
}

std::map<SampleId, size_t> indexSamples(const BagFile& bag, const std::set<std::string>& topics) {
  const McapFile& f = bag.file();
  std::map<SampleId, size_t> samples;
  for (size_t i = 0; i < f.messages.size(); ++i) {
    const Channel& c = f.channels.at(f.messages[i].channel_id);
    if (!topics.count(c.topic)) continue;
    const auto fields = bag.decode(i);
    samples[{c.topic, bag.keyOf(i, fields), BagFile::stampOf(fields)}] = i;
  }
  return samples;
}

}  // namespace vpsc::bag
