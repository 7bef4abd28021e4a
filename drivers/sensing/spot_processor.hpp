#pragma once
// Per-scan processing of all spots: counts -> volts -> median of 3 -> new-value detection and age -> volts ->
// metres -> classification. Real-time safe after construction: no allocation, no exceptions, no locks, no
// I/O.

#include <array>
#include <cstdint>
#include <span>

#include "drivers/sensing/calibration_table.hpp"
#include "drivers/sensing/nominal_curve.hpp"
#include "drivers/sensing/reading.hpp"
#include "drivers/sensing/sensing_config.hpp"
#include "drivers/sensing/spot_count.hpp"

namespace cellguard::sensing {

class SpotProcessor {
 public:
  // tables[i] is spot i's calibration (nominal_table() for spots without their own); tables.size() must equal
  // config.spot_count. Throws std::invalid_argument naming the field when the configuration is inconsistent,
  // e.g. a table that does not cover [min_range_m, max_range_m]. Large (about 70 kB): construct it once,
  // not on a real-time stack.
  SpotProcessor(const SensingConfig& config, std::span<const CalibrationTable> tables);

  // One scan of raw ADC codes, one per spot in spot order. scan_number counts scans (a gap restarts the
  // filters); time_s is the scan's timestamp. The returned frame stays valid until the next call.
  const SensingFrame& process_counts(std::uint64_t scan_number, double time_s,
                                     std::span<const std::uint16_t> counts) noexcept;

  // The same for voltages already converted (e.g. by comedilib's calibrated converter; NaN allowed).
  const SensingFrame& process_volts(std::uint64_t scan_number, double time_s,
                                    std::span<const double> volts) noexcept;

  // Forgets all history, e.g. after a DAQ overrun; the next two scans report kNotReady.
  void reset() noexcept;

  const SensingConfig& config() const noexcept { return config_; }
  const SensingFrame& frame() const noexcept { return frame_; }

 private:
  struct SpotState {
    std::array<double, 3> window{};  // last three raw samples, in volts
    std::uint8_t samples = 0;        // valid entries in window (saturates at 3)
    std::uint8_t next = 0;           // ring position of the next sample
    double last_raw_v = 0.0;         // for stuck detection
    double raw_unchanged_since_s = 0.0;
    bool has_value = false;  // a sensor value is being held
    double held_v = 0.0;     // filtered voltage when that value appeared
    double value_time_s = 0.0;
    bool has_reference = false;  // distance of the previous sensor value, for the jump check
    double reference_distance_m = 0.0;
    double jump_latched_until_s = 0.0;
    bool jump_latched = false;
  };

  struct SpotCalibration {
    CalibrationTable table = nominal_table();  // placeholder for unused slots
    double fold_back_v = 0.0;                  // V(min_range_m)
  };

  bool begin_scan(std::uint64_t scan_number, double time_s, std::size_t channels) noexcept;
  SpotReading process_spot(std::size_t spot, double raw_v, double time_s) noexcept;
  double range_sigma(const CalibrationTable& table, double volts, double distance) const noexcept;

  SensingConfig config_;
  double saturation_v_ = 0.0;  // min(saturation_v, adc.max_v)
  double max_step_m_ = 0.0;    // largest plausible near-to-far step between two sensor values
  std::array<SpotCalibration, kMaxSpots> calibration_;
  std::array<SpotState, kMaxSpots> state_{};
  SensingFrame frame_{};
  bool has_scan_ = false;
  std::uint64_t last_scan_number_ = 0;
  double last_time_s_ = 0.0;
};

}  // namespace cellguard::sensing
