// The Foxglove channels vpsc derives from its graph's topics, so that Foxglove's 3D, image and log panels show
// the running (or recorded) system: the arms' link frames from the measured joint states (the project's own
// forward kinematics), the scene, the arms' collision capsules coloured by clearance, the camera's frustum, the
// visibility rays with their blockers, the arbiter's viewpoint goal, the camera image as JPEG with its
// calibration, and the components' status as log lines. DDS-free: it reads graph messages as CDR bytes (decoded
// with the project's IDL, solver/formats/omgidl.hpp), so the live bridge (components/vpsc-foxglove-bridge) and
// `vpsc-bag --foxglove` / `vpsc-bag export --foxglove` share it. Not thread-safe: one caller at a time.
//
// Frames (docs/foxglove.md): "world"; every URDF link of each arm as "<arm>/<link>" with arm "manipulator" or
// "camera_arm" (the combined URDF of robotDescriptionUrdf() uses the same names, so Foxglove's URDF layer draws
// the robots on these frames); "camera_optical" (x right, y down, z forward) on the camera arm's camera link;
// "ee_goal" (the input mapper's end-effector goal).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "foxglove_messages.hpp"

namespace vpsc {
struct RobotPair;
struct Scene;
}  // namespace vpsc

namespace vpsc::bag::idl {
class Definitions;
}

namespace vpsc::foxglove {

struct DerivedChannel {
  std::string topic;        ///< "vpsc/foxglove/transforms", ...
  std::string schema_name;  ///< a type of foxgloveSchemaIdl(), e.g. kFrameTransformsSchema
  /// The last message stays valid until replaced (the scene, the frustum, the robot description): a live
  /// bridge sends it to each new subscriber, a recording writes it at the start.
  bool latched = false;
  /// Large and frequent (the camera image): the first to be dropped for a slow client.
  bool bulky = false;
};

struct DerivedMessage {
  size_t channel = 0;          ///< index into DerivedChannels::channels()
  uint64_t timestamp_ns = 0;   ///< the message's own time (its source's header stamp), ns since the epoch
  std::string cdr;             ///< encapsulation header included
};

struct DerivedChannelsOptions {
  int jpeg_quality = 80;                ///< [1, 100]
  /// The camera image is compressed at most this often (Hz; 0: every image). JPEG at 1280x720 costs
  /// milliseconds; a viewer needs no more than this.
  double max_image_rate_hz = 15.0;
  /// The capsule, visibility and viewpoint entities are refreshed at most this often (Hz; 0: every
  /// input). Transforms go out with every joint state.
  double max_scene_rate_hz = 20.0;
};

class DerivedChannels {
 public:
  /// Keeps references to `pair`, `scene` and `graph_types` (the definitions of the graph's topic types:
  /// the compiled-in idl/vpsc_msgs.idl, or the schemas a recording stores), which must outlive it. Throws
  /// std::invalid_argument on bad options (naming the field and the valid range).
  DerivedChannels(const RobotPair& pair, const Scene& scene, const bag::idl::Definitions& graph_types,
                  DerivedChannelsOptions options = {});
  ~DerivedChannels();
  DerivedChannels(const DerivedChannels&) = delete;
  DerivedChannels& operator=(const DerivedChannels&) = delete;

  /// Every derived channel, in a fixed order (a channel's index is its DerivedMessage::channel).
  static const std::vector<DerivedChannel>& channels();

  /// The graph topics it reads (the others need not be passed).
  static const std::vector<std::string>& inputTopics();

  /// Feeds one graph message: `topic` ("vpsc/joint_states"), its CDR bytes with the encapsulation header as
  /// DDS delivered or MCAP stored them, and the time it was received (ns since the epoch; used where the
  /// message has no stamp). Appends what it derives to `out`. A message that does not decode against the
  /// project's IDL or does not fit the pair (an unknown arm, the wrong number of joints, a non-finite value) is
  /// skipped and counted, never thrown: a recording or a live graph may hold anything.
  void onGraphMessage(const std::string& topic, uint64_t receive_time_ns, const uint8_t* cdr, size_t size,
                      std::vector<DerivedMessage>* out);

  /// The latched channels' messages that do not depend on any input (the scene's objects, the camera frustum,
  /// the robot description on "/robot_description"), stamped `time_ns`: what a recording writes first and a
  /// bridge has ready before the graph sends anything.
  std::vector<DerivedMessage> initialMessages(uint64_t time_ns) const;

  /// Both arms in one URDF, every link and joint renamed "<arm>/<name>", under a root link "world" with fixed
  /// joints at the pair's base poses: what the bridge serves as the "/robot_description" parameter.
  const std::string& robotDescriptionUrdf() const;

  /// Messages skipped since construction, and the last reason ("vpsc/joint_states: arm 'x' is not in pair
  /// 'ur5_sawyer'").
  uint64_t skippedMessages() const;
  const std::string& lastSkipReason() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vpsc::foxglove
