// The Foxglove channels of a recording: `vpsc-bag record --foxglove` and `vpsc-bag export --foxglove` write,
// beside the graph's own topics, the channels foxglove::DerivedChannels derives from them (transforms, scene,
// capsules, frustum, visibility, viewpoint, the camera as JPEG with its calibration, logs, the robots' URDF
// on /robot_description), so that a recording opens in Foxglove with its 3D, image and log panels working.
// Each derived channel has its schema from foxgloveSchemaIdl() (encoding omgidl) and message encoding cdr; a
// derived message's log time is its source message's log (receive) time, its publish time its own stamp.
// The pair and scene it was made with are stored in a Metadata record "vpsc" (keys pair, scene: absolute
// paths; pair_name, scene_name: the names inside those files), so `export --foxglove` of such a recording
// needs neither flag.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "derived_channels.hpp"
#include "mcap.hpp"
#include "recorder.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"

namespace vpsc::bag {

inline constexpr const char* kFoxgloveMetadataName = "vpsc";
/// Channel metadata key of a derived channel (value "foxglove"): not a graph topic, so `play` skips it.
inline constexpr const char* kDerivedChannelKey = "vpsc_derived";

/// Which pair and scene a recording's derived channels were made with.
struct FoxgloveSources {
  std::string pair_file, scene_file;  ///< absolute paths
  std::string pair_name, scene_name;  ///< the `name` inside those files
};

/// The sources a "vpsc" Metadata record names; throws McapError naming `file` and the missing key.
FoxgloveSources sourcesFromMetadata(const Metadata& metadata, const std::string& file);

class FoxgloveRecording : public SampleTap {
 public:
  /// Loads the pair and the scene (ConfigError naming the file and key on a bad one). `graph_types`: the
  /// definitions of the graph's topic types the messages are decoded with; must outlive this object.
  FoxgloveRecording(const std::string& pair_file, const std::string& scene_file,
                    const idl::Definitions& graph_types);
  ~FoxgloveRecording() override;

  const FoxgloveSources& sources() const { return sources_; }
  /// A topic DerivedChannels writes (it replaces such a channel of an input file).
  static bool isDerivedTopic(const std::string& topic);
  /// The derived channels made from the camera images (the JPEG image and its calibration).
  static std::vector<std::string> cameraTopics();
  /// Before start(): these derived channels are not written (an export keeps them as its input has them).
  void omit(const std::vector<std::string>& topics);

  // SampleTap: the recorder's calls (export calls the same).
  std::vector<std::string> topics() const override;
  /// The derived schemas and channels, the "vpsc" Metadata record, then the latched initial messages (the
  /// scene, the frustum, the calibration, /robot_description) with log and publish time `time_ns`.
  void start(McapWriter& mcap, uint64_t time_ns) override;
  /// Derives from one graph message and writes what it derives, log time `receive_time_ns`.
  void onSample(McapWriter& mcap, const std::string& topic, uint64_t receive_time_ns, const uint8_t* cdr,
                size_t size) override;

  /// What derivation cost, per input topic: messages fed, derived messages written, the deriving thread's
  /// CPU time (s) in total and at most for one message.
  struct InputCost {
    uint64_t messages = 0, derived = 0;
    double cpu_s = 0.0, max_cpu_s = 0.0;
  };
  const std::map<std::string, InputCost>& costs() const { return costs_; }
  /// Derived messages written per derived channel topic (the initial ones included).
  const std::map<std::string, uint64_t>& written() const { return written_; }
  uint64_t skippedMessages() const { return derived_->skippedMessages(); }
  const std::string& lastSkipReason() const { return derived_->lastSkipReason(); }
  /// Log lines: what was written, what it cost per input message, what was skipped.
  std::vector<std::string> report() const;

 private:
  void write(McapWriter& mcap, uint64_t log_time_ns, const std::vector<foxglove::DerivedMessage>& messages);

  FoxgloveSources sources_;
  RobotPair pair_;
  Scene scene_;
  std::unique_ptr<foxglove::DerivedChannels> derived_;
  std::vector<uint16_t> channel_ids_;  // per DerivedChannels::channels() index; 0: omitted
  std::vector<std::string> omitted_;
  std::vector<foxglove::DerivedMessage> out_;
  std::map<std::string, InputCost> costs_;
  std::map<std::string, uint64_t> written_;
};

}  // namespace vpsc::bag
