#pragma once
// Configuration of the Comedi source. Plain data with the defaults of the real cell (NI PCI-6071E, 20 Sharp
// sensors on channels 0-19, 250 Hz); the daemon maps it from YAML.

#include <cstdint>
#include <string>
#include <vector>

namespace cellguard::daq {

// Analog reference of the input channels (values as comedilib's AREF_*).
enum class Aref : std::uint8_t {
  ground = 0,  // single-ended, referenced to analog ground (RSE): the Sharp outputs are ground-referenced
  common = 1,  // single-ended against AISENSE (NRSE)
  diff = 2,    // differential
};

enum class RangePolicy : std::uint8_t {
  smallest_covering,  // the narrowest volt range that contains [range_min_v, range_max_v] (best resolution)
  fixed_index,        // range_index as given
};

inline std::vector<unsigned> default_channels() {
  std::vector<unsigned> channels;
  for (unsigned c = 0; c < 20; ++c) {
    channels.push_back(c);
  }
  return channels;
}

struct DaqConfig {
  std::string device = "/dev/comedi0";
  // -1: the first analog input subdevice (subdevice 0 on the PCI-6071E).
  int subdevice = -1;
  // Board channels in scan order; scan channel i is channels[i]. At most kBoardChannels, numbered below
  // kBoardDiffChannels with Aref::diff.
  std::vector<unsigned> channels = default_channels();
  // Scan period: 4 ms = 250 Hz, 80 000 ticks of the board's 20 MHz timebase (so it is exact).
  std::int64_t period_ns = 4'000'000;
  Aref aref = Aref::ground;
  // The time the board may take for one scan within the period (its channels converted one after another),
  // 0: the generic command's own spacing. Given, the conversions are spaced scan_time_ns / channels apart
  // and the set-up refuses a board that needs longer.
  std::int64_t scan_time_ns = 0;

  RangePolicy range_policy = RangePolicy::smallest_covering;
  // The Sharp sensors give 0.25-2.8 V typical, up to about 3.2 V worst case; [0, 3] V picks 0..5 V on the
  // PCI-6071E (index 10). A span reaching 3.2 V would still pick 0..5 V.
  double range_min_v = 0.0;
  double range_max_v = 3.0;
  unsigned range_index = 10;  // for RangePolicy::fixed_index

  // Apply the board's calibration file (comedi_apply_calibration) and use the calibrated converter when one
  // exists; otherwise volts come from the linear map of the range.
  bool use_calibration = true;

  // read_scan returns DaqError::timeout when no whole scan arrived within this many periods.
  int read_timeout_periods = 3;
  // Scans dropped after an overrun re-arm while the inputs settle (one sensor period of data).
  unsigned settle_scans_after_rearm = 1;
  // A scan read more than this after its timestamp (beyond the usual latency) is flagged late.
  std::int64_t late_threshold_ns = 8'000'000;
};

}  // namespace cellguard::daq
