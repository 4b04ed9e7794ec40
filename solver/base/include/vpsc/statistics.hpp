// Summary statistics for the benchmarks, the evaluation and the graph monitor.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace vpsc {

/// The p-quantile (p in [0, 1]) of v by the nearest rank: the element at round(p * (n - 1)) of the sorted
/// values; `if_empty` for no values.
inline double percentile(std::vector<double> v, double p, double if_empty) {
  if (v.empty()) return if_empty;
  std::sort(v.begin(), v.end());
  const double last = static_cast<double>(v.size() - 1);
  return v[static_cast<size_t>(std::min(last, std::floor(p * last + 0.5)))];
}

}  // namespace vpsc
