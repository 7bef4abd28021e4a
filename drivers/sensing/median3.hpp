#pragma once

#include <algorithm>

namespace cellguard::sensing {

// Median of three samples: removes a single-sample spike (the Sharp's LED bursts) at one sample of delay.
constexpr double median3(double a, double b, double c) noexcept {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

}  // namespace cellguard::sensing
