#include "drivers/simcell/spot_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "drivers/simcell/sharp_curve.hpp"

namespace cellguard::simcell {

std::uint16_t volts_to_counts(double volts, const DaqRange& range) noexcept {
  if (std::isnan(volts)) {
    return 0;
  }
  const double code = (volts - range.min_v) / (range.max_v - range.min_v) * range.maxdata;
  const double rounded = std::floor(std::clamp(code, 0.0, static_cast<double>(range.maxdata)) + 0.5);
  return static_cast<std::uint16_t>(std::min(rounded, static_cast<double>(range.maxdata)));
}

SpotSensor::SpotSensor(const SensorParams& params, std::uint64_t seed) noexcept
    : params_(params), rng_(seed) {
  // Draw the spot's constants first, in a fixed order, so that they depend on the seed alone.
  period_s_ = params_.update_period_s + rng_.uniform(-1.0, 1.0) * params_.update_period_spread_s;
  phase_s_ = rng_.uniform() * period_s_;
  gain_ = 1.0 + rng_.uniform(-1.0, 1.0) * params_.gain_spread;
}

void SpotSensor::add_fault(const FaultWindow& fault) {
  if (!(fault.end_s > fault.start_s)) {
    throw std::invalid_argument("fault window must end after it starts");
  }
  if (fault_count_ == faults_.size()) {
    throw std::invalid_argument("too many faults for one spot");
  }
  faults_[fault_count_++] = fault;
}

const FaultWindow* SpotSensor::active_fault(double t) const noexcept {
  for (std::size_t i = 0; i < fault_count_; ++i) {
    if (t >= faults_[i].start_s && t < faults_[i].end_s) {
      return &faults_[i];
    }
  }
  return nullptr;
}

std::uint16_t SpotSensor::sample(double t, double true_distance_m) noexcept {
  // Sample-and-hold: a new measurement only at the sensor's own update instants. A long gap between
  // samples skips the measurements nobody saw and takes one.
  bool measure = false;
  if (!started_) {
    started_ = true;
    next_update_s_ = phase_s_;
    measure = true;  // the value held since before the first sample
  }
  if (t >= next_update_s_) {
    const double missed = std::floor((t - next_update_s_) / period_s_);
    next_update_s_ += (missed + 1.0) * period_s_;
    measure = true;
  }
  if (measure) {
    held_v_ = gain_ * sharp_volts(true_distance_m) + params_.noise_v * rng_.normal();
    ++updates_;
  }

  double v = held_v_;
  if (rng_.chance(params_.spike_probability)) {
    v += rng_.uniform(params_.spike_min_v, params_.spike_max_v);
  }
  v += params_.daq_noise_v * rng_.normal();

  const FaultWindow* fault = active_fault(t);
  if (fault == nullptr || fault->kind != FaultKind::kStuck) {
    stuck_latched_ = false;
  }
  if (fault != nullptr) {
    switch (fault->kind) {
      case FaultKind::kOpenWire:
        v = params_.daq_noise_v * rng_.normal();  // a floating input near 0 V
        break;
      case FaultKind::kNoiseBurst:
        v += fault->sigma_v * rng_.normal();
        break;
      case FaultKind::kStuck:
        if (!stuck_latched_) {
          stuck_latched_ = true;
          stuck_counts_ =
              std::isnan(fault->stuck_v) ? last_counts_ : volts_to_counts(fault->stuck_v, params_.daq);
        }
        last_counts_ = stuck_counts_;
        return stuck_counts_;
    }
  }
  last_counts_ = volts_to_counts(v, params_.daq);
  return last_counts_;
}

}  // namespace cellguard::simcell
