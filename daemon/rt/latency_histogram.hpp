#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

// A fixed-size histogram of durations: 10 roughly logarithmic bins per decade (1, 1.2, 1.5, 2, 2.5, 3,
// 4, 5, 6, 8) from 1 us to 100 ms, plus an underflow bin below 1 us and an overflow bin from 100 ms.
// Recording is a few comparisons and additions: no allocation, no floating point, no lock. A plain value
// type (trivially copyable), so a whole histogram can be published through a LatestValue.
namespace cellguard::rt {

namespace detail {
constexpr std::array<std::int64_t, 51> make_histogram_edges() noexcept {
  constexpr std::array<std::int64_t, 10> mantissa{100, 120, 150, 200, 250, 300, 400, 500, 600, 800};
  std::array<std::int64_t, 51> edges{};
  std::int64_t scale = 10;  // 100 * 10 ns = 1 us
  std::size_t k = 0;
  for (int decade = 0; decade < 5; ++decade, scale *= 10) {
    for (std::int64_t m : mantissa) edges[k++] = m * scale;
  }
  edges[k] = 100 * scale;  // 100 ms
  return edges;
}
inline constexpr std::array<std::int64_t, 51> kHistogramEdgesNs = make_histogram_edges();
static_assert(kHistogramEdgesNs.front() == 1'000 && kHistogramEdgesNs.back() == 100'000'000);
}  // namespace detail

class LatencyHistogram {
 public:
  static constexpr std::size_t kEdges = 51;  // 1 us .. 100 ms
  static constexpr std::size_t kBins =
      kEdges + 1;  // bin 0: < 1 us; bin i: [edge(i-1), edge(i)); last: >= 100 ms

  // Lower edge of bin i (i >= 1), in ns.
  static constexpr std::int64_t edge_ns(std::size_t i) noexcept { return kEdgesNs[i]; }
  // The bin a duration falls into.
  static constexpr std::size_t bin_of(std::int64_t ns) noexcept {
    return static_cast<std::size_t>(std::upper_bound(kEdgesNs.begin(), kEdgesNs.end(), ns) -
                                    kEdgesNs.begin());
  }
  // Bounds of bin i in ns: [lower, upper); the underflow bin starts at 0, the overflow bin ends at the
  // largest int64.
  static constexpr std::int64_t bin_lower_ns(std::size_t i) noexcept { return i == 0 ? 0 : kEdgesNs[i - 1]; }
  static constexpr std::int64_t bin_upper_ns(std::size_t i) noexcept {
    return i < kEdges ? kEdgesNs[i] : std::numeric_limits<std::int64_t>::max();
  }

  // Negative durations (a clock step cannot happen on CLOCK_MONOTONIC, a fake clock might) count as 0.
  void record(std::int64_t ns) noexcept {
    if (ns < 0) ns = 0;
    ++counts_[bin_of(ns)];
    if (count_ == 0 || ns < min_ns_) min_ns_ = ns;
    if (ns > max_ns_) max_ns_ = ns;
    ++count_;
    sum_ns_ += ns;
  }

  void reset() noexcept { *this = LatencyHistogram{}; }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::uint64_t bin_count(std::size_t i) const noexcept { return counts_[i]; }
  [[nodiscard]] std::int64_t min_ns() const noexcept { return min_ns_; }  // 0 when empty
  [[nodiscard]] std::int64_t max_ns() const noexcept { return max_ns_; }  // 0 when empty
  [[nodiscard]] double mean_ns() const noexcept {
    return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_) / static_cast<double>(count_);
  }

  // An upper bound of the q-quantile (0 <= q <= 1): the upper edge of the bin in which the cumulative
  // count reaches q * count, clamped to the observed maximum (and at least the minimum). Conservative on
  // purpose: "99 % of wake-ups were at most this late". 0 when empty.
  [[nodiscard]] std::int64_t percentile_ns(double q) const noexcept;

 private:
  static constexpr const std::array<std::int64_t, kEdges>& kEdgesNs = detail::kHistogramEdgesNs;

  std::array<std::uint64_t, kBins> counts_{};
  std::uint64_t count_ = 0;
  std::int64_t sum_ns_ = 0;  // 2^63 ns is 292 years of accumulated time
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace cellguard::rt
