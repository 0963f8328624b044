#pragma once
// Statistics, a part of the util layer: what bench and the tests report of repeated timings.
#include <algorithm>
#include <vector>

namespace deepimage::util {

// The median: the middle value, or the mean of the two middle values of an even count; 0 for
// none. Every median bench prints is this one.
inline double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  if (n == 0) return 0.0;
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The upper middle value (values[n / 2] once sorted): always one of the measurements, never a
// mean of two; 0 for none. The sort-kernel sweep subtracts one measured time from another.
inline double upperMedian(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + std::ptrdiff_t(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace deepimage::util
