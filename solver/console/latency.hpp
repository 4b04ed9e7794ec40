// The console's figures over a sliding window: the end-to-end latency (an operator packet's receipt by the
// console -> the safe joint command carrying that input's stamp, seen by the console) and event rates (the
// camera's frames). DDS-free, no clock read: every call is given `now_s`, the caller's monotonic clock (s),
// never going back (a smaller value is taken as the largest seen so far). Memory is bounded whatever the
// traffic. NOT thread-safe (one thread at a time, e.g. under the node's mutex).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <unordered_map>

namespace vpsc::console {

/// The window of every figure here, s.
inline constexpr double kLatencyWindowS = 5.0;

/// Latency samples (s) of the last window_s (default 5 s) and their median, p99 and count.
class LatencySeries {
 public:
  /// What summary() gives: medians and p99 by the nearest rank (vpsc::percentile), ms.
  struct Summary {
    double median_ms = 0.0;
    double p99_ms = 0.0;
    size_t samples = 0;
  };
  /// The most samples kept: at 1 kHz for 5 s. More within the window drop the oldest (the figures then cover
  /// less than the window).
  static constexpr size_t kMaxSamples = 5000;

  /// Throws std::invalid_argument when window_s is not finite and > 0.
  explicit LatencySeries(double window_s = kLatencyWindowS);
  /// Adds a sample taken at `now_s`. A negative or non-finite latency is not a measurement and is ignored
  /// (returns false).
  bool add(double latency_s, double now_s);
  /// The samples taken in (now_s - window_s, now_s]; nullopt when there is none. Does not change the series
  /// (older samples are dropped by add()).
  std::optional<Summary> summary(double now_s) const;
  size_t size() const { return samples_.size(); }  ///< kept, including any already older than the window

 private:
  struct Sample {
    double at_s;
    double latency_s;
  };
  void dropOlderThan(double now_s);
  double window_s_;
  double latest_s_ = -1e300;
  std::deque<Sample> samples_;  // oldest first
};

/// The stamps (ns since the Unix epoch, the stamp the console put on each published vpsc/operator_input
/// sample) of the last window_s with the console's monotonic time of the packet's receipt. A safe joint
/// command whose source_stamp is one of them gives one latency: the first such command only (the entry is
/// then removed: the other arm's command or the next cycles with the same source_stamp are not new samples).
class SourceStampTracker {
 public:
  /// The most stamps kept: 4 s at 1 kHz, well beyond the console's packet rate limit (default 250 Hz: 1250
  /// in 5 s). More drop the oldest.
  static constexpr size_t kMaxStamps = 4096;

  /// Throws std::invalid_argument when window_s is not finite and > 0.
  explicit SourceStampTracker(double window_s = kLatencyWindowS);
  /// Records a published input's stamp, received at `now_s`. A stamp already recorded keeps its first time.
  void record(int64_t stamp_ns, double now_s);
  /// A command with `source_stamp_ns`, seen at `now_s`: the latency (s) from that input's receipt when the
  /// stamp is recorded and younger than window_s (the entry is removed), else nullopt.
  std::optional<double> match(int64_t source_stamp_ns, double now_s);
  size_t size() const { return order_.size(); }

 private:
  void dropOlderThan(double now_s);
  double window_s_;
  double latest_s_ = -1e300;
  std::deque<std::pair<int64_t, double>> order_;  // (stamp, received_s) in the order recorded
  std::unordered_map<int64_t, double> by_stamp_;  // the entries of order_ not matched yet
};

/// Events per second (camera frames) over the last window_s (default 2 s): (n - 1) / (newest - oldest) of
/// the n events in the window. A stream that stops keeps its last rate until its events leave the window
/// (its age says it stopped).
class EventRate {
 public:
  /// The most events kept in the window (a faster stream is reported as at least kMaxEvents / window_s).
  static constexpr size_t kMaxEvents = 2000;
  /// Throws std::invalid_argument when window_s is not finite and > 0.
  explicit EventRate(double window_s = 2.0);
  void add(double now_s);
  /// Hz; 0 with fewer than 2 events in the window (or all at one instant).
  double rateHz(double now_s) const;

 private:
  double window_s_;
  double latest_s_ = -1e300;
  std::deque<double> at_s_;
};

}  // namespace vpsc::console
