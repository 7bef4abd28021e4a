#include "drivers/simcell/sharp_curve.hpp"

#include <cstddef>

namespace cellguard::simcell {

double sharp_volts(double distance_m) noexcept {
  if (!(distance_m < kSharpMaxRange)) {  // also +inf and NaN: nothing to reflect the beam
    return kNoReturnVolts;
  }
  if (distance_m <= kSharpCurve.front().distance_m) {
    return kSharpCurve.front().volts;
  }
  std::size_t i = 1;
  while (kSharpCurve[i].distance_m < distance_m) {
    ++i;
  }
  const CurvePoint& lo = kSharpCurve[i - 1];
  const CurvePoint& hi = kSharpCurve[i];
  const double s = (distance_m - lo.distance_m) / (hi.distance_m - lo.distance_m);
  return lo.volts + s * (hi.volts - lo.volts);
}

}  // namespace cellguard::simcell
