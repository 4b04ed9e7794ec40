// The operator-input UDP packet (components/input): the format, the sequence rules, and a seeded random
// corpus of damaged and random datagrams (the bridge must never crash or accept garbage).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iterator>
#include <random>

#include "vpsc/crc32.hpp"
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
  // Button bits 3-31 are reserved: refused like the other reserved fields, in either controller.
  for (int c = 0; c < 2; ++c) {
    for (uint32_t reserved : {1u << 3, 1u << 31}) {
      OperatorSample r = example();
      r.controllers[c].buttons |= reserved;
      const Packet b = encodePacket(r);
      EXPECT_EQ(decodePacket(b.data(), b.size(), &out), PacketError::kBadField) << c << " " << reserved;
    }
  }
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

TEST(OperatorPacket, AFarJumpNeverLocksOutTheStreamInProgressNorCountsAsLostPackets) {
  // One valid packet 2^31 - 1 ahead of the stream (a stale packet of an earlier run, another program on the
  // port): the operator's stream goes on, and the jump is not 2^31 - 2 lost packets.
  PacketSequence seq(1.0);
  using V = PacketSequence::Verdict;
  double t = 0.0;
  for (uint32_t s = 100; s < 110; ++s) ASSERT_EQ(seq.check(s, t += 0.011), V::kAccept) << s;
  EXPECT_EQ(seq.check(109u + 0x7FFFFFFFu, t += 0.001), V::kJump);
  int accepted = 0;
  for (uint32_t s = 110; s < 200; ++s) accepted += seq.check(s, t += 0.011) == V::kAccept;
  EXPECT_EQ(accepted, 90) << "the stream in progress was locked out";
  EXPECT_EQ(seq.gaps(), 0u);
  // The bound of a plausible gap: at most kLargestPlausibleGap ahead continues the stream, one more is a
  // jump; behind, the same distance is out of order, one more a jump.
  const uint32_t last = 199, most = PacketSequence::kLargestPlausibleGap;
  EXPECT_EQ(seq.check(last + most + 1, t += 0.011), V::kJump);
  EXPECT_EQ(seq.check(last - most - 1, t += 0.011), V::kJump);
  EXPECT_EQ(seq.check(last - most, t += 0.011), V::kOutOfOrder);
  EXPECT_EQ(seq.check(last + most, t += 0.011), V::kAccept);
  EXPECT_EQ(seq.gaps(), most - 1);
}

TEST(OperatorPacket, ASenderRestartedAtAnotherNumberIsTakenUpOnceConfirmed) {
  // A sender restarted within restart_after_s at another number: a new stream once
  // kPacketsConfirmingNewStream packets follow on from each other, without waiting for restart_after_s of
  // silence, and no gap counted -- if it starts far from the last number (a jump).
  static_assert(PacketSequence::kPacketsConfirmingNewStream == 3, "the sequences below confirm with 3");
  using V = PacketSequence::Verdict;
  PacketSequence seq(1.0);
  double t = 0.0;
  for (uint32_t s = 5000; s < 5010; ++s) ASSERT_EQ(seq.check(s, t += 0.011), V::kAccept) << s;
  EXPECT_EQ(seq.check(7u, t += 0.011), V::kJump);
  EXPECT_EQ(seq.check(8u, t += 0.011), V::kJump);
  EXPECT_EQ(seq.check(9u, t += 0.011), V::kAccept);
  EXPECT_EQ(seq.check(10u, t += 0.011), V::kAccept);
  EXPECT_EQ(seq.check(5010u, t += 0.011), V::kJump);  // the old stream is over
  EXPECT_EQ(seq.check(11u, t += 0.011), V::kAccept);
  EXPECT_EQ(seq.gaps(), 0u);

  // vpsc-input-send restarted at its default 0 after 900 packets: numbers just behind the last one look like
  // late packets of the stream in progress (which a reordered burst also is), so they are never taken for a
  // new stream; the restarted sender is taken up once restart_after_s has passed without an accepted packet.
  PacketSequence near(1.0);
  for (uint32_t s = 0; s < 900; ++s) ASSERT_EQ(near.check(s, t += 0.011), V::kAccept) << s;
  const double last_accepted_s = t;
  EXPECT_EQ(near.check(0u, t += 0.011), V::kOutOfOrder);
  EXPECT_EQ(near.check(1u, t += 0.011), V::kOutOfOrder);
  EXPECT_EQ(near.check(2u, t += 0.011), V::kOutOfOrder);
  EXPECT_EQ(near.check(3u, t += 0.011), V::kOutOfOrder);
  EXPECT_EQ(near.check(4u, last_accepted_s + 1.05), V::kAccept);
  EXPECT_EQ(near.check(5u, last_accepted_s + 1.061), V::kAccept);
  EXPECT_EQ(near.gaps(), 0u);

  // A run broken by a repeat, a skip or a packet of the stream in progress starts counting again.
  PacketSequence broken(1.0);
  for (uint32_t s = 100; s < 110; ++s) ASSERT_EQ(broken.check(s, t += 0.011), V::kAccept) << s;
  EXPECT_EQ(broken.check(70000u, t += 0.011), V::kJump);
  EXPECT_EQ(broken.check(70000u, t += 0.011), V::kJump);  // a repeat: the run starts again at 70000
  EXPECT_EQ(broken.check(70001u, t += 0.011), V::kJump);
  EXPECT_EQ(broken.check(70003u, t += 0.011), V::kJump);  // a skip: again
  EXPECT_EQ(broken.check(70004u, t += 0.011), V::kJump);
  EXPECT_EQ(broken.check(110u, t += 0.011), V::kAccept);  // the stream in progress: again
  EXPECT_EQ(broken.check(70005u, t += 0.011), V::kJump);
  EXPECT_EQ(broken.check(70006u, t += 0.011), V::kJump);
  EXPECT_EQ(broken.check(70007u, t += 0.011), V::kAccept);
}

TEST(OperatorPacket, AReorderedBurstIsNeverTakenForANewStream) {
  // Arrival 1,2,3,7,8,4,5,6,9: 4, 5 and 6 were overtaken by 7 and 8 in transit. Three late packets with
  // consecutive numbers are not a restarted sender: none of them is forwarded after 8 (a stale pose out of
  // order), and the stream goes on at 9. Only the 3 numbers skipped when 7 was accepted count as gaps.
  using V = PacketSequence::Verdict;
  PacketSequence seq(1.0);
  const uint32_t arrival[] = {1, 2, 3, 7, 8, 4, 5, 6, 9};
  const V expected[] = {V::kAccept,     V::kAccept,     V::kAccept,     V::kAccept, V::kAccept,
                        V::kOutOfOrder, V::kOutOfOrder, V::kOutOfOrder, V::kAccept};
  double t = 0.0;
  for (size_t i = 0; i < std::size(arrival); ++i) {
    EXPECT_EQ(seq.check(arrival[i], t += 0.011), expected[i])
        << "packet " << arrival[i] << " (arrival " << i << ")";
  }
  EXPECT_EQ(seq.gaps(), 3u);
}

TEST(OperatorPacket, ADuplicatedBurstIsNeverTakenForANewStream) {
  // Arrival 5,6,7,8,6,7,8,9: 6, 7 and 8 delivered twice. The repeats are duplicates and out of order, never a
  // new stream: 8 is published once, and 9 continues the stream with no gap.
  using V = PacketSequence::Verdict;
  PacketSequence seq(1.0);
  const uint32_t arrival[] = {5, 6, 7, 8, 6, 7, 8, 9};
  const V expected[] = {V::kAccept,     V::kAccept,     V::kAccept,    V::kAccept,
                        V::kOutOfOrder, V::kOutOfOrder, V::kDuplicate, V::kAccept};
  double t = 0.0;
  int accepted_8 = 0;
  for (size_t i = 0; i < std::size(arrival); ++i) {
    const V verdict = seq.check(arrival[i], t += 0.011);
    EXPECT_EQ(verdict, expected[i]) << "packet " << arrival[i] << " (arrival " << i << ")";
    accepted_8 += arrival[i] == 8 && verdict == V::kAccept;
  }
  EXPECT_EQ(accepted_8, 1) << "packet 8 was published twice";
  EXPECT_EQ(seq.gaps(), 0u);
}

TEST(OperatorPacket, LatePacketsNeitherCountTowardsNorBreakANewStreamsConfirmation) {
  // A sender restarted far away while late packets of the old stream are still in transit: the late ones
  // are not candidates of the new stream, and they do not start its count again either.
  using V = PacketSequence::Verdict;
  PacketSequence seq(1.0);
  double t = 0.0;
  for (uint32_t s = 100; s < 110; ++s) ASSERT_EQ(seq.check(s, t += 0.011), V::kAccept) << s;
  EXPECT_EQ(seq.check(70000u, t += 0.011), V::kJump);
  EXPECT_EQ(seq.check(105u, t += 0.011), V::kOutOfOrder);
  EXPECT_EQ(seq.check(70001u, t += 0.011), V::kJump);
  EXPECT_EQ(seq.check(109u, t += 0.011), V::kDuplicate);
  EXPECT_EQ(seq.check(70002u, t += 0.011), V::kAccept);
  EXPECT_EQ(seq.check(70003u, t += 0.011), V::kAccept);
  EXPECT_EQ(seq.gaps(), 0u);
}

TEST(OperatorPacket, FarPacketsAmongTheStreamInProgressNeverTakeOver) {
  // Consecutive far numbers interleaved with the stream in progress (two senders on one address): the
  // stream in progress keeps going and the other never becomes the stream.
  PacketSequence seq(1.0);
  using V = PacketSequence::Verdict;
  double t = 0.0;
  int accepted = 0, far_accepted = 0;
  for (uint32_t i = 0; i < 100; ++i) {
    accepted += seq.check(1000u + i, t += 0.005) == V::kAccept;
    far_accepted += seq.check(2000000u + i, t += 0.005) == V::kAccept;
  }
  EXPECT_EQ(accepted, 100);
  EXPECT_EQ(far_accepted, 0);
  EXPECT_EQ(seq.gaps(), 0u);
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
