// The operator-input UDP packet: what the input PC (a Windows machine reading the VR controllers, or
// vpsc-input-send) sends to vpsc-input-bridge. Portable C++17, no dependencies beyond the CRC: build it
// anywhere. Format version 1, every field little-endian, 156 bytes (README "The operator-input packet"):
//
//   offset size  field
//        0    4  magic "VPIN" (0x56 0x50 0x49 0x4E)
//        4    2  version = 1
//        6    2  flags = 0 (reserved)
//        8    4  sequence: +1 per packet from one sender (wraps); a restarted sender may start anywhere
//       12    8  sender time: ns since the Unix epoch on the sender's clock (for logs only)
//       20    1  controller count = 2 (0: right hand, manipulator; 1: left hand, camera)
//       21    3  reserved = 0
//   24 + 64 c   controller c (c = 0, 1):
//        +0   1  tracking valid (0 or 1)
//        +1   3  reserved = 0
//        +4   4  buttons: bit 0 clutch (grip), bit 1 nudge (trigger), bit 2 exploration (menu)
//        +8  24  position x, y, z: IEEE-754 double, m, tracking frame
//       +32  32  orientation x, y, z, w: IEEE-754 double, unit quaternion, tracking frame
//      152    4  CRC-32 (IEEE, as zlib's crc32) of bytes 0..151
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace vpsc::input {

constexpr size_t kPacketSize = 156;
constexpr uint16_t kPacketVersion = 1;

struct ControllerSample {
  bool tracking_valid = false;
  uint32_t buttons = 0;
  double position[3] = {0.0, 0.0, 0.0};          ///< m, tracking frame
  double orientation[4] = {0.0, 0.0, 0.0, 1.0};  ///< x, y, z, w
};

struct OperatorSample {
  uint32_t sequence = 0;
  uint64_t sender_time_ns = 0;
  ControllerSample controllers[2];
};

using Packet = std::array<uint8_t, kPacketSize>;

Packet encodePacket(const OperatorSample& sample);

enum class PacketError {
  kNone,
  kTruncated,           ///< shorter than kPacketSize
  kOversized,           ///< longer than kPacketSize
  kBadMagic,            ///< not a vpsc operator-input packet
  kUnsupportedVersion,  ///< a version this bridge does not speak
  kBadCrc,              ///< damaged in transit
  kBadField,            ///< reserved bits set, controller count not 2, tracking flag not 0/1
};
/// Short names, as the bridge's status counts them: truncated, oversized, magic, version, crc, field.
const char* packetErrorName(PacketError e);

/// Decodes `size` bytes; on an error `*out` is untouched. Never reads beyond `size`. Poses are not judged
/// here (a NaN or a non-unit quaternion passes: the input mapper holds the goal for those and says why).
PacketError decodePacket(const uint8_t* data, size_t size, OperatorSample* out);

/// Sequence-number bookkeeping of one sender's stream (receiver side).
class PacketSequence {
 public:
  enum class Verdict { kAccept, kDuplicate, kOutOfOrder };
  /// `restart_after_s`: after this long without an accepted packet any sequence number starts a new
  /// stream (a restarted sender).
  explicit PacketSequence(double restart_after_s = 1.0) : restart_after_s_(restart_after_s) {}
  /// `now_s`: the receiver's monotonic clock, s.
  Verdict check(uint32_t sequence, double now_s);
  /// Packets skipped (sequence gaps) among the accepted ones: lost in transit or reordered away.
  uint64_t gaps() const { return gaps_; }

 private:
  double restart_after_s_;
  bool started_ = false;
  uint32_t last_ = 0;
  double last_at_s_ = 0.0;
  uint64_t gaps_ = 0;
};

}  // namespace vpsc::input
