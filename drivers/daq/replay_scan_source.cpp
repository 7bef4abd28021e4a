#include "drivers/daq/replay_scan_source.hpp"

#include <utility>

namespace cellguard::daq {

ReplayScanSource::ReplayScanSource(std::vector<Scan> scans, SourceInfo info)
    : scans_(std::move(scans)), info_(info) {}

DaqError ReplayScanSource::start() {
  next_ = 0;
  running_ = true;
  ended_ = false;
  return DaqError::ok;
}

DaqError ReplayScanSource::read_scan(Scan& out) noexcept {
  if (!running_) {
    return DaqError::not_running;
  }
  if (next_ >= scans_.size()) {
    ended_ = true;
    return DaqError::end_of_data;
  }
  out = scans_[next_++];
  ++counters_.scans_delivered;
  if (out.late) {
    ++counters_.late_scans;
  }
  return DaqError::ok;
}

std::string ReplayScanSource::error_message() const {
  return ended_ ? "replay: " + std::string(message(DaqError::end_of_data)) : std::string{};
}

}  // namespace cellguard::daq
