#pragma once
// Choice of the input range: the narrowest volt range that contains the signal's span, i.e. the best
// resolution without clipping (what comedi_find_range does, here on a list so that it is testable).

#include <optional>
#include <span>

#include "drivers/daq/comedi_api.hpp"

namespace cellguard::daq {

// Index in ranges of the narrowest volt range with min <= low_v and max >= high_v; the lowest index on a tie.
// nullopt when none contains the span.
std::optional<unsigned> smallest_covering_range(std::span<const AnalogRange> ranges, double low_v,
                                                double high_v) noexcept;

}  // namespace cellguard::daq
