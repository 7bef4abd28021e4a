#include "drivers/simdaq/simulated_scan_source.hpp"

#include <algorithm>
#include <exception>
#include <limits>
#include <stdexcept>
#include <utility>

namespace cellguard::simdaq {

namespace {

// Board channel numbers the configuration accepts (the PCI-6071E has 64 single-ended inputs).
constexpr unsigned kMaxBoardChannel = 63;

std::vector<unsigned> resolve_channels(const SimulatedDaqConfig& config, const control::SpotTable& spots) {
  if (!config.channels.empty()) {
    return config.channels;
  }
  std::vector<unsigned> channels;
  for (const control::Spot& spot : spots.spots) {
    channels.push_back(static_cast<unsigned>(spot.channel));
  }
  return channels;
}

bool all_finite(const JointState& state) noexcept { return state.q.allFinite() && state.qd.allFinite(); }

}  // namespace

simcell::SensorParams sensor_params(daq::Aref reference) noexcept {
  simcell::SensorParams params;
  switch (reference) {
    case daq::Aref::ground:
      params.daq_noise_v = kNoiseRse;
      break;
    case daq::Aref::common:
      params.daq_noise_v = kNoiseNrse;
      break;
    case daq::Aref::diff:
      params.daq_noise_v = kNoiseDiff;
      break;
  }
  return params;
}

SimulatedScanSource::SimulatedScanSource(simcell::Scenario scenario, control::SpotTable spots,
                                         control::RobotModel robot, const JointStateProvider& joints,
                                         SimulatedDaqConfig config, daq::MonotonicClock& clock)
    : scenario_(std::move(scenario)),
      spots_(std::move(spots)),
      robot_(std::move(robot)),
      joints_(joints),
      config_(std::move(config)),
      clock_(clock) {
  if (config_.period_ns <= 0) {
    throw std::invalid_argument("simulated DAQ: period_ns must be > 0, got " +
                                std::to_string(config_.period_ns));
  }
  // Without a channel list scan channel i is spot i, whichever board it is wired to (daq.devices: the same
  // channel number on two boards).
  const bool in_spot_order = config_.channels.empty();
  config_.channels = resolve_channels(config_, spots_);
  if (config_.channels.empty() || config_.channels.size() > daq::kMaxChannels) {
    throw std::invalid_argument("simulated DAQ: between 1 and " + std::to_string(daq::kMaxChannels) +
                                " channels needed, got " + std::to_string(config_.channels.size()));
  }
  spot_of_channel_.fill(-1);
  for (std::size_t i = 0; i < config_.channels.size() && in_spot_order; ++i) {
    spot_of_channel_[i] = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < config_.channels.size() && !in_spot_order; ++i) {
    const unsigned channel = config_.channels[i];
    if (channel > kMaxBoardChannel) {
      throw std::invalid_argument("simulated DAQ: channel " + std::to_string(channel) +
                                  " does not exist (0.." + std::to_string(kMaxBoardChannel) + ")");
    }
    if (std::count(config_.channels.begin(), config_.channels.end(), channel) != 1) {
      throw std::invalid_argument("simulated DAQ: channel " + std::to_string(channel) + " is scanned twice");
    }
    for (std::size_t s = 0; s < spots_.spots.size(); ++s) {
      if (spots_.spots[s].channel == static_cast<int>(channel)) {
        spot_of_channel_[i] = static_cast<int>(s);
      }
    }
  }

  const simcell::DaqRange& range = config_.sensor.daq;
  to_volts_ = daq::linear_polynomial(range.min_v, range.max_v, range.maxdata);
  info_.channel_count = static_cast<std::uint8_t>(config_.channels.size());
  info_.period_ns = config_.period_ns;
  info_.has_counts = true;
  info_.has_volts = true;
  info_.maxdata = range.maxdata;
  info_.range_min_v = range.min_v;
  info_.range_max_v = range.max_v;
  // The simulated board has no calibration: its volts are the linear map of the range, as comedi_to_phys.
  info_.calibration = daq::Calibration::linear;

  // Built here so that a bad scenario or spot table fails at construction, not at start().
  cell_.emplace(scenario_, spots_, robot_, config_.seed, config_.sensor);
}

daq::DaqError SimulatedScanSource::start() {
  running_ = false;
  if (started_before_) {
    // The cell's time only moves forward: a restart from scan 0 needs a fresh cell (same seed, same noise).
    try {
      cell_.emplace(scenario_, spots_, robot_, config_.seed, config_.sensor);
    } catch (const std::exception& e) {
      cell_.reset();
      last_error_ = daq::DaqError::invalid_config;
      last_error_detail_ = e.what();
      return last_error_;
    }
  }
  started_before_ = true;
  next_scan_ = 0;
  start_ns_ = clock_.now_ns();
  last_error_ = daq::DaqError::ok;
  last_error_detail_.clear();
  running_ = true;
  return daq::DaqError::ok;
}

daq::DaqError SimulatedScanSource::read_scan(daq::Scan& out) noexcept {
  if (!running_ || !cell_) {
    return daq::DaqError::not_running;
  }
  const std::uint64_t number = next_scan_;
  const std::int64_t due_ns = daq::scan_timestamp_ns(start_ns_, 0, number, config_.period_ns);
  std::int64_t read_ns = due_ns;
  if (config_.pacing == Pacing::real_time) {
    clock_.sleep_until_ns(due_ns);
    read_ns = clock_.now_ns();
  }

  if (joints_.latest(joint_state_) && all_finite(joint_state_)) {
    control::update_kinematics(robot_, joint_state_.q, joint_state_.qd, kinematics_);
    fill_counts(cell_->step(scan_time_s(number), kinematics_), out);
    out.scan_number = number;
    out.timestamp_ns = due_ns;
    out.channel_count = info_.channel_count;
    out.valid = true;
    out.lost_before = false;
    out.overrun_recovery = false;
    out.late = false;
  } else {
    // No pose, no ray casting. Counts for a guessed pose could read as "nothing in range" for a spot that
    // faces a person; the placeholder makes every spot a fault downstream (protective stop).
    out.make_placeholder(number, due_ns, info_.channel_count);
    ++scans_without_joint_state_;
  }
  out.read_time_ns = read_ns;
  if (read_ns - due_ns > config_.late_threshold_ns) {
    out.late = true;
    ++counters_.late_scans;
  }
  ++next_scan_;
  ++counters_.scans_delivered;
  return daq::DaqError::ok;
}

void SimulatedScanSource::fill_counts(const simcell::CellSample& sample, daq::Scan& out) const noexcept {
  out.counts.fill(0);
  out.volts.fill(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < info_.channel_count; ++i) {
    const int spot = spot_of_channel_[i];
    const std::uint16_t counts = spot < 0 ? 0 : sample.counts[static_cast<std::size_t>(spot)];
    out.counts[i] = counts;
    out.volts[i] = daq::to_physical(counts, to_volts_);
  }
}

std::string SimulatedScanSource::error_message() const {
  if (last_error_ == daq::DaqError::ok) {
    return "simulated DAQ: no error";
  }
  std::string text = "simulated DAQ: ";
  text += daq::message(last_error_);
  if (!last_error_detail_.empty()) {
    text += ": " + last_error_detail_;
  }
  return text;
}

}  // namespace cellguard::simdaq
