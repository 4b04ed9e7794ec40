// The sender's clock as seen from a stream of its packets (vpsc-input-bridge's status, vpsc-bench-latency):
// how far the receiver's wall clock is ahead of the sender's, as far as the stream itself can tell. Portable
// C++17, header-only (the input side's Windows build takes it as it is), no clock read inside.
//
// With theta = receiver's clock - sender's clock and d >= 0 a packet's one-way delay, a packet's
// (receive wall time - sender time) is theta + d. The least of it over a window is theta + d_min: an UPPER
// BOUND on the offset theta, above it by the window's quickest one-way delay (on the loopback, one clock:
// theta = 0 and the bound is d_min itself; on a LAN d_min is of the order of 0.1 ms). What it gives exactly:
// a packet's (receive - sender) minus the bound is that packet's delay above the window's quickest, whatever
// the two clocks' offset -- while theta holds still over the window (a step of either clock shows within one
// window; drift of a few ppm is microseconds per window). What it cannot give: the absolute one-way delay
// across hosts, which needs synchronised clocks (PTP, or NTP to within the delay).
//
// For latency figures and status text only: never a timeout or any decision (those use the receiver's own
// clock, docs/architecture.md#clocks-and-stamps).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace vpsc::input {

class SenderClockOffset {
 public:
  /// The window is kept as kBuckets slices of window_s / kBuckets, each holding its least value, so memory is
  /// fixed whatever the packet rate and the estimate covers the last window_s to within one slice (between
  /// (kBuckets - 1) / kBuckets and all of window_s).
  static constexpr int kBuckets = 10;

  /// window_s in [0.1, 3600] s; anything else (NaN too) is std::invalid_argument naming the value.
  explicit SenderClockOffset(double window_s) : window_s_(window_s) {
    if (!(window_s >= 0.1 && window_s <= 3600.0)) {
      throw std::invalid_argument("SenderClockOffset: window_s must be in [0.1, 3600] s, got " +
                                  std::to_string(window_s));
    }
    slice_s_ = window_s / kBuckets;
  }

  double windowS() const { return window_s_; }

  /// One packet: `sender_time_ns` as the packet carries it (ns since the Unix epoch on the sender's clock;
  /// values above 2^63 - 1 count as 2^63 - 1), `receive_wall_ns` the receiver's wall clock when it arrived
  /// (ns since the Unix epoch), `now_s` the receiver's monotonic clock then (the window's clock: a step of the
  /// wall clock must not empty or stretch the window). now_s must not be before the previous add()'s (std::invalid_argument).
  void add(uint64_t sender_time_ns, int64_t receive_wall_ns, double now_s) {
    checkTime(now_s);
    last_add_s_ = now_s;
    // Both terms within int64 (sender clamped to [0, 2^63 - 1], receive_wall_ns a wall time): no overflow
    // for any receive time in [-2^62, 2^62] (year 1823 to 2116).
    constexpr uint64_t kMaxSender = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
    const int64_t sender_ns = static_cast<int64_t>(std::min(sender_time_ns, kMaxSender));
    const int64_t clamped_receive = std::clamp<int64_t>(receive_wall_ns, -(int64_t{1} << 62), int64_t{1} << 62);
    const int64_t difference_ns = clamped_receive - sender_ns;
    const int64_t slice = sliceOf(now_s);
    Bucket& b = buckets_[static_cast<size_t>(((slice % kBuckets) + kBuckets) % kBuckets)];
    if (!b.used || b.slice != slice) {
      b = {true, slice, difference_ns};
    } else {
      b.least_ns = std::min(b.least_ns, difference_ns);
    }
    ++packets_;
  }

  /// theta + d_min, ns: the least (receive - sender) of the packets added in the last window_s before now_s
  /// (to within a slice); nullopt when there were none in it. now_s must not be before the last add().
  std::optional<int64_t> upperBoundNs(double now_s) const {
    checkTime(now_s);
    const int64_t current = sliceOf(now_s);
    std::optional<int64_t> least;
    for (const Bucket& b : buckets_) {
      if (!b.used || b.slice <= current - kBuckets) continue;  // older than the window
      least = least ? std::min(*least, b.least_ns) : b.least_ns;
    }
    return least;
  }

  /// A packet's delay above the window's quickest, ns: (receive - sender) - upperBoundNs(now_s); nullopt
  /// without a bound. Exact across hosts while the clocks' offset holds still (see the top of this file).
  std::optional<int64_t> delayAboveQuickestNs(uint64_t sender_time_ns, int64_t receive_wall_ns,
                                              double now_s) const {
    const std::optional<int64_t> bound = upperBoundNs(now_s);
    if (!bound) return std::nullopt;
    constexpr uint64_t kMaxSender = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
    const int64_t sender_ns = static_cast<int64_t>(std::min(sender_time_ns, kMaxSender));
    const int64_t clamped_receive = std::clamp<int64_t>(receive_wall_ns, -(int64_t{1} << 62), int64_t{1} << 62);
    return (clamped_receive - sender_ns) - *bound;
  }

  /// Packets added since construction or reset().
  uint64_t packets() const { return packets_; }

  /// Forget every packet: for another sender (another host's clock).
  void reset() {
    buckets_ = {};
    packets_ = 0;
  }

 private:
  struct Bucket {
    bool used = false;
    int64_t slice = 0;     ///< floor(now_s / slice_s_) of the packets it holds
    int64_t least_ns = 0;  ///< their least (receive - sender)
  };

  int64_t sliceOf(double now_s) const { return static_cast<int64_t>(std::floor(now_s / slice_s_)); }

  void checkTime(double now_s) const {
    if (!std::isfinite(now_s) || std::fabs(now_s) > 1e15) {
      throw std::invalid_argument("SenderClockOffset: now_s must be a finite time within 1e15 s, got " +
                                  std::to_string(now_s));
    }
    if (last_add_s_ && now_s < *last_add_s_) {
      throw std::invalid_argument("SenderClockOffset: now_s " + std::to_string(now_s) +
                                  " s is before the last packet's " + std::to_string(*last_add_s_) +
                                  " s (it is a monotonic clock)");
    }
  }

  double window_s_, slice_s_ = 0.0;
  std::array<Bucket, kBuckets> buckets_{};
  uint64_t packets_ = 0;
  std::optional<double> last_add_s_;  ///< the last add()'s now_s: no time may be before it
};

}  // namespace vpsc::input
