#include "drivers/daq/range_selection.hpp"

namespace cellguard::daq {

std::optional<unsigned> smallest_covering_range(std::span<const AnalogRange> ranges, double low_v,
                                                double high_v) noexcept {
  std::optional<unsigned> best;
  double best_width = 0.0;
  for (unsigned i = 0; i < ranges.size(); ++i) {
    const AnalogRange& r = ranges[i];
    if (r.unit != comedi::kUnitVolt || !(r.min <= low_v) || !(r.max >= high_v)) {
      continue;
    }
    const double width = r.max - r.min;
    if (!best || width < best_width) {
      best = i;
      best_width = width;
    }
  }
  return best;
}

}  // namespace cellguard::daq
