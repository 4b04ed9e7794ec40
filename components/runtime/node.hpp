// What every vpsc component shares around its DDS-free core: the command line (--params FILE, --pair,
// --scene,
// --help), strict params files, the log line format, the component-status heartbeat, message conversions and
// a main() wrapper that turns errors into exit codes (2: bad params or flags, 1: runtime/DDS failure).
#pragma once

#include <Eigen/Geometry>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

#include "dds.hpp"
#include "program.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc::node {

// ---- log lines: "<UTC time> <component> <LEVEL> <message>" on stderr (program.hpp) ----
using program::Level;
using program::log;
using program::info;
using program::warn;
inline void setComponentName(const std::string& name) {
  program::setName(name);
}
inline const std::string& componentName() {
  return program::name();
}

// ---- command line ----
struct CommonOptions {
  std::string params_file;  ///< --params FILE (required unless the component has a default)
  std::string pair_file;    ///< --pair FILE: overrides the params file's `pair`
  std::string scene_file;   ///< --scene FILE: overrides the params file's `scene`
};

/// Which of --pair / --scene a component takes (the others are unknown options for it).
enum Uses : unsigned { kUsesNone = 0u, kUsesPair = 1u, kUsesScene = 2u, kUsesPairAndScene = 3u };

/// A component's whole command line: `own` (its name, description and its own options) followed by
/// --params FILE (required) and, as `uses` says, --pair FILE / --scene FILE, stored into *common. Parse it
/// with cli::parse and give cli::help of it to runMain.
cli::Command commandLine(cli::Command own, unsigned uses, CommonOptions* common);

/// Parses commandLine(own, uses, ...); --help prints its generated help and exits 0; a bad flag throws
/// cli::UsageError.
CommonOptions parseCommonOptions(int argc, char** argv, const cli::Command& own, unsigned uses);

/// The params file of a component: a strict YAML map; `pair` and `scene` paths resolved relative to it and
/// overridable from the command line.
class ParamsFile {
 public:
  explicit ParamsFile(const CommonOptions& options);
  const YamlMap& map() const { return map_; }
  /// The robot-pair file: --pair, else the file's `pair` (relative to the params file).
  std::string pairFile() const;
  std::string sceneFile() const;
  /// A path key of the params file, resolved relative to it.
  std::string path(const std::string& key) const;

 private:
  CommonOptions options_;
  YamlMap map_;
};

/// program::runMain, with the DDS side of the shutdown handler (the waitsets' guard condition) installed
/// before body().
int runMain(const std::string& component, const std::string& usage, const std::function<int()>& body);

// ---- time ----
vpsc_msgs_Time nowStamp();  ///< wall clock (dds_time)
inline double toSeconds(const vpsc_msgs_Time& t) {
  return t.sec + 1e-9 * t.nanosec;
}
inline dds_time_t toNanoseconds(const vpsc_msgs_Time& t) {
  return DDS_SECS(t.sec) + t.nanosec;
}
/// A stamp from outside is usable only with nanosec below 1e9 (DDS's Time_t rule); others must be refused,
/// not normalised -- a sender that writes them has a bug.
inline bool validStamp(const vpsc_msgs_Time& t) {
  return t.nanosec < 1000000000u;
}
inline vpsc_msgs_Time fromNanoseconds(long long ns) {
  return {static_cast<int32_t>(ns / DDS_NSECS_IN_SEC), static_cast<uint32_t>(ns % DDS_NSECS_IN_SEC)};
}
void fillHeader(vpsc_msgs_MsgHeader& header, const char* frame_id, const vpsc_msgs_Time& stamp);
using SteadyClock = std::chrono::steady_clock;
inline double secondsSince(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}
/// "Never happened": a day before now. (time_point::min() would overflow in now - t and look recent.)
inline SteadyClock::time_point longAgo() {
  return SteadyClock::now() - std::chrono::hours(24);
}

// ---- conversions ----
inline vpsc_msgs_Vector3 toMsg(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
inline Eigen::Vector3d fromMsg(const vpsc_msgs_Vector3& v) {
  return {v.x, v.y, v.z};
}
vpsc_msgs_Pose3d toMsg(const Eigen::Vector3d& p, const Eigen::Quaterniond& q);
inline Eigen::Vector3d positionOf(const vpsc_msgs_Pose3d& p) {
  return fromMsg(p.position);
}
/// The pose's quaternion (as sent: not normalised).
inline Eigen::Quaterniond orientationOf(const vpsc_msgs_Pose3d& p) {
  return Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
}
/// Copies a C string into a fixed char array, truncating.
template <size_t N>
void copyString(char (&dst)[N], const std::string& src) {
  const size_t n = std::min(src.size(), N - 1);
  src.copy(dst, n);
  dst[n] = '\0';
}

// ---- component status heartbeat ----
class StatusReporter {
 public:
  explicit StatusReporter(const dds::Participant& participant);
  /// Sets the level and message; logs and publishes at once when either changed.
  void set(vpsc_msgs_StatusLevel level, const std::string& message);
  /// Like set(), but a changed message alone (running counts) is only carried by the next heartbeat; a
  /// changed level is logged and published at once.
  void update(vpsc_msgs_StatusLevel level, const std::string& message);
  void countCycle() { ++cycles_; }
  /// Publishes the heartbeat when its 1 s period is due. Call from the component's loop.
  void tick();
  unsigned long long cycles() const { return cycles_; }

 private:
  void publish();
  dds::Writer<vpsc_msgs_ComponentStatus> writer_;
  vpsc_msgs_StatusLevel level_ = vpsc_msgs_STATUS_OK;
  std::string message_ = "starting";
  unsigned long long cycles_ = 0, cycles_at_last_ = 0;
  SteadyClock::time_point last_ = SteadyClock::now();
  double rate_hz_ = 0.0;
  std::string host_;
};

}  // namespace vpsc::node
