#include "operator_packet.hpp"

#include <cstring>

#include "crc32.hpp"

namespace vpsc::input {

namespace {

constexpr uint8_t kMagic[4] = {'V', 'P', 'I', 'N'};
constexpr size_t kControllerOffset = 24, kControllerSize = 64, kCrcOffset = 152;

void put(uint8_t* p, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint64_t get(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}
void putDouble(uint8_t* p, double d) {
  uint64_t bits;
  std::memcpy(&bits, &d, 8);
  put(p, bits, 8);
}
double getDouble(const uint8_t* p) {
  const uint64_t bits = get(p, 8);
  double d;
  std::memcpy(&d, &bits, 8);
  return d;
}

}  // namespace

const char* packetErrorName(PacketError e) {
  switch (e) {
    case PacketError::kNone:
      return "ok";
    case PacketError::kTruncated:
      return "truncated";
    case PacketError::kOversized:
      return "oversized";
    case PacketError::kBadMagic:
      return "magic";
    case PacketError::kUnsupportedVersion:
      return "version";
    case PacketError::kBadCrc:
      return "crc";
    case PacketError::kBadField:
      return "field";
  }
  return "unknown";
}

Packet encodePacket(const OperatorSample& s) {
  Packet p{};
  std::memcpy(p.data(), kMagic, 4);
  put(p.data() + 4, kPacketVersion, 2);
  put(p.data() + 8, s.sequence, 4);
  put(p.data() + 12, s.sender_time_ns, 8);
  p[20] = 2;
  for (int c = 0; c < 2; ++c) {
    uint8_t* q = p.data() + kControllerOffset + kControllerSize * c;
    const ControllerSample& cs = s.controllers[c];
    q[0] = cs.tracking_valid ? 1 : 0;
    put(q + 4, cs.buttons, 4);
    for (int i = 0; i < 3; ++i) putDouble(q + 8 + 8 * i, cs.position[i]);
    for (int i = 0; i < 4; ++i) putDouble(q + 32 + 8 * i, cs.orientation[i]);
  }
  put(p.data() + kCrcOffset, crc32(p.data(), kCrcOffset), 4);
  return p;
}

PacketError decodePacket(const uint8_t* d, size_t size, OperatorSample* out) {
  // The magic and version first: a packet of another kind or version is named as such whatever its size.
  if (size < 4) return PacketError::kTruncated;
  if (std::memcmp(d, kMagic, 4) != 0) return PacketError::kBadMagic;
  if (size < 6) return PacketError::kTruncated;
  if (get(d + 4, 2) != kPacketVersion) return PacketError::kUnsupportedVersion;
  if (size < kPacketSize) return PacketError::kTruncated;
  if (size > kPacketSize) return PacketError::kOversized;
  if (get(d + kCrcOffset, 4) != crc32(d, kCrcOffset)) return PacketError::kBadCrc;
  if (get(d + 6, 2) != 0 || d[20] != 2 || d[21] != 0 || d[22] != 0 || d[23] != 0)
    return PacketError::kBadField;
  OperatorSample s;
  s.sequence = static_cast<uint32_t>(get(d + 8, 4));
  s.sender_time_ns = get(d + 12, 8);
  for (int c = 0; c < 2; ++c) {
    const uint8_t* q = d + kControllerOffset + kControllerSize * c;
    if (q[0] > 1 || q[1] != 0 || q[2] != 0 || q[3] != 0) return PacketError::kBadField;
    ControllerSample& cs = s.controllers[c];
    cs.tracking_valid = q[0] == 1;
    cs.buttons = static_cast<uint32_t>(get(q + 4, 4));
    for (int i = 0; i < 3; ++i) cs.position[i] = getDouble(q + 8 + 8 * i);
    for (int i = 0; i < 4; ++i) cs.orientation[i] = getDouble(q + 32 + 8 * i);
  }
  *out = s;
  return PacketError::kNone;
}

PacketSequence::Verdict PacketSequence::check(uint32_t sequence, double now_s) {
  if (started_ && now_s - last_at_s_ < restart_after_s_) {
    // Serial-number arithmetic: the difference as a signed 32-bit number survives the wrap-around.
    const auto ahead = static_cast<int32_t>(sequence - last_);
    if (ahead == 0) return Verdict::kDuplicate;
    if (ahead < 0) return Verdict::kOutOfOrder;
    gaps_ += static_cast<uint64_t>(ahead - 1);
  }
  started_ = true;
  last_ = sequence;
  last_at_s_ = now_s;
  return Verdict::kAccept;
}

}  // namespace vpsc::input
