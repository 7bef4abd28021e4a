#pragma once
// DAQ counts to volts. Kept apart from the Sharp conversion because the real board uses comedilib's
// calibrated converter (comedi_to_physical) instead; this is the uncalibrated linear mapping that
// comedi_to_phys applies.

#include <cstdint>
#include <limits>

namespace cellguard::sensing {

// One analog input range of the ADC. Defaults: the PCI-6071E's 0..5 V range at 12 bit.
struct AdcRange {
  double min_v = 0.0;
  double max_v = 5.0;
  std::uint16_t maxdata = 4095;  // largest code (2^bits - 1)
  friend bool operator==(const AdcRange&, const AdcRange&) = default;
};

// Linear code-to-volts mapping, the same formula as comedi_to_phys: min + code * (max - min) / maxdata.
// Codes 0 and maxdata are returned as the range ends (the classifier reads them as open wire and saturation);
// a code above maxdata cannot come from the board and gives NaN.
constexpr double counts_to_volts(std::uint16_t counts, const AdcRange& range) noexcept {
  if (counts > range.maxdata) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return range.min_v + static_cast<double>(counts) * (range.max_v - range.min_v) / range.maxdata;
}

// One code step in volts (the quantisation step).
constexpr double volts_per_count(const AdcRange& range) noexcept {
  return (range.max_v - range.min_v) / range.maxdata;
}

}  // namespace cellguard::sensing
