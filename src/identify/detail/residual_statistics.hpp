// kincal (private): statisticsOf on caller-owned buffers, for loops that must not allocate.
//
//   std::vector<double> scratch(count);
//   ErrorStatistics s = statisticsOfNorms(norms.data(), count, scratch.data());
//   // the same numbers as statisticsOf(std::vector<double>(norms, norms + count))
#pragma once

#include <algorithm>
#include <cmath>

#include "kincal/measure/error_statistics.hpp"

namespace kincal::detail {

/// statisticsOf of the `count` norms at `norms` (mm), with the same sums in the same order, so
/// the same bits. The 95th percentile takes its two order statistics by selection in `scratch`
/// (count doubles) instead of a sorted copy.
inline ErrorStatistics statisticsOfNorms(const double* norms, int count, double* scratch) {
  ErrorStatistics s;
  s.count = count;
  if (count == 0) return s;
  double sum = 0.0;
  double sum_squares = 0.0;
  for (int i = 0; i < count; ++i) {
    const double e = norms[i];
    sum += e;
    sum_squares += e * e;
    s.max_mm = std::max(s.max_mm, e);
  }
  s.mean_mm = sum / s.count;
  s.rms_mm = std::sqrt(sum_squares / s.count);
  double deviation = 0.0;
  for (int i = 0; i < count; ++i) deviation += (norms[i] - s.mean_mm) * (norms[i] - s.mean_mm);
  s.std_mm = std::sqrt(deviation / s.count);
  std::copy(norms, norms + count, scratch);
  const double rank = 0.95 * (s.count - 1);
  const int below = static_cast<int>(std::floor(rank));
  const int above = std::min(below + 1, count - 1);
  std::nth_element(scratch, scratch + below, scratch + count);
  const double low = scratch[below];
  const double high = above > below ? *std::min_element(scratch + below + 1, scratch + count) : low;
  s.p95_mm = low + (rank - static_cast<double>(below)) * (high - low);
  return s;
}

}  // namespace kincal::detail
