#include "control/task_release.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cellguard::control {

double release_factor(double cdf_n, double threshold, double epsilon) noexcept {
  if (std::isnan(cdf_n)) return 0.0;
  if (!(epsilon > 0.0)) return cdf_n <= threshold ? 1.0 : 0.0;
  if (cdf_n <= threshold * (1.0 - epsilon)) return 1.0;
  if (cdf_n >= threshold * (1.0 + epsilon)) return 0.0;
  const double value =
      0.5 - 0.5 * std::sin(std::numbers::pi * (cdf_n - threshold) / (2.0 * epsilon * threshold));
  return std::clamp(value, 0.0, 1.0);
}

DangerLevel classify_danger(double m, double f, bool override_active) noexcept {
  if (override_active) return DangerLevel::kStop;
  if (m < 1.0) return DangerLevel::kHigh;
  if (f < 1.0) return DangerLevel::kMedium;
  return DangerLevel::kLow;
}

}  // namespace cellguard::control
