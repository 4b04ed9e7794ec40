// The operator-input UDP packet: what the input PC (a Windows machine reading the VR controllers, or
// vpsc-input-send) sends to vpsc-input-bridge. Portable C++17, no dependencies beyond the CRC: build it
// anywhere. Format version 1, every field little-endian, 156 bytes
// (docs/components/input-bridge.md#the-operator-input-packet-version-1):
//
//   offset size  field
//        0    4  magic "VPIN" (0x56 0x50 0x49 0x4E)
//        4    2  version = 1
//        6    2  flags = 0 (reserved)
//        8    4  sequence: +1 per packet from one sender (wraps); a restarted sender may start anywhere
//                (the receiver's rules: PacketSequence)
//       12    8  sender time: ns since the Unix epoch on the sender's clock (for logs only)
//       20    1  controller count = 2 (0: right hand, manipulator; 1: left hand, camera)
//       21    3  reserved = 0
//   24 + 64 c   controller c (c = 0, 1):
//        +0   1  tracking valid (0 or 1)
//        +1   3  reserved = 0
//        +4   4  buttons: bit 0 clutch (grip), bit 1 nudge (trigger), bit 2 exploration (menu);
//                bits 3-31 reserved = 0
//        +8  24  position x, y, z: IEEE-754 double, m, tracking frame
//       +32  32  orientation x, y, z, w: IEEE-754 double, unit quaternion, tracking frame
//      152    4  CRC-32 (IEEE, as zlib's crc32) of bytes 0..151
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace vpsc::input {

constexpr size_t kPacketSize = 156;
constexpr uint16_t kPacketVersion = 1;
/// The button bits version 1 defines (idl/vpsc_msgs.idl's BUTTON_*: operator_input.cpp checks they agree);
/// the others are reserved and must be 0.
constexpr uint32_t kPacketButtonClutch = 0x1u;       ///< controller 0: engages the manipulator while held
constexpr uint32_t kPacketButtonNudge = 0x2u;        ///< controller 1: nudges the camera while held
constexpr uint32_t kPacketButtonExploration = 0x4u;  ///< controller 1: toggles exploration on each press
constexpr uint32_t kDefinedButtons = kPacketButtonClutch | kPacketButtonNudge | kPacketButtonExploration;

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
  kBadField,            ///< reserved bits set (flags, reserved bytes, buttons 3-31), controller count not
                        ///< 2, tracking flag not 0/1
};
/// Short names, as the bridge's status counts them: truncated, oversized, magic, version, crc, field.
const char* packetErrorName(PacketError e);

/// Decodes `size` bytes; on an error `*out` is untouched. Never reads beyond `size`. Poses are not judged
/// here (a NaN or a non-unit quaternion passes: the input mapper holds the goal for those and says why).
/// For kBadField, `*why` (if given) names the field, its offset, its value and what is valid.
PacketError decodePacket(const uint8_t* data, size_t size, OperatorSample* out, std::string* why = nullptr);

/// Sequence-number bookkeeping of one sender's stream (receiver side;
/// docs/components/input-bridge.md#vpsc-input-bridge):
/// - a number at most kLargestPlausibleGap ahead of the last accepted one continues the stream in progress
///   (accepted; the numbers skipped are counted as gaps); the same number is a duplicate, one at most
///   kLargestPlausibleGap behind is out of order (reordered in transit); any other is a jump;
/// - none of these is accepted, but kPacketsConfirmingNewStream jumps in a row whose numbers follow on
///   from each other (+1 each), with no accepted packet between them, are a new stream (a sender restarted
///   at another number): the last of them is accepted and the stream goes on from it, no gap counted. So
///   one stray packet, however far ahead, never locks out the stream in progress. Duplicates and
///   out-of-order packets are never candidates (a duplicated or reordered burst is not a new stream), nor
///   do they break a run of jumps;
/// - after restart_after_s without an accepted packet any number starts a new stream at once (so a sender
///   restarted at most kLargestPlausibleGap behind the last number is taken up after restart_after_s).
class PacketSequence {
 public:
  enum class Verdict { kAccept, kDuplicate, kOutOfOrder, kJump };
  /// The most packets a sender can plausibly lose (or the furthest one can be reordered) without going
  /// silent for restart_after_s: over 11 s at the Vive's 90 Hz, 1 s at 1 kHz. A longer loss within
  /// restart_after_s costs only the confirmation of a new stream (and its gap is not counted).
  static constexpr int32_t kLargestPlausibleGap = 1000;
  /// Packets in a row that confirm a new stream. One stray packet (a stale one from an earlier run, a test
  /// tool on the port) is not a stream, nor is a pair; three with consecutive numbers and none of the
  /// stream in progress between them are a restarted sender -- 33 ms at 90 Hz, well within the input
  /// mapper's 0.25 s before it holds the goal for a missing stream.
  static constexpr int kPacketsConfirmingNewStream = 3;

  /// `restart_after_s`: after this long without an accepted packet any sequence number starts a new
  /// stream (a restarted sender).
  explicit PacketSequence(double restart_after_s = 1.0) : restart_after_s_(restart_after_s) {}
  /// `now_s`: the receiver's monotonic clock, s.
  Verdict check(uint32_t sequence, double now_s);
  /// Packets skipped (sequence gaps of at most kLargestPlausibleGap) among the accepted ones: lost in
  /// transit or reordered away. A new stream's jump is not a gap.
  uint64_t gaps() const { return gaps_; }

 private:
  Verdict startStream(uint32_t sequence, double now_s);

  double restart_after_s_;
  bool started_ = false;
  uint32_t last_ = 0;  ///< the last accepted number
  double last_at_s_ = 0.0;
  uint64_t gaps_ = 0;
  int candidate_count_ = 0;      ///< jumps in a row with consecutive numbers ...
  uint32_t candidate_last_ = 0;  ///< ... the last of which had this number
};

}  // namespace vpsc::input
