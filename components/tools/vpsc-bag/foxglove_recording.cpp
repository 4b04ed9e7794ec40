#include "foxglove_recording.hpp"

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "foxglove_messages.hpp"
#include "vpsc/errors.hpp"

namespace vpsc::bag {

namespace {

std::string absolutePath(const std::string& path) {
  std::error_code ignored;
  const std::filesystem::path p = std::filesystem::absolute(path, ignored);
  return p.empty() ? path : p.lexically_normal().string();
}

// The deriving thread's own CPU time: what a derived message costs the recorder, whatever else the machine
// runs (wall time on a busy 2-core machine would say more about the machine than about the derivation).
double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::string decimal(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// A bad file's error says which of the two it is, as the command line names them.
RobotPair loadPair(const std::string& path) {
  try {
    return RobotPair::loadFile(path);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("the robot-pair file (--pair): ") + e.what());
  }
}
Scene loadScene(const std::string& path) {
  try {
    return Scene::loadFile(path);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("the scene file (--scene): ") + e.what());
  }
}

}  // namespace

FoxgloveSources sourcesFromMetadata(const Metadata& metadata, const std::string& file) {
  auto get = [&](const char* key) {
    auto it = metadata.entries.find(key);
    if (it == metadata.entries.end() || it->second.empty()) {
      throw McapError(file + ": Metadata record '" + metadata.name + "' has no '" + key +
                      "' (expected keys: pair, scene, pair_name, scene_name)");
    }
    return it->second;
  };
  return {get("pair"), get("scene"), get("pair_name"), get("scene_name")};
}

FoxgloveRecording::FoxgloveRecording(const std::string& pair_file, const std::string& scene_file,
                                     const idl::Definitions& graph_types)
    : pair_(loadPair(pair_file)), scene_(loadScene(scene_file)) {
  sources_ = {absolutePath(pair_file), absolutePath(scene_file), pair_.name, scene_.name};
  derived_ = std::make_unique<foxglove::DerivedChannels>(pair_, scene_, graph_types);
}

FoxgloveRecording::~FoxgloveRecording() = default;

bool FoxgloveRecording::isDerivedTopic(const std::string& topic) {
  for (const foxglove::DerivedChannel& c : foxglove::DerivedChannels::channels()) {
    if (c.topic == topic) return true;
  }
  return false;
}

std::vector<std::string> FoxgloveRecording::cameraTopics() {
  std::vector<std::string> topics;
  for (const foxglove::DerivedChannel& c : foxglove::DerivedChannels::channels()) {
    if (c.schema_name == std::string(foxglove::kCompressedImageSchema) ||
        c.schema_name == std::string(foxglove::kCameraCalibrationSchema))
      topics.push_back(c.topic);
  }
  return topics;
}

void FoxgloveRecording::omit(const std::vector<std::string>& topics) {
  omitted_.insert(omitted_.end(), topics.begin(), topics.end());
}

std::vector<std::string> FoxgloveRecording::topics() const {
  return foxglove::DerivedChannels::inputTopics();
}

void FoxgloveRecording::start(McapWriter& mcap, uint64_t time_ns) {
  std::map<std::string, uint16_t> schema_of;
  channel_ids_.clear();
  for (const foxglove::DerivedChannel& c : foxglove::DerivedChannels::channels()) {
    if (std::find(omitted_.begin(), omitted_.end(), c.topic) != omitted_.end()) {
      channel_ids_.push_back(0);
      continue;
    }
    auto it = schema_of.find(c.schema_name);
    const uint16_t schema =
        it != schema_of.end() ? it->second
                              : (schema_of[c.schema_name] =
                                     mcap.addSchema(c.schema_name, "omgidl", foxglove::foxgloveSchemaIdl()));
    std::map<std::string, std::string> metadata{{kDerivedChannelKey, "foxglove"}};
    if (c.latched) metadata["latched"] = "true";
    channel_ids_.push_back(mcap.addChannel(schema, c.topic, "cdr", metadata));
    written_[c.topic];
  }
  mcap.addMetadata({kFoxgloveMetadataName,
                    {{"pair", sources_.pair_file},
                     {"scene", sources_.scene_file},
                     {"pair_name", sources_.pair_name},
                     {"scene_name", sources_.scene_name}}});
  write(mcap, time_ns, derived_->initialMessages(time_ns));
}

void FoxgloveRecording::onSample(McapWriter& mcap, const std::string& topic, uint64_t receive_time_ns,
                                 const uint8_t* cdr, size_t size) {
  out_.clear();
  const double t0 = threadCpuSeconds();
  derived_->onGraphMessage(topic, receive_time_ns, cdr, size, &out_);
  const double cpu = threadCpuSeconds() - t0;
  InputCost& c = costs_[topic];
  ++c.messages;
  c.derived += out_.size();
  c.cpu_s += cpu;
  c.max_cpu_s = std::max(c.max_cpu_s, cpu);
  write(mcap, receive_time_ns, out_);
}

void FoxgloveRecording::write(McapWriter& mcap, uint64_t log_time_ns,
                              const std::vector<foxglove::DerivedMessage>& messages) {
  const auto& channels = foxglove::DerivedChannels::channels();
  for (const foxglove::DerivedMessage& m : messages) {
    if (m.channel >= channel_ids_.size()) {
      throw std::logic_error("DerivedChannels returned channel " + std::to_string(m.channel) + " of " +
                             std::to_string(channel_ids_.size()));
    }
    if (channel_ids_[m.channel] == 0) continue;  // omitted
    mcap.write(channel_ids_[m.channel], log_time_ns, m.timestamp_ns,
               reinterpret_cast<const uint8_t*>(m.cdr.data()), m.cdr.size());
    ++written_[channels[m.channel].topic];
  }
}

std::vector<std::string> FoxgloveRecording::report() const {
  std::vector<std::string> lines;
  uint64_t total = 0;
  std::string per_channel;
  for (const auto& [topic, n] : written_) {
    total += n;
    per_channel += (per_channel.empty() ? "" : ", ") + topic + " " + std::to_string(n);
  }
  lines.push_back("foxglove: " + std::to_string(total) + " derived messages (" + per_channel +
                  ") with pair '" + sources_.pair_name + "' (" + sources_.pair_file + "), scene '" +
                  sources_.scene_name + "' (" + sources_.scene_file + ")");
  for (const auto& [topic, c] : costs_) {
    lines.push_back("foxglove: cost of " + topic + ": " + std::to_string(c.messages) + " messages -> " +
                    std::to_string(c.derived) + " derived, " +
                    decimal(c.messages ? 1e6 * c.cpu_s / static_cast<double>(c.messages) : 0.0, 1) +
                    " us CPU per message (max " + decimal(1e6 * c.max_cpu_s, 1) + " us), " +
                    decimal(1e3 * c.cpu_s, 1) + " ms in all");
  }
  if (skippedMessages() > 0) {
    lines.push_back("foxglove: " + std::to_string(skippedMessages()) +
                    " graph messages skipped by the derivation; last: " + lastSkipReason());
  }
  return lines;
}

}  // namespace vpsc::bag
