#pragma once
// Thresholds of the Sharp conversion. Defaults follow docs/sensing.md, the sensor reference and the paper;
// the daemon maps them from its YAML configuration. SI units: metres, seconds, volts.

#include <cstddef>

#include "drivers/sensing/adc.hpp"

namespace cellguard::sensing {

struct SensingConfig {
  std::size_t spot_count = 20;
  AdcRange adc{};               // for process_counts; 0..5 V, 12 bit
  double daq_period_s = 0.004;  // 250 Hz scans

  double min_range_m = 0.20;  // d_min: V at or above V(d_min) is the fold-back zone (reported as kMinRange)
  double max_range_m = 0.80;  // beyond it nothing counts as detected (the paper used 20-80 cm)

  double open_wire_v = 0.15;  // below: fault (the sensor's minimum output at 150 cm is 0.25 V)
  double saturation_v = 3.6;  // at or above: fault (the sensor peaks near 2.8 V typ, about 3.2 V at +12 %)

  // A filtered voltage that moves by more than this from the held one is a new sensor value (about 4 LSB of
  // 0..5 V at 12 bit: above the DAQ noise left after the median).
  double new_value_threshold_v = 0.005;

  // A raw value that does not change at all for longer than this is a stuck channel (about 13 sensor periods;
  // a live sensor plus DAQ noise moves at least one code well within that).
  double stuck_time_s = 0.5;

  // Near-to-far steps larger than max_recede_speed_mps * max_update_period_s + jump_margin_m between two
  // sensor values are implausible (2 m/s x 47.9 ms + 5 cm noise margin = 0.146 m), and latch kMinRange for
  // jump_latch_s.
  double max_recede_speed_mps = 2.0;
  double max_update_period_s = 0.0479;
  double jump_margin_m = 0.05;
  double jump_latch_s = 0.25;
  // Distance of the sensor curve's maximum (13-15 cm for the GP2Y0A02YK0F; the upper end): only a body
  // nearer than this reads farther than it is. One nearer than min_range_m but not than this reads
  // "minimum range" itself, so a step away matters only from where a body could have got nearer than the
  // peak within one update: fold_back_peak_m + the step above (0.296 m).
  double fold_back_peak_m = 0.15;

  // The uncertainty of a reading (SpotReading::sigma_m), what the cell model compares readings with: the
  // voltage noise left after the median of three (the sensor's own noise, about 4 mV, is held with each
  // measurement and not averaged away; the board adds about 1.5 mV), mapped through the calibration
  // table's slope, and the calibration's relative error (a spot's fitted table against its true curve).
  double range_noise_v = 0.005;
  double calibration_error = 0.02;

  friend bool operator==(const SensingConfig&, const SensingConfig&) = default;
};

}  // namespace cellguard::sensing
