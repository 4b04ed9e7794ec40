// The operator-input UDP packet (components/input): the format, the sequence rules, and a seeded random
// corpus of damaged and random datagrams (the bridge must never crash or accept garbage).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "crc32.hpp"
#include "operator_packet.hpp"
#include "udp.hpp"

using namespace vpsc::input;

namespace {

OperatorSample example() {
  OperatorSample s;
  s.sequence = 0xA1B2C3D4u;
  s.sender_time_ns = 1797219135324393934ull;
  s.controllers[0] = {true, 1u, {0.2, 1.0, -0.3}, {0.0, 0.0, 0.0, 1.0}};
  s.controllers[1] = {false, 6u, {-0.2, 0.9, -0.25}, {0.5, 0.5, 0.5, 0.5}};
  return s;
}

bool same(const OperatorSample& a, const OperatorSample& b) {
  if (a.sequence != b.sequence || a.sender_time_ns != b.sender_time_ns) return false;
  for (int c = 0; c < 2; ++c) {
    const ControllerSample &x = a.controllers[c], &y = b.controllers[c];
    if (x.tracking_valid != y.tracking_valid || x.buttons != y.buttons) return false;
    if (std::memcmp(x.position, y.position, sizeof x.position) ||
        std::memcmp(x.orientation, y.orientation, sizeof x.orientation))
      return false;
  }
  return true;
}

}  // namespace

TEST(OperatorPacket, LayoutIsTheDocumentedOne) {
  const Packet p = encodePacket(example());
  ASSERT_EQ(p.size(), 156u);
  EXPECT_EQ(std::memcmp(p.data(), "VPIN", 4), 0);
  EXPECT_EQ(p[4], 1);  // version 1, little-endian
  EXPECT_EQ(p[5], 0);
  EXPECT_EQ(p[8], 0xD4);  // sequence, little-endian
  EXPECT_EQ(p[11], 0xA1);
  EXPECT_EQ(p[20], 2);  // controllers
  EXPECT_EQ(p[24], 1);  // right: tracked
  EXPECT_EQ(p[28], 1);  // right: clutch
  EXPECT_EQ(p[24 + 64], 0);
  EXPECT_EQ(p[28 + 64], 6);
  double x;
  std::memcpy(&x, p.data() + 24 + 8, 8);  // right position x (a little-endian host)
  EXPECT_EQ(x, 0.2);
  std::memcpy(&x, p.data() + 24 + 64 + 32 + 24, 8);  // left orientation w
  EXPECT_EQ(x, 0.5);
  const uint32_t crc = vpsc::crc32(p.data(), 152);
  EXPECT_EQ(p[152] | p[153] << 8 | p[154] << 16 | uint32_t(p[155]) << 24, crc);
}

TEST(OperatorPacket, RoundTripsAndNamesEachKindOfDamage) {
  const Packet p = encodePacket(example());
  OperatorSample out;
  ASSERT_EQ(decodePacket(p.data(), p.size(), &out), PacketError::kNone);
  EXPECT_TRUE(same(out, example()));
  EXPECT_EQ(decodePacket(p.data(), 155, &out), PacketError::kTruncated);
  EXPECT_EQ(decodePacket(p.data(), 0, &out), PacketError::kTruncated);
  std::vector<uint8_t> longer(p.begin(), p.end());
  longer.push_back(0);
  EXPECT_EQ(decodePacket(longer.data(), longer.size(), &out), PacketError::kOversized);
  Packet q = p;
  q[1] = 'X';
  EXPECT_EQ(decodePacket(q.data(), q.size(), &out), PacketError::kBadMagic);
  q = p;
  q[4] = 2;
  EXPECT_EQ(decodePacket(q.data(), q.size(), &out), PacketError::kUnsupportedVersion);
  EXPECT_EQ(decodePacket(q.data(), 10, &out), PacketError::kUnsupportedVersion);  // named whatever its size
  q = p;
  q[100] ^= 1;
  EXPECT_EQ(decodePacket(q.data(), q.size(), &out), PacketError::kBadCrc);
  // NaN and non-unit poses are not the packet's business: they pass (the mapper holds for them).
  OperatorSample s = example();
  s.controllers[0].position[0] = std::nan("");
  s.controllers[1].orientation[3] = 7.0;
  const Packet n = encodePacket(s);
  ASSERT_EQ(decodePacket(n.data(), n.size(), &out), PacketError::kNone);
  EXPECT_TRUE(std::isnan(out.controllers[0].position[0]));
}

TEST(OperatorPacket, SequenceRulesSurviveWrapAndRestart) {
  PacketSequence seq(1.0);
  using V = PacketSequence::Verdict;
  EXPECT_EQ(seq.check(0xFFFFFFFEu, 0.0), V::kAccept);
  EXPECT_EQ(seq.check(0xFFFFFFFFu, 0.01), V::kAccept);
  EXPECT_EQ(seq.check(0u, 0.02), V::kAccept);  // wrapped
  EXPECT_EQ(seq.check(0u, 0.03), V::kDuplicate);
  EXPECT_EQ(seq.check(0xFFFFFFFFu, 0.04), V::kOutOfOrder);
  EXPECT_EQ(seq.check(5u, 0.05), V::kAccept);  // 4 lost
  EXPECT_EQ(seq.gaps(), 4u);
  EXPECT_EQ(seq.check(2u, 0.5), V::kOutOfOrder);
  EXPECT_EQ(seq.check(2u, 1.6), V::kAccept);  // silent > 1 s: a restarted sender may start anywhere
}

TEST(OperatorPacket, RandomAndDamagedDatagramsAreNeverAccepted) {
  // A seeded corpus: random datagrams of every size, and valid packets with random bytes changed, cut or
  // extended. Only an intact packet decodes, and what decodes re-encodes to the same bytes.
  std::mt19937 rng(2026);
  const Packet valid = encodePacket(example());
  long accepted = 0, damaged_accepted = 0;
  for (int i = 0; i < 200000; ++i) {
    std::vector<uint8_t> d;
    const int kind = i % 4;
    if (kind == 0) {
      d.resize(rng() % 400);
      for (auto& b : d) b = static_cast<uint8_t>(rng());
    } else {
      d.assign(valid.begin(), valid.end());
      if (kind == 1) {
        const int flips = 1 + static_cast<int>(rng() % 4);
        for (int k = 0; k < flips; ++k) d[rng() % d.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
      } else if (kind == 2) {
        d.resize(rng() % d.size());
      } else {
        d.resize(d.size() + 1 + rng() % 64, static_cast<uint8_t>(rng()));
      }
    }
    // Two flips of one byte can cancel out: an intact packet is not damaged.
    const bool intact = d.size() == valid.size() && std::memcmp(d.data(), valid.data(), valid.size()) == 0;
    OperatorSample out;
    if (!intact && decodePacket(d.data(), d.size(), &out) == PacketError::kNone) {
      ++accepted;
      const Packet again = encodePacket(out);
      ASSERT_EQ(std::memcmp(again.data(), d.data(), again.size()), 0);
      if (kind != 0) ++damaged_accepted;
    }
  }
  EXPECT_EQ(accepted, 0) << "a random or damaged datagram passed as a packet";
  EXPECT_EQ(damaged_accepted, 0);
}

TEST(OperatorPacket, HostPortParsing) {
  std::string host;
  uint16_t port = 0;
  parseHostPort("10.0.0.2:7870", "--to", &host, &port);
  EXPECT_EQ(host, "10.0.0.2");
  EXPECT_EQ(port, 7870);
  EXPECT_THROW(parseHostPort("10.0.0.2", "--to", &host, &port), std::invalid_argument);
  EXPECT_THROW(parseHostPort("h:0", "--to", &host, &port), std::invalid_argument);
  EXPECT_THROW(parseHostPort("h:70000", "--to", &host, &port), std::invalid_argument);
  EXPECT_THROW(parseHostPort(":7870", "--to", &host, &port), std::invalid_argument);
}
