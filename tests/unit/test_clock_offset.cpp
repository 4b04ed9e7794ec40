// input::SenderClockOffset (solver/formats/clock_offset.hpp): the least (receive - sender) over a sliding
// window is the clocks' offset plus the window's quickest one-way delay, and a packet's value minus it is
// that packet's delay above the quickest whatever the offset. Streams made here with known offsets and
// seeded random delays; the window on its own monotonic clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "clock_offset.hpp"

using vpsc::input::SenderClockOffset;

namespace {

constexpr int64_t kMs = 1000000;
constexpr int64_t kWall0 = 1797219135000000000;  // the receiver's wall clock at now_s = 0 (2026-12)

struct Packet {
  double now_s;       ///< receiver's monotonic clock at arrival
  int64_t delay_ns;   ///< its one-way delay
  uint64_t sender_ns; ///< what it carries
  int64_t receive_ns; ///< receiver's wall clock at arrival
};

/// `n` packets at `rate_hz` from a sender whose clock is `offset_ns` behind the receiver's (theta), each
/// delayed 0.2 ms + an exponential tail (mean 0.5 ms), seeded.
std::vector<Packet> stream(int n, double rate_hz, int64_t offset_ns, uint32_t seed, double start_s = 0.0) {
  std::mt19937 rng(seed);
  std::exponential_distribution<double> tail(1.0 / 0.5);  // ms
  std::vector<Packet> out;
  for (int i = 0; i < n; ++i) {
    const double now_s = start_s + i / rate_hz;
    const int64_t delay_ns = 200000 + static_cast<int64_t>(tail(rng) * kMs);
    const int64_t receive_ns = kWall0 + static_cast<int64_t>(now_s * 1e9);
    const int64_t send_receiver_clock = receive_ns - delay_ns;
    out.push_back({now_s, delay_ns, static_cast<uint64_t>(send_receiver_clock - offset_ns), receive_ns});
  }
  return out;
}

TEST(SenderClockOffset, IsTheOffsetPlusTheQuickestDelayAndGivesEachDelayAboveIt) {
  // theta = +5 s (the sender's clock behind), -3.2 s (ahead) and 0 (one clock, the loopback).
  for (const int64_t theta : {int64_t{5000} * kMs, int64_t{-3200} * kMs, int64_t{0}}) {
    SenderClockOffset o(10.0);
    EXPECT_FALSE(o.upperBoundNs(0.0)) << "no packet, no bound";
    const std::vector<Packet> ps = stream(800, 90.0, theta, 7);  // 8.9 s: all within one window
    for (const Packet& p : ps) o.add(p.sender_ns, p.receive_ns, p.now_s);
    const double end_s = ps.back().now_s;
    const int64_t d_min =
        std::min_element(ps.begin(), ps.end(), [](auto& a, auto& b) { return a.delay_ns < b.delay_ns; })->delay_ns;
    ASSERT_TRUE(o.upperBoundNs(end_s));
    EXPECT_EQ(*o.upperBoundNs(end_s), theta + d_min) << "theta " << theta;
    EXPECT_GE(*o.upperBoundNs(end_s), theta) << "an upper bound on the offset";
    for (const Packet& p : ps) {
      EXPECT_EQ(*o.delayAboveQuickestNs(p.sender_ns, p.receive_ns, end_s), p.delay_ns - d_min);
    }
    EXPECT_EQ(o.packets(), 800u);
  }
}

TEST(SenderClockOffset, ForgetsPacketsOlderThanTheWindowToWithinASlice) {
  // A 10 s window in slices of 1 s. One very quick packet at 1.5 s (delay 0), then slow ones (delay 2 ms)
  // every 0.1 s from 1.6 s to 12.0 s.
  SenderClockOffset o(10.0);
  const int64_t theta = 1000 * kMs;
  auto add = [&](double now_s, int64_t delay_ns) {
    const int64_t receive = kWall0 + static_cast<int64_t>(now_s * 1e9);
    o.add(static_cast<uint64_t>(receive - delay_ns - theta), receive, now_s);
  };
  add(1.5, 0);
  for (int i = 16; i <= 120; ++i) {
    const double now_s = i / 10.0;
    add(now_s, 2 * kMs);
    // Up to 9 s old it is in the window; 9-10 s old, in it or not (its slice's turn); older, never.
    if (i <= 105) {
      EXPECT_EQ(*o.upperBoundNs(now_s), theta) << "at " << now_s << " s the quick packet is in the window";
    }
    if (i >= 115) {
      EXPECT_EQ(*o.upperBoundNs(now_s), theta + 2 * kMs) << "at " << now_s << " s it is forgotten";
    }
  }
  // With nothing more, the window empties: no bound rather than an old one.
  EXPECT_TRUE(o.upperBoundNs(20.9)) << "the last packet, at 12.0 s, is 8.9 s old";
  EXPECT_FALSE(o.upperBoundNs(22.1)) << "every packet is more than 10 s old";
}

TEST(SenderClockOffset, FollowsAStepOfTheSendersClockWithinAWindow) {
  // NTP steps the input PC's clock 40 ms back at 20 s: receive - send grows by 40 ms. Until the old values
  // leave the window the bound stays the old one (an upper bound only for the old clock); a window later it
  // is the new offset + the quickest delay.
  SenderClockOffset o(5.0);
  std::vector<Packet> before = stream(1800, 90.0, 0, 11, 0.0);  // 0-20 s
  std::vector<Packet> after = stream(1800, 90.0, 40 * kMs, 12, 20.0);  // 20-40 s
  for (const Packet& p : before) o.add(p.sender_ns, p.receive_ns, p.now_s);
  const int64_t old_bound = *o.upperBoundNs(before.back().now_s);
  EXPECT_LT(old_bound, 1 * kMs);
  const double end_s = after.back().now_s;
  // The window covers the last 4.5-5 s (a tenth of it is the slice): the quickest of the last 4.5 s is in it,
  // and nothing older than 5 s.
  int64_t d_min_last_4_5 = std::numeric_limits<int64_t>::max(), d_min_last_5 = d_min_last_4_5;
  for (const Packet& p : after) {
    o.add(p.sender_ns, p.receive_ns, p.now_s);
    if (p.now_s >= end_s - 4.5) d_min_last_4_5 = std::min(d_min_last_4_5, p.delay_ns);
    if (p.now_s > end_s - 5.0) d_min_last_5 = std::min(d_min_last_5, p.delay_ns);
    if (p.now_s < 24.0) {
      EXPECT_LT(*o.upperBoundNs(p.now_s), 1 * kMs) << p.now_s;
    }
  }
  const int64_t new_bound = *o.upperBoundNs(end_s);
  EXPECT_GE(new_bound, 40 * kMs + d_min_last_5);
  EXPECT_LE(new_bound, 40 * kMs + d_min_last_4_5);
}

TEST(SenderClockOffset, ResetForgetsTheSender) {
  SenderClockOffset o(10.0);
  o.add(static_cast<uint64_t>(kWall0), kWall0 + 3 * kMs, 1.0);
  EXPECT_EQ(*o.upperBoundNs(1.0), 3 * kMs);
  o.reset();
  EXPECT_FALSE(o.upperBoundNs(1.0));
  EXPECT_EQ(o.packets(), 0u);
  o.add(static_cast<uint64_t>(kWall0), kWall0 + 7 * kMs, 1.5);
  EXPECT_EQ(*o.upperBoundNs(1.5), 7 * kMs) << "another host's clock, not the least of both";
}

TEST(SenderClockOffset, AnySenderTimeIsTakenWithoutOverflow) {
  // A sender's time is any 64-bit value (its clock, its bug): 0, the largest, 2^63 and above count as 2^63 - 1.
  SenderClockOffset o(10.0);
  o.add(std::numeric_limits<uint64_t>::max(), kWall0, 1.0);
  const int64_t expect = kWall0 - std::numeric_limits<int64_t>::max();
  EXPECT_EQ(*o.upperBoundNs(1.0), expect);
  o.add(uint64_t{1} << 63, kWall0, 1.0);
  EXPECT_EQ(*o.upperBoundNs(1.0), expect);
  SenderClockOffset zero(10.0);
  zero.add(0, kWall0, 1.0);
  EXPECT_EQ(*zero.upperBoundNs(1.0), kWall0);
}

TEST(SenderClockOffset, RefusesABadWindowAndATimeGoingBack) {
  for (const double w : {0.0, 0.05, 3601.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      SenderClockOffset o(w);
      ADD_FAILURE() << "window " << w << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("window_s must be in [0.1, 3600] s"), std::string::npos) << e.what();
    }
  }
  SenderClockOffset o(10.0);
  o.add(1, 2, 5.0);
  try {
    o.add(1, 2, 4.0);
    ADD_FAILURE() << "a time before the last packet's accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("before the last packet's"), std::string::npos) << e.what();
  }
  EXPECT_THROW(o.upperBoundNs(4.9), std::invalid_argument);
  EXPECT_THROW(o.add(1, 2, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

}  // namespace
