#include "node.hpp"

#include <algorithm>
#include <iostream>
#include <sstream>

#include "platform.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"

namespace vpsc::node {

cli::Command commandLine(cli::Command own, unsigned uses, CommonOptions* common) {
  own.options.push_back(
      cli::path("--params", "FILE", &common->params_file, "the component's params file").required());
  if (uses & kUsesPair) {
    own.options.push_back(cli::path("--pair", "FILE", &common->pair_file,
                                    "the robot-pair file (instead of the params file's pair)"));
  }
  if (uses & kUsesScene) {
    own.options.push_back(cli::path("--scene", "FILE", &common->scene_file,
                                    "the scene file (instead of the params file's scene)"));
  }
  return own;
}

CommonOptions parseCommonOptions(int argc, char** argv, const cli::Command& own, unsigned uses) {
  CommonOptions o;
  if (!cli::parse(commandLine(own, uses, &o), argc, argv)) std::exit(0);
  return o;
}

ParamsFile::ParamsFile(const CommonOptions& options)
    : options_(options), map_(YamlMap::loadFile(options.params_file)) {}

std::string ParamsFile::path(const std::string& key) const {
  return resolveRelativeTo(map_.file(), map_.string(key));
}

std::string ParamsFile::pairFile() const {
  return options_.pair_file.empty() ? path("pair") : options_.pair_file;
}

std::string ParamsFile::sceneFile() const {
  return options_.scene_file.empty() ? path("scene") : options_.scene_file;
}

int runMain(const std::string& component, const std::string& usage, const std::function<int()>& body) {
  return program::runMain(component, usage, [&] {
    dds::installShutdownHandler();
    return body();
  });
}

vpsc_msgs_Time nowStamp() {
  const dds_time_t t = dds_time();
  return {static_cast<int32_t>(t / DDS_NSECS_IN_SEC), static_cast<uint32_t>(t % DDS_NSECS_IN_SEC)};
}

void fillHeader(vpsc_msgs_MsgHeader& header, const char* frame_id, const vpsc_msgs_Time& stamp) {
  header.stamp = stamp;
  copyString(header.frame_id, frame_id);
}

vpsc_msgs_Pose3d toMsg(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  vpsc_msgs_Pose3d m;
  m.position = toMsg(p);
  m.orientation = {q.x(), q.y(), q.z(), q.w()};
  return m;
}

StatusReporter::StatusReporter(const dds::Participant& participant)
    : writer_(participant, dds::topics::kComponentStatus) {
  host_ = platform::hostName();
  publish();
}

void StatusReporter::set(vpsc_msgs_StatusLevel level, const std::string& message) {
  if (level == level_ && message == message_) return;
  level_ = level;
  message_ = message;
  log(level == vpsc_msgs_STATUS_OK     ? Level::kInfo
      : level == vpsc_msgs_STATUS_WARN ? Level::kWarn
                                       : Level::kError,
      message);
  publish();
}

void StatusReporter::update(vpsc_msgs_StatusLevel level, const std::string& message) {
  if (level != level_) {
    set(level, message);
  } else {
    message_ = message;
  }
}

void StatusReporter::tick() {
  const double elapsed = secondsSince(last_);
  if (elapsed < 1.0) return;
  rate_hz_ = double(cycles_ - cycles_at_last_) / elapsed;
  cycles_at_last_ = cycles_;
  last_ = SteadyClock::now();
  publish();
}

void StatusReporter::publish() {
  vpsc_msgs_ComponentStatus s{};
  copyString(s.component_name, componentName());
  fillHeader(s.header, "", nowStamp());
  s.level = level_;
  copyString(s.message, message_);
  s.cycles = cycles_;
  s.rate_hz = rate_hz_;
  s.pid = static_cast<int32_t>(platform::processId());
  copyString(s.host, host_);
  writer_.write(s);
}

}  // namespace vpsc::node
