#include "daemon/rt/latency_histogram.hpp"

#include <cmath>

namespace cellguard::rt {

std::int64_t LatencyHistogram::percentile_ns(double q) const noexcept {
  if (count_ == 0) return 0;
  q = std::clamp(q, 0.0, 1.0);
  // The rank of the sample that the quantile names (1-based), at least the first sample.
  const auto rank =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    cumulative += counts_[i];
    if (cumulative >= rank) return std::clamp(bin_upper_ns(i), min_ns_, max_ns_);
  }
  return max_ns_;
}

}  // namespace cellguard::rt
