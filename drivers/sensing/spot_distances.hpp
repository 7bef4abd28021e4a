#pragma once

// The boundary between the sensing layer and the control layer: a sensing frame becomes the control step's
// per-spot readings. Header-only so that the sensing library itself stays free of Eigen; whoever includes
// it links cellguard_control.
#include <span>

#include "control/detection.hpp"
#include "drivers/sensing/reading.hpp"

namespace cellguard::sensing {

// kMinRange keeps its meaning (a detection at d_min) and a fault stays a fault: nothing that is not
// "nothing in range" can become "no obstacle" here. An implausible jump carries the distance it jumped to,
// so that the cell model can tell the cell's own edges from a fold-back.
constexpr control::SpotDistance to_spot_distance(const SpotReading& reading) noexcept {
  switch (reading.status) {
    case SpotStatus::kValid:
      return {control::ReadingKind::kValid, reading.distance_m, reading.sigma_m};
    case SpotStatus::kNothingInRange:
      return {control::ReadingKind::kNothingInRange, reading.distance_m, reading.sigma_m};
    case SpotStatus::kMinRange:
      if (reading.reason == SpotReason::kImplausibleJump) {
        return {control::ReadingKind::kImplausibleJump, reading.measured_m, reading.sigma_m};
      }
      return {control::ReadingKind::kMinimumRange, reading.distance_m, reading.sigma_m};
    case SpotStatus::kFault:
      break;
  }
  return {control::ReadingKind::kFault, 0.0, 0.0};
}

// Fills out[0, frame.spot_count); returns the number written (at most out.size()).
inline int to_spot_distances(const SensingFrame& frame, std::span<control::SpotDistance> out) noexcept {
  const std::size_t n = frame.spot_count < out.size() ? frame.spot_count : out.size();
  for (std::size_t i = 0; i < n; ++i) out[i] = to_spot_distance(frame.spots[i]);
  return static_cast<int>(n);
}

}  // namespace cellguard::sensing
