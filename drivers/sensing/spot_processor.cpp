#include "drivers/sensing/spot_processor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "drivers/sensing/median3.hpp"

namespace cellguard::sensing {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) {
    throw std::invalid_argument("sensing configuration: " + field + ": " + why);
  }
}

bool positive(double value) { return std::isfinite(value) && value > 0.0; }
bool non_negative(double value) { return std::isfinite(value) && value >= 0.0; }

SpotReading fault(SpotReason reason, double volts) {
  return {kNaN, volts, kInfinity, SpotStatus::kFault, reason, false};
}

}  // namespace

SpotProcessor::SpotProcessor(const SensingConfig& config, std::span<const CalibrationTable> tables)
    : config_(config) {
  require(config.spot_count >= 1 && config.spot_count <= kMaxSpots, "spot_count",
          "must be 1.." + std::to_string(kMaxSpots));
  require(tables.size() == config.spot_count, "tables",
          std::to_string(tables.size()) + " calibration tables for " + std::to_string(config.spot_count) +
              " spots");
  require(config.adc.maxdata > 0 && std::isfinite(config.adc.min_v) && config.adc.max_v > config.adc.min_v,
          "adc", "needs maxdata > 0 and max_v > min_v");
  require(positive(config.daq_period_s), "daq_period_s", "must be > 0");
  require(positive(config.min_range_m), "min_range_m", "must be > 0");
  require(positive(config.max_range_m) && config.max_range_m > config.min_range_m, "max_range_m",
          "must be greater than min_range_m");
  require(positive(config.open_wire_v), "open_wire_v", "must be > 0");
  require(positive(config.saturation_v) && config.saturation_v > config.open_wire_v, "saturation_v",
          "must be greater than open_wire_v");
  require(non_negative(config.new_value_threshold_v), "new_value_threshold_v", "must be >= 0");
  require(positive(config.stuck_time_s), "stuck_time_s", "must be > 0");
  require(non_negative(config.max_recede_speed_mps), "max_recede_speed_mps", "must be >= 0");
  require(positive(config.max_update_period_s), "max_update_period_s", "must be > 0");
  require(non_negative(config.jump_margin_m), "jump_margin_m", "must be >= 0");
  require(non_negative(config.jump_latch_s), "jump_latch_s", "must be >= 0");
  require(positive(config.fold_back_peak_m) && config.fold_back_peak_m <= config.min_range_m,
          "fold_back_peak_m", "must be > 0 and not above min_range_m");
  require(non_negative(config.range_noise_v), "range_noise_v", "must be >= 0");
  require(non_negative(config.calibration_error) && config.calibration_error < 1.0, "calibration_error",
          "must be in [0, 1)");

  saturation_v_ = std::min(config.saturation_v, config.adc.max_v);
  max_step_m_ = config.max_recede_speed_mps * config.max_update_period_s + config.jump_margin_m;

  for (std::size_t i = 0; i < config.spot_count; ++i) {
    const CalibrationTable& table = tables[i];
    const std::string field = "tables[" + std::to_string(i) + "]";
    require(table.near_distance_m() <= config.min_range_m && table.far_distance_m() >= config.max_range_m,
            field,
            "covers " + std::to_string(table.near_distance_m()) + ".." +
                std::to_string(table.far_distance_m()) + " m, not min_range_m..max_range_m");
    const double fold_back_v = table.volts_at(config.min_range_m);
    require(fold_back_v < saturation_v_, field, "V(min_range_m) is not below the saturation threshold");
    require(
        table.volts_at(config.max_range_m) > config.open_wire_v, field,
        "V(max_range_m) is not above open_wire_v, so a valid reading could not be told from an open wire");
    calibration_[i] = {table, fold_back_v};
  }
  frame_.spot_count = config.spot_count;
  reset();
}

void SpotProcessor::reset() noexcept {
  state_.fill(SpotState{});
  has_scan_ = false;
}

bool SpotProcessor::begin_scan(std::uint64_t scan_number, double time_s, std::size_t channels) noexcept {
  // A gap (lost scans) or time going backwards: never filter across it.
  if (has_scan_ && (scan_number != last_scan_number_ + 1 || !(time_s > last_time_s_))) {
    state_.fill(SpotState{});
  }
  has_scan_ = true;
  last_scan_number_ = scan_number;
  last_time_s_ = time_s;
  frame_.scan_number = scan_number;
  frame_.time_s = time_s;
  if (channels != config_.spot_count) {
    for (std::size_t i = 0; i < config_.spot_count; ++i) {
      frame_.spots[i] = fault(SpotReason::kBadInput, kNaN);
    }
    return false;
  }
  return true;
}

const SensingFrame& SpotProcessor::process_counts(std::uint64_t scan_number, double time_s,
                                                  std::span<const std::uint16_t> counts) noexcept {
  if (begin_scan(scan_number, time_s, counts.size())) {
    for (std::size_t i = 0; i < config_.spot_count; ++i) {
      frame_.spots[i] = process_spot(i, counts_to_volts(counts[i], config_.adc), time_s);
    }
  }
  return frame_;
}

const SensingFrame& SpotProcessor::process_volts(std::uint64_t scan_number, double time_s,
                                                 std::span<const double> volts) noexcept {
  if (begin_scan(scan_number, time_s, volts.size())) {
    for (std::size_t i = 0; i < config_.spot_count; ++i) {
      frame_.spots[i] = process_spot(i, volts[i], time_s);
    }
  }
  return frame_;
}

double SpotProcessor::range_sigma(const CalibrationTable& table, double volts,
                                  double distance) const noexcept {
  // The table's slope by a central difference over +-10 mV (the nodes are a few cm apart: the slope of the
  // piecewise interpolation is what converts the noise).
  constexpr double kStepV = 0.01;
  const double slope =
      std::abs(table.distance_at(volts - kStepV) - table.distance_at(volts + kStepV)) / (2.0 * kStepV);
  const double noise = config_.range_noise_v * slope;
  const double calibration = config_.calibration_error * distance;
  return std::sqrt(noise * noise + calibration * calibration);
}

SpotReading SpotProcessor::process_spot(std::size_t spot, double raw_v, double time_s) noexcept {
  SpotState& s = state_[spot];
  const SpotCalibration& cal = calibration_[spot];

  // Stuck detection looks at the raw value: the median would hide the noise that proves the channel is live.
  if (s.samples == 0 || !(raw_v == s.last_raw_v)) {
    s.last_raw_v = raw_v;
    s.raw_unchanged_since_s = time_s;
  }
  s.window[s.next] = raw_v;
  s.next = static_cast<std::uint8_t>((s.next + 1) % 3);
  if (s.samples < 3) {
    ++s.samples;
  }

  const auto fail = [&s](SpotReason reason, double volts) {
    s.has_value = false;
    s.has_reference = false;
    return fault(reason, volts);
  };
  if (s.samples < 3) {
    return fail(SpotReason::kNotReady, kNaN);
  }
  if (std::isnan(s.window[0]) || std::isnan(s.window[1]) || std::isnan(s.window[2])) {
    return fail(SpotReason::kNotANumber, kNaN);
  }
  const double v = median3(s.window[0], s.window[1], s.window[2]);
  if (v < config_.open_wire_v) {
    return fail(SpotReason::kOpenWire, v);
  }
  if (v >= saturation_v_) {
    return fail(SpotReason::kSaturated, v);
  }
  if (time_s - s.raw_unchanged_since_s > config_.stuck_time_s) {
    return fail(SpotReason::kStuck, v);
  }

  // A new sensor value: the median moved away from the held one. The median shows a step one scan after the
  // raw samples do, so the value appeared one scan earlier; the very first value may be three scans old.
  const bool fresh = !s.has_value || std::abs(v - s.held_v) > config_.new_value_threshold_v;
  if (fresh) {
    s.value_time_s = time_s - (s.has_value ? 1.0 : 2.0) * config_.daq_period_s;
    s.held_v = v;
    s.has_value = true;
  }

  const bool fold_back = v >= cal.fold_back_v;
  const double distance = fold_back ? config_.min_range_m : cal.table.distance_at(v);
  if (fresh) {
    // Only a step away from a detection that could have got nearer than the curve's peak since (at the
    // same speed bound) matters: a body nearer than min_range_m but beyond the peak reads "minimum range"
    // itself, and from farther away a body cannot pass the peak within one update, so a detection there
    // that disappears (a person stepping out of the beam, a ray sliding off an edge as the robot moves) is
    // what it looks like.
    if (s.has_reference && s.reference_distance_m <= config_.fold_back_peak_m + max_step_m_ &&
        distance - s.reference_distance_m > max_step_m_) {
      s.jump_latched = true;
      s.jump_latched_until_s = time_s + config_.jump_latch_s;
    }
    s.reference_distance_m = distance;
    s.has_reference = true;
  }
  if (s.jump_latched && !(time_s < s.jump_latched_until_s)) {
    s.jump_latched = false;
  }

  SpotReading r{distance, v, time_s - s.value_time_s, SpotStatus::kValid, SpotReason::kNone, fresh};
  r.measured_m = distance;
  r.sigma_m = range_sigma(cal.table, v, distance);
  if (fold_back) {
    r.status = SpotStatus::kMinRange;
    r.reason = SpotReason::kFoldBack;
  } else if (s.jump_latched) {
    r.distance_m = config_.min_range_m;
    r.status = SpotStatus::kMinRange;
    r.reason = SpotReason::kImplausibleJump;
  } else if (v < cal.table.far_volts() || distance > config_.max_range_m) {
    r.status = SpotStatus::kNothingInRange;
    r.reason = SpotReason::kBeyondMaxRange;
  }
  return r;
}

}  // namespace cellguard::sensing
