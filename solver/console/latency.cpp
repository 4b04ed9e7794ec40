// Sliding-window figures (latency.hpp).
#include "latency.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "vpsc/statistics.hpp"

namespace vpsc::console {

namespace {

double checkedWindow(double window_s, const char* who) {
  if (!std::isfinite(window_s) || window_s <= 0.0) {
    throw std::invalid_argument(std::string(who) + ": window_s " + std::to_string(window_s) +
                                ": expected a finite number of seconds > 0");
  }
  return window_s;
}

}  // namespace

// ---- LatencySeries ----

LatencySeries::LatencySeries(double window_s) : window_s_(checkedWindow(window_s, "LatencySeries")) {}

void LatencySeries::dropOlderThan(double now_s) {
  while (!samples_.empty() && samples_.front().at_s <= now_s - window_s_) samples_.pop_front();
}

bool LatencySeries::add(double latency_s, double now_s) {
  latest_s_ = std::max(latest_s_, now_s);
  dropOlderThan(latest_s_);
  if (!std::isfinite(latency_s) || latency_s < 0.0) return false;
  if (samples_.size() >= kMaxSamples) samples_.pop_front();
  samples_.push_back({latest_s_, latency_s});
  return true;
}

std::optional<LatencySeries::Summary> LatencySeries::summary(double now_s) const {
  const double now = std::max(latest_s_, now_s);
  std::vector<double> ms;
  ms.reserve(samples_.size());
  for (const Sample& s : samples_) {
    if (s.at_s > now - window_s_) ms.push_back(s.latency_s * 1e3);
  }
  if (ms.empty()) return std::nullopt;
  Summary out;
  out.samples = ms.size();
  out.median_ms = percentile(ms, 0.5, 0.0);
  out.p99_ms = percentile(std::move(ms), 0.99, 0.0);
  return out;
}

// ---- SourceStampTracker ----

SourceStampTracker::SourceStampTracker(double window_s)
    : window_s_(checkedWindow(window_s, "SourceStampTracker")) {}

void SourceStampTracker::dropOlderThan(double now_s) {
  while (!order_.empty() && order_.front().second <= now_s - window_s_) {
    const auto it = by_stamp_.find(order_.front().first);
    // Only the entry this one made (a stamp recorded again after it was matched has its own, later one).
    if (it != by_stamp_.end() && it->second == order_.front().second) by_stamp_.erase(it);
    order_.pop_front();
  }
}

void SourceStampTracker::record(int64_t stamp_ns, double now_s) {
  latest_s_ = std::max(latest_s_, now_s);
  dropOlderThan(latest_s_);
  if (by_stamp_.count(stamp_ns) != 0) return;
  if (order_.size() >= kMaxStamps) {
    const auto it = by_stamp_.find(order_.front().first);
    if (it != by_stamp_.end() && it->second == order_.front().second) by_stamp_.erase(it);
    order_.pop_front();
  }
  order_.emplace_back(stamp_ns, latest_s_);
  by_stamp_.emplace(stamp_ns, latest_s_);
}

std::optional<double> SourceStampTracker::match(int64_t source_stamp_ns, double now_s) {
  latest_s_ = std::max(latest_s_, now_s);
  dropOlderThan(latest_s_);
  const auto it = by_stamp_.find(source_stamp_ns);
  if (it == by_stamp_.end()) return std::nullopt;
  const double latency_s = latest_s_ - it->second;
  by_stamp_.erase(it);  // its entry in order_ goes when it ages out
  return latency_s;
}

// ---- EventRate ----

EventRate::EventRate(double window_s) : window_s_(checkedWindow(window_s, "EventRate")) {}

void EventRate::add(double now_s) {
  latest_s_ = std::max(latest_s_, now_s);
  while (!at_s_.empty() && at_s_.front() <= latest_s_ - window_s_) at_s_.pop_front();
  if (at_s_.size() >= kMaxEvents) at_s_.pop_front();
  at_s_.push_back(latest_s_);
}

double EventRate::rateHz(double now_s) const {
  const double now = std::max(latest_s_, now_s);
  const auto first = std::upper_bound(at_s_.begin(), at_s_.end(), now - window_s_);
  const auto n = static_cast<size_t>(at_s_.end() - first);
  if (n < 2) return 0.0;
  const double span = at_s_.back() - *first;
  return span > 0.0 ? static_cast<double>(n - 1) / span : 0.0;
}

}  // namespace vpsc::console
