// Every node's params file (params/nodes/*.yaml) loads into its node's params struct, and a bad value in it
// is refused naming the file, the key, the value and what is valid. A file under params/nodes/ that no test
// loads fails NodeParams.EveryNodeFileIsLoadedByATest, so a new node cannot ship an untested params file.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "camera_capture_params.hpp"
#include "camera_sim_params.hpp"
#include "console_params.hpp"
#include "foxglove_bridge_params.hpp"
#include "input_bridge_params.hpp"
#include "monitor_params.hpp"
#include "params_variant.hpp"
#include "robot_sim_params.hpp"
#include "test_support.hpp"
#include "topics.hpp"
#include "visibility_params.hpp"
#include "vpsc/yaml_util.hpp"

namespace vpsc {
namespace {

using test::expectError;
using test::paramsPath;

YamlMap nodeFile(const std::string& name) {
  return YamlMap::loadFile(paramsPath("nodes/" + name));
}

/// The node files this test loads, each with the struct that reads it.
const std::map<std::string, std::function<void(const YamlMap&)>>& loadedHere() {
  static const std::map<std::string, std::function<void(const YamlMap&)>> files = {
      {"robot-sim.yaml", [](const YamlMap& m) { RobotSimNodeParams::load(m); }},
      {"camera-sim.yaml", [](const YamlMap& m) { CameraSimNodeParams::load(m); }},
      {"camera-capture.yaml", [](const YamlMap& m) { CameraCaptureNodeParams::load(m); }},
      {"visibility.yaml", [](const YamlMap& m) { VisibilityNodeParams::load(m); }},
      {"monitor.yaml", [](const YamlMap& m) { MonitorNodeParams::load(m); }},
      {"input-bridge.yaml", [](const YamlMap& m) { InputBridgeNodeParams::load(m); }},
      {"foxglove-bridge.yaml", [](const YamlMap& m) { FoxgloveBridgeNodeParams::load(m); }},
      {"console.yaml", [](const YamlMap& m) { ConsoleNodeParams::load(m); }},
  };
  return files;
}

/// The node files whose params struct lives with its node's cycle class and is loaded by that node's own
/// unit test (vpsc-solver, vpsc-arbiter, vpsc-safety-gate, vpsc-input-mapper). Only those four: any other
/// node file must be loaded above.
const std::set<std::string> kLoadedElsewhere = {"solver.yaml", "arbiter.yaml", "safety-gate.yaml",
                                                "input-mapper.yaml"};

TEST(NodeParams, EveryNodeFileIsLoadedByATest) {
  std::set<std::string> shipped;
  for (const auto& entry : std::filesystem::directory_iterator(paramsPath("nodes"))) {
    if (entry.path().extension() == ".yaml") shipped.insert(entry.path().filename().string());
  }
  ASSERT_FALSE(shipped.empty()) << paramsPath("nodes") << " has no .yaml file";
  for (const std::string& name : shipped) {
    const bool here = loadedHere().count(name) > 0, elsewhere = kLoadedElsewhere.count(name) > 0;
    EXPECT_TRUE(here || elsewhere) << "params/nodes/" << name
                                   << " is loaded by no test: give its node a params struct with load(const "
                                      "YamlMap&) and add the file to loadedHere() in "
                                   << __FILE__;
    EXPECT_FALSE(here && elsewhere) << name << " is listed both here and as loaded elsewhere";
  }
  // No stale entry: a file listed here or there that is not shipped any more.
  for (const auto& [name, load] : loadedHere()) EXPECT_TRUE(shipped.count(name)) << name << " is not shipped";
  for (const std::string& name : kLoadedElsewhere)
    EXPECT_TRUE(shipped.count(name)) << name << " is not shipped";
}

TEST(NodeParams, EveryFileLoadedHereLoads) {
  for (const auto& [name, load] : loadedHere()) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(load(nodeFile(name)));
  }
}

/// The shipped pair and scene paths, resolved against the params file, name files that exist.
void expectShippedPaths(const std::string& pair_file, const std::string& scene_file) {
  EXPECT_TRUE(std::filesystem::is_regular_file(pair_file)) << pair_file;
  EXPECT_TRUE(std::filesystem::is_regular_file(scene_file)) << scene_file;
  EXPECT_EQ(std::filesystem::path(pair_file).filename(), "ur5_sawyer.yaml");
}

// ---- vpsc-robot-sim ----
TEST(NodeParams, RobotSimShippedFile) {
  const RobotSimNodeParams p = RobotSimNodeParams::load(nodeFile("robot-sim.yaml"));
  expectShippedPaths(p.pair_file, p.scene_file);
  EXPECT_EQ(p.command_topic, RobotSimNodeParams::CommandTopic::kSafeJointCommands);
  EXPECT_DOUBLE_EQ(p.rate_hz, 500.0);
  EXPECT_DOUBLE_EQ(p.publish_rate_hz, 125.0);
  EXPECT_DOUBLE_EQ(p.command_timeout_s, 0.1);
  EXPECT_DOUBLE_EQ(p.max_command_offset_rad, 0.5);
  EXPECT_DOUBLE_EQ(p.collision_check_rate_hz, 50.0);
  EXPECT_EQ(p.start[0], RobotSimNodeParams::Start::kAuto);
  EXPECT_EQ(p.start[1], RobotSimNodeParams::Start::kAuto);
}

TEST(NodeParams, RobotSimTopicNamesAreTheTopicTables) {
  EXPECT_STREQ(RobotSimNodeParams::kSafeJointCommandsName, dds::topics::kSafeJointCommands.name);
  EXPECT_STREQ(RobotSimNodeParams::kJointCommandsName, dds::topics::kJointCommands.name);
}

/// A shipped node file with each `from` replaced by its `to`, loaded (for variants that must load).
YamlMap nodeVariant(const std::string& name, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = test::readFile(paramsPath("nodes/" + name));
  for (const auto& [from, to] : edits) {
    const size_t at = text.find(from);
    if (at == std::string::npos) throw std::logic_error("'" + from + "' not in " + name);
    text.replace(at, from.size(), to);
  }
  return YamlMap::loadFile(test::writeVariant(text));
}
YamlMap nodeVariant(const std::string& name, const std::string& from, const std::string& to) {
  return nodeVariant(name, {{from, to}});
}

TEST(NodeParams, RobotSimTakesEitherTopicAndEveryStart) {
  const std::string topic = "command_topic: vpsc/safe_joint_commands";
  EXPECT_EQ(
      RobotSimNodeParams::load(nodeVariant("robot-sim.yaml", topic, "command_topic: vpsc/joint_commands"))
          .command_topic,
      RobotSimNodeParams::CommandTopic::kJointCommands);
  const RobotSimNodeParams p =
      RobotSimNodeParams::load(nodeVariant("robot-sim.yaml", "manipulator: auto", "manipulator: scene"));
  EXPECT_EQ(p.start[0], RobotSimNodeParams::Start::kScene);
  EXPECT_EQ(RobotSimNodeParams::load(nodeVariant("robot-sim.yaml", "camera_arm: auto", "camera_arm: pair"))
                .start[1],
            RobotSimNodeParams::Start::kPair);
  // Without `pair` / `scene` the file still loads: --pair / --scene must then give them.
  const RobotSimNodeParams no_paths = RobotSimNodeParams::load(
      nodeVariant("robot-sim.yaml", "pair: ../pairs/ur5_sawyer.yaml\nscene: ../scenes/box.yaml\n", ""));
  EXPECT_TRUE(no_paths.pair_file.empty());
  EXPECT_TRUE(no_paths.scene_file.empty());
}

TEST(NodeParams, RobotSimBadValuesAreRefused) {
  auto load = [](const std::string& path) { RobotSimNodeParams::load(YamlMap::loadFile(path)); };
  const std::string f = "nodes/robot-sim.yaml";
  expectError(f, "rate_hz: 500 ", "rate_hz: 5 ", load,
              {"rate_hz: value 5Hz is out of range", "valid: [10, 5000]Hz"});
  expectError(f, "publish_rate_hz: 125", "publish_rate_hz: fast", load,
              {"publish_rate_hz: expected a finite number, got 'fast'"});
  expectError(f, "command_timeout_s: 0.1 ", "command_timeout_s: 0.001 ", load,
              {"command_timeout_s: value 0.001s is out of range", "valid: [0.005, 10]s"});
  expectError(f, "max_command_offset_rad: 0.5", "max_command_offset_rad: 20", load,
              {"max_command_offset_rad: value 20 rad is out of range", "valid: [0.01, 10] rad"});
  expectError(f, "collision_check_rate_hz: 50", "collision_check_rate_hz: -1", load,
              {"collision_check_rate_hz: value -1Hz is out of range", "valid: [0, 1000]Hz"});
  expectError(f, "command_topic: vpsc/safe_joint_commands", "command_topic: vpsc/joint_command", load,
              {"command_topic: expected 'vpsc/safe_joint_commands'", "or 'vpsc/joint_commands'",
               "got 'vpsc/joint_command'"});
  expectError(f, "manipulator: auto", "manipulator: home", load,
              {"start.manipulator: expected 'pair'", "'scene'", "'auto'", "got 'home'"});
  expectError(f, "camera_arm: auto", "camera_arm: auto\n  third_arm: auto", load,
              {"start.third_arm: unknown key; valid keys here: manipulator, camera_arm"});
  expectError(f, "rate_hz: 500 ", "rate_hz_: 500 ", load, {"rate_hz_: unknown key"});
}

// ---- vpsc-camera-sim ----
TEST(NodeParams, CameraSimShippedFile) {
  const CameraSimNodeParams p = CameraSimNodeParams::load(nodeFile("camera-sim.yaml"));
  expectShippedPaths(p.pair_file, p.scene_file);
  EXPECT_EQ(p.width_px, 640);
  EXPECT_EQ(p.height_px, 360);
  EXPECT_EQ(p.samples, 4);
  EXPECT_DOUBLE_EQ(p.rate_hz, 30.0);
  EXPECT_DOUBLE_EQ(p.joint_state_timeout_s, 0.2);
  EXPECT_DOUBLE_EQ(p.snapshot_every_s, 5.0);
  EXPECT_EQ(p.nice, 10);
}

TEST(NodeParams, CameraSimBadValuesAreRefused) {
  auto load = [](const std::string& path) { CameraSimNodeParams::load(YamlMap::loadFile(path)); };
  const std::string f = "nodes/camera-sim.yaml";
  expectError(f, "image_size: [640, 360]", "image_size: [640.5, 360]", load,
              {"image_size: whole numbers of pixels in [16, 8192] expected, got [640.5, 360]"});
  expectError(f, "image_size: [640, 360]", "image_size: [640, 9000]", load,
              {"image_size: whole numbers of pixels in [16, 8192] expected, got [640, 9000]"});
  expectError(f, "image_size: [640, 360]", "image_size: [640]", load, {"image_size"});
  expectError(f, "samples: 4", "samples: 9", load, {"samples: value 9 is out of range; valid: [1, 8]"});
  expectError(f, "rate_hz: 30", "rate_hz: 0", load,
              {"rate_hz: value 0Hz is out of range", "valid: [1, 120]Hz"});
  expectError(f, "joint_state_timeout_s: 0.2", "joint_state_timeout_s: 11", load,
              {"joint_state_timeout_s: value 11s is out of range", "valid: [0.001, 10]s"});
  expectError(f, "snapshot_every_s: 5", "snapshot_every_s: -5", load,
              {"snapshot_every_s: value -5s is out of range", "valid: [0, 3600]s"});
  expectError(f, "nice: 10", "nice: 20", load, {"nice: value 20 is out of range; valid: [0, 19]"});
}

// ---- vpsc-camera-capture ----
TEST(NodeParams, CameraCaptureShippedFile) {
  const CameraCaptureNodeParams p = CameraCaptureNodeParams::load(nodeFile("camera-capture.yaml"));
  EXPECT_EQ(p.device, "/dev/video0");
  EXPECT_EQ(p.width_px, 1280);
  EXPECT_EQ(p.height_px, 720);
  EXPECT_DOUBLE_EQ(p.rate_hz, 30.0);
}

TEST(NodeParams, CameraCaptureBadValuesAreRefused) {
  auto load = [](const std::string& path) { CameraCaptureNodeParams::load(YamlMap::loadFile(path)); };
  const std::string f = "nodes/camera-capture.yaml";
  expectError(f, "width: 1280", "width: 8", load, {"width: value 8 is out of range; valid: [16, 8192]"});
  expectError(f, "height: 720", "height: 720.5", load, {"height: expected an integer, got '720.5'"});
  expectError(f, "rate_hz: 30", "rate_hz: 300", load,
              {"rate_hz: value 300Hz is out of range", "valid: [1, 240]Hz"});
  expectError(f, "device: /dev/video0", "", load, {"device: required key is missing"});
}

// ---- vpsc-visibility ----
TEST(NodeParams, VisibilityShippedFile) {
  const VisibilityNodeParams p = VisibilityNodeParams::load(nodeFile("visibility.yaml"));
  expectShippedPaths(p.pair_file, p.scene_file);
  EXPECT_EQ(p.backend, VisibilityNodeParams::Backend::kRayCast);
  EXPECT_DOUBLE_EQ(p.max_rate_hz, 125.0);
  EXPECT_DOUBLE_EQ(p.joint_state_timeout_s, 0.2);
  EXPECT_DOUBLE_EQ(p.marker_min_side_px, 10.0);
  EXPECT_TRUE(p.marker_arm_occlusion);
}

TEST(NodeParams, VisibilityMarkerBlockIsRequiredOnlyByTheMarkerBackend) {
  const std::string text = test::readFile(paramsPath("nodes/visibility.yaml"));
  const size_t block_at = text.find("marker:  ");
  ASSERT_NE(block_at, std::string::npos);
  const std::string block = text.substr(block_at);  // the last key of the file, with its comments
  const VisibilityNodeParams ray_cast = VisibilityNodeParams::load(nodeVariant("visibility.yaml", block, ""));
  EXPECT_EQ(ray_cast.backend, VisibilityNodeParams::Backend::kRayCast);
  const VisibilityNodeParams marker =
      VisibilityNodeParams::load(nodeVariant("visibility.yaml", "backend: ray_cast", "backend: marker"));
  EXPECT_EQ(marker.backend, VisibilityNodeParams::Backend::kMarker);
  const YamlMap marker_without_block =
      nodeVariant("visibility.yaml", {{block, ""}, {"backend: ray_cast", "backend: marker"}});
  try {
    VisibilityNodeParams::load(marker_without_block);
    ADD_FAILURE() << "the marker backend loaded without its marker block";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(marker_without_block.file() + ": marker: required key is missing"),
              std::string::npos)
        << e.what();
  }
}

TEST(NodeParams, VisibilityBadValuesAreRefused) {
  auto load = [](const std::string& path) { VisibilityNodeParams::load(YamlMap::loadFile(path)); };
  const std::string f = "nodes/visibility.yaml";
  expectError(f, "backend: ray_cast", "backend: lidar", load,
              {"backend: expected 'ray_cast' (geometry, simulation) or 'marker'", "got 'lidar'"});
  expectError(f, "max_rate_hz: 125", "max_rate_hz: 2000", load,
              {"max_rate_hz: value 2000Hz is out of range", "valid: [1, 1000]Hz"});
  expectError(f, "joint_state_timeout_s: 0.2", "joint_state_timeout_s: 0", load,
              {"joint_state_timeout_s: value 0s is out of range", "valid: [0.001, 10]s"});
  // Checked with the ray_cast backend too: the mistake would surface only on the day the backend changes.
  expectError(f, "min_side_px: 10", "min_side_px: 0", load,
              {"marker.min_side_px: value 0px is out of range", "valid: [1, 1000]px"});
  expectError(f, "arm_occlusion: true", "arm_occlusion: maybe", load,
              {"marker.arm_occlusion: expected true or false, got 'maybe'"});
}

// ---- vpsc-monitor ----
TEST(NodeParams, MonitorShippedFile) {
  const MonitorNodeParams p = MonitorNodeParams::load(nodeFile("monitor.yaml"));
  expectShippedPaths(p.pair_file, p.scene_file);
  EXPECT_DOUBLE_EQ(p.collision_check_rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(p.status_period_s, 0.5);
}

TEST(NodeParams, MonitorBadValuesAreRefused) {
  auto load = [](const std::string& path) { MonitorNodeParams::load(YamlMap::loadFile(path)); };
  const std::string f = "nodes/monitor.yaml";
  expectError(f, "collision_check_rate_hz: 50", "collision_check_rate_hz: 0", load,
              {"collision_check_rate_hz: value 0Hz is out of range", "valid: [1, 1000]Hz"});
  expectError(f, "status_period_s: 0.5", "status_period_s: 0.01", load,
              {"status_period_s: value 0.01s is out of range", "valid: [0.05, 60]s"});
}

// ---- vpsc-input-bridge ----
TEST(NodeParams, InputBridgeShippedFile) {
  const InputBridgeNodeParams p = InputBridgeNodeParams::load(nodeFile("input-bridge.yaml"));
  EXPECT_EQ(p.listen_address, "0.0.0.0");
  EXPECT_EQ(p.port, 7870);
  EXPECT_DOUBLE_EQ(p.restart_after_s, 1.0);
  EXPECT_DOUBLE_EQ(p.silence_warning_s, 0.5);
}

TEST(NodeParams, InputBridgeBadValuesAreRefused) {
  auto load = [](const std::string& path) { InputBridgeNodeParams::load(YamlMap::loadFile(path)); };
  const std::string f = "nodes/input-bridge.yaml";
  expectError(f, "port: 7870", "port: 70000", load, {"port: value 70000 is out of range; valid: [1, 65535]"});
  expectError(f, "port: 7870", "port: 0", load, {"port: value 0 is out of range; valid: [1, 65535]"});
  expectError(f, "restart_after_s: 1.0", "restart_after_s: 0", load,
              {"restart_after_s: value 0s is out of range", "valid: [0.01, 60]s"});
  expectError(f, "silence_warning_s: 0.5", "silence_warning_s: 61", load,
              {"silence_warning_s: value 61s is out of range", "valid: [0.01, 60]s"});
  expectError(f, "listen_address: 0.0.0.0", "listen_address: [0, 0]", load,
              {"listen_address: expected a string"});
}

// ---- vpsc-foxglove-bridge ----
TEST(NodeParams, FoxgloveBridgeShippedFile) {
  const FoxgloveBridgeNodeParams p = FoxgloveBridgeNodeParams::load(nodeFile("foxglove-bridge.yaml"));
  expectShippedPaths(p.pair_file, p.scene_file);
  EXPECT_EQ(p.address, "127.0.0.1");  // loopback unless configured (issue 20)
  EXPECT_EQ(p.port, 8765);            // Foxglove's default port for a WebSocket connection
  EXPECT_EQ(p.max_clients, 16);
  EXPECT_EQ(p.client_queue_bytes, size_t{8} << 20);
  EXPECT_EQ(p.client_max_delay_ns, uint64_t{500'000'000});
  EXPECT_EQ(p.max_client_frame_bytes, size_t{64} << 10);
  EXPECT_DOUBLE_EQ(p.time_rate_hz, 10.0);
  EXPECT_EQ(p.derived.jpeg_quality, 80);
  EXPECT_DOUBLE_EQ(p.derived.max_image_rate_hz, 15.0);
  EXPECT_DOUBLE_EQ(p.derived.max_scene_rate_hz, 20.0);
}

TEST(NodeParams, FoxgloveBridgeBadValuesAreRefused) {
  auto load = [](const std::string& path) { FoxgloveBridgeNodeParams::load(YamlMap::loadFile(path)); };
  const std::string f = "nodes/foxglove-bridge.yaml";
  expectError(f, "address: 127.0.0.1", "address: localhost", load,
              {"address: expected an IPv4 address in dotted decimal", "got 'localhost'"});
  expectError(f, "address: 127.0.0.1", "address: 127.0.0.256", load, {"address:", "got '127.0.0.256'"});
  expectError(f, "port: 8765", "port: 0", load, {"port: value 0 is out of range; valid: [1, 65535]"});
  expectError(f, "port: 8765", "port: 70000", load, {"port: value 70000 is out of range; valid: [1, 65535]"});
  expectError(f, "max_clients: 16", "max_clients: 4", load,
              {"max_clients: value 4 is out of range; valid: [8, 256]"});
  expectError(f, "client_queue_mib: 8", "client_queue_mib: 2", load,
              {"client_queue_mib: value 2 is out of range; valid: [4, 1024]"});
  expectError(f, "client_max_delay_ms: 500", "client_max_delay_ms: 10", load,
              {"client_max_delay_ms: value 10 is out of range; valid: [50, 60000]"});
  expectError(f, "client_max_delay_ms: 500", "client_max_delay_ms: 90000", load,
              {"client_max_delay_ms: value 90000 is out of range; valid: [50, 60000]"});
  expectError(f, "client_max_delay_ms: 500", "client_max_delay_ms: 0.5", load, {"client_max_delay_ms:"});
  expectError(f, "max_client_frame_kib: 64", "max_client_frame_kib: 0", load,
              {"max_client_frame_kib: value 0 is out of range; valid: [1, 16384]"});
  expectError(f, "time_rate_hz: 10", "time_rate_hz: 0", load,
              {"time_rate_hz: value 0Hz is out of range", "valid: [0.1, 100]Hz"});
  expectError(f, "jpeg_quality: 80", "jpeg_quality: 101", load,
              {"derived.jpeg_quality: value 101 is out of range; valid: [1, 100]"});
  expectError(f, "max_image_rate_hz: 15", "max_image_rate_hz: -1", load,
              {"derived.max_image_rate_hz: value -1Hz is out of range", "valid: [0, 240]Hz"});
  expectError(f, "max_scene_rate_hz: 20", "max_scene_rate_hz: often", load,
              {"derived.max_scene_rate_hz: expected a finite number, got 'often'"});
  expectError(f, "max_clients: 16", "max_client: 16", load, {"max_client: unknown key; valid keys here: "});
}

TEST(NodeParams, FoxgloveBridgeAddressIsDottedDecimalIpv4) {
  for (const char* good : {"127.0.0.1", "0.0.0.0", "255.255.255.255", "192.168.10.2"}) {
    EXPECT_TRUE(isDottedIpv4(good)) << good;
  }
  // Leading zeros would read as octal to inet_aton; hostnames, short forms and IPv6 are not accepted.
  for (const char* bad : {"", "localhost", "127.0.0", "127.0.0.1.", "127.0.0.01", "1.2.3.4.5", "256.1.1.1",
                          "1..2.3", " 127.0.0.1", "127.0.0.1 ", "::1", "1234.1.1.1", "127.1"}) {
    EXPECT_FALSE(isDottedIpv4(bad)) << "'" << bad << "'";
  }
}

// ---- vpsc-console ----
TEST(NodeParams, ConsoleShippedFile) {
  const ConsoleNodeParams p = ConsoleNodeParams::load(nodeFile("console.yaml"));
  EXPECT_TRUE(std::filesystem::is_regular_file(p.pair_file)) << p.pair_file;
  EXPECT_EQ(std::filesystem::path(p.pair_file).filename(), "ur5_sawyer.yaml");
  EXPECT_EQ(p.address, "127.0.0.1");  // loopback unless the LAN is asked for (issue 21)
  EXPECT_EQ(p.port, 8443);
  EXPECT_EQ(p.max_clients, 8);
  EXPECT_DOUBLE_EQ(p.status_rate_hz, 10.0);
  EXPECT_EQ(p.max_text_frame_bytes, size_t{4096});
  EXPECT_DOUBLE_EQ(p.max_packet_rate_hz, 250.0);
  EXPECT_DOUBLE_EQ(p.restart_after_s, 1.0);
  EXPECT_DOUBLE_EQ(p.max_packet_delay_ms, 100.0);
  EXPECT_EQ(p.jpeg_quality, 80);
  EXPECT_DOUBLE_EQ(p.max_frame_rate_hz, 30.0);
  EXPECT_DOUBLE_EQ(p.ping_interval_s, 5.0);
  EXPECT_DOUBLE_EQ(p.pong_timeout_s, 10.0);
  // No certificate, key or token file shipped: the launch scripts give them (--tls-cert, --tls-key,
  // --token-file), made per machine by security.sh tls.
  EXPECT_EQ(p.tls_certificate, "");
  EXPECT_EQ(p.tls_private_key, "");
  EXPECT_EQ(p.token_file, "");
}

TEST(NodeParams, ConsoleBadValuesAreRefused) {
  auto load = [](const std::string& path) { ConsoleNodeParams::load(YamlMap::loadFile(path)); };
  const std::string f = "nodes/console.yaml";
  expectError(f, "address: 127.0.0.1", "address: localhost", load,
              {"address: expected an IPv4 address in dotted decimal", "got 'localhost'"});
  expectError(f, "port: 8443", "port: 0", load, {"port: value 0 is out of range; valid: [1, 65535]"});
  expectError(f, "max_clients: 8", "max_clients: 0", load, {"max_clients: value 0 is out of range; valid: [1, 64]"});
  expectError(f, "max_clients: 8", "max_clients: 65", load, {"max_clients: value 65 is out of range; valid: [1, 64]"});
  expectError(f, "status_rate_hz: 10", "status_rate_hz: 0", load,
              {"status_rate_hz: value 0Hz is out of range", "valid: [0.5, 60]Hz"});
  expectError(f, "max_text_frame_bytes: 4096", "max_text_frame_bytes: 100", load,
              {"max_text_frame_bytes: value 100 is out of range; valid: [256, 65536]"});
  expectError(f, "max_packet_rate_hz: 250", "max_packet_rate_hz: 5000", load,
              {"max_packet_rate_hz: value 5000Hz is out of range", "valid: [1, 1000]Hz"});
  expectError(f, "restart_after_s: 1.0", "restart_after_s: 0", load,
              {"restart_after_s: value 0s is out of range", "valid: [0.01, 60]s"});
  expectError(f, "max_packet_delay_ms: 100", "max_packet_delay_ms: 10", load,
              {"max_packet_delay_ms: value 10ms is out of range", "valid: [20, 2000]ms"});
  expectError(f, "max_packet_delay_ms: 100", "max_packet_delay_ms: 2500", load,
              {"max_packet_delay_ms: value 2500ms is out of range", "valid: [20, 2000]ms"});
  expectError(f, "jpeg_quality: 80", "jpeg_quality: 0", load, {"jpeg_quality: value 0 is out of range; valid: [1, 100]"});
  expectError(f, "max_frame_rate_hz: 30", "max_frame_rate_hz: -1", load,
              {"max_frame_rate_hz: value -1Hz is out of range", "valid: [0, 240]Hz"});
  expectError(f, "ping_interval_s: 5", "ping_interval_s: 0.1", load,
              {"ping_interval_s: value 0.1s is out of range", "valid: [0.5, 60]s"});
  expectError(f, "pong_timeout_s: 10", "pong_timeout_s: never", load,
              {"pong_timeout_s: expected a finite number, got 'never'"});
  expectError(f, "port: 8443", "port: 8443\ntoken_file: ''", load,
              {"token_file: expected a file path, got an empty string"});
  expectError(f, "port: 8443", "prot: 8443", load, {"prot: unknown key; valid keys here: "});
}

TEST(NodeParams, ConsoleFilePathsAreRelativeToTheParamsFile) {
  const std::string text = test::readFile(paramsPath("nodes/console.yaml")) +
                           "tls_certificate: tls/console.pem\ntls_private_key: /etc/vpsc/console.key.pem\n"
                           "token_file: ../console.token\n";
  const std::string path = test::writeVariant(text);
  const ConsoleNodeParams p = ConsoleNodeParams::load(YamlMap::loadFile(path));
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  EXPECT_EQ(std::filesystem::path(p.tls_certificate), (dir / "tls/console.pem").lexically_normal());
  EXPECT_EQ(p.tls_private_key, "/etc/vpsc/console.key.pem");  // an absolute path stays as it is
  EXPECT_EQ(std::filesystem::path(p.token_file), (dir / "../console.token").lexically_normal());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vpsc
