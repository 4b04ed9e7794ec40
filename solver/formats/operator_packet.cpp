#include "operator_packet.hpp"

#include <cstdio>
#include <cstring>

#include "vpsc/crc32.hpp"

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

PacketError decodePacket(const uint8_t* d, size_t size, OperatorSample* out, std::string* why) {
  // The magic and version first: a packet of another kind or version is named as such whatever its size.
  if (size < 4) return PacketError::kTruncated;
  if (std::memcmp(d, kMagic, 4) != 0) return PacketError::kBadMagic;
  if (size < 6) return PacketError::kTruncated;
  if (get(d + 4, 2) != kPacketVersion) return PacketError::kUnsupportedVersion;
  if (size < kPacketSize) return PacketError::kTruncated;
  if (size > kPacketSize) return PacketError::kOversized;
  if (get(d + kCrcOffset, 4) != crc32(d, kCrcOffset)) return PacketError::kBadCrc;
  // controller: -1 for a field of the header. The text is made only for a refused packet.
  auto badField = [&](size_t offset, int controller, const char* field, uint64_t value, const char* valid) {
    if (why) {
      char text[240];
      std::snprintf(text, sizeof text, "offset %zu, %s%s = 0x%llX: %s", offset,
                    controller < 0    ? ""
                    : controller == 0 ? "controller 0 (right) "
                                      : "controller 1 (left) ",
                    field, static_cast<unsigned long long>(value), valid);
      *why = text;
    }
    return PacketError::kBadField;
  };
  if (get(d + 6, 2) != 0) return badField(6, -1, "flags", get(d + 6, 2), "reserved, must be 0");
  if (d[20] != 2) return badField(20, -1, "controller count", d[20], "must be 2");
  if (get(d + 21, 3) != 0) return badField(21, -1, "reserved bytes", get(d + 21, 3), "must be 0");
  OperatorSample s;
  s.sequence = static_cast<uint32_t>(get(d + 8, 4));
  s.sender_time_ns = get(d + 12, 8);
  for (int c = 0; c < 2; ++c) {
    const size_t at = kControllerOffset + kControllerSize * c;
    const uint8_t* q = d + at;
    if (q[0] > 1) return badField(at, c, "tracking valid", q[0], "must be 0 or 1");
    if (get(q + 1, 3) != 0) return badField(at + 1, c, "reserved bytes", get(q + 1, 3), "must be 0");
    const auto buttons = static_cast<uint32_t>(get(q + 4, 4));
    if (buttons & ~kDefinedButtons) {
      return badField(at + 4, c, "buttons", buttons,
                      "bits 3-31 are reserved and must be 0 (bit 0 clutch, 1 nudge, 2 exploration)");
    }
    ControllerSample& cs = s.controllers[c];
    cs.tracking_valid = q[0] == 1;
    cs.buttons = buttons;
    for (int i = 0; i < 3; ++i) cs.position[i] = getDouble(q + 8 + 8 * i);
    for (int i = 0; i < 4; ++i) cs.orientation[i] = getDouble(q + 32 + 8 * i);
  }
  *out = s;
  return PacketError::kNone;
}

PacketSequence::Verdict PacketSequence::check(uint32_t sequence, double now_s) {
  if (!started_ || now_s - last_at_s_ >= restart_after_s_) return startStream(sequence, now_s);
  // Serial-number arithmetic: the difference as a signed 32-bit number survives the wrap-around.
  const auto ahead = static_cast<int32_t>(sequence - last_);
  if (ahead >= 1 && ahead <= kLargestPlausibleGap) {
    gaps_ += static_cast<uint64_t>(ahead - 1);
    last_ = sequence;
    last_at_s_ = now_s;
    candidate_count_ = 0;
    return Verdict::kAccept;
  }
  // A repeat or a late packet of the stream in progress (duplicated or reordered in transit): never the start
  // of a new stream -- a burst of 3 of them would otherwise be forwarded again, out of order -- and no break
  // of a new stream's run of candidates either. A sender restarted just behind is taken up after
  // restart_after_s.
  if (ahead == 0) return Verdict::kDuplicate;
  if (ahead < 0 && ahead >= -kLargestPlausibleGap) return Verdict::kOutOfOrder;
  // A jump: not the stream in progress -- but perhaps the start of a restarted sender's new one.
  const bool follows_on = candidate_count_ > 0 && sequence == candidate_last_ + 1;
  candidate_count_ = follows_on ? candidate_count_ + 1 : 1;
  candidate_last_ = sequence;
  if (candidate_count_ >= kPacketsConfirmingNewStream) return startStream(sequence, now_s);
  return Verdict::kJump;
}

PacketSequence::Verdict PacketSequence::startStream(uint32_t sequence, double now_s) {
  started_ = true;
  last_ = sequence;
  last_at_s_ = now_s;
  candidate_count_ = 0;
  return Verdict::kAccept;
}

}  // namespace vpsc::input
