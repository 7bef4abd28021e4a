#pragma once
// Scans from a vector, handed out in order: scripted scans for tests, and the base of log replay. Scans are
// returned as stored (numbers, timestamps and flags included); read_scan does not wait.

#include <cstddef>
#include <string>
#include <vector>

#include "drivers/daq/scan_source.hpp"

namespace cellguard::daq {

class ReplayScanSource final : public ScanSource {
 public:
  // info describes the scans (channel count, period, whether counts and volts are meaningful).
  ReplayScanSource(std::vector<Scan> scans, SourceInfo info);

  // Rewinds to the first scan.
  DaqError start() override;
  void stop() noexcept override { running_ = false; }
  // The next stored scan; DaqError::end_of_data after the last one.
  DaqError read_scan(Scan& out) noexcept override;

  const SourceInfo& info() const noexcept override { return info_; }
  const SourceCounters& counters() const noexcept override { return counters_; }
  std::string error_message() const override;

  std::size_t remaining() const noexcept { return scans_.size() - next_; }

 private:
  std::vector<Scan> scans_;
  SourceInfo info_;
  SourceCounters counters_{};
  std::size_t next_ = 0;
  bool running_ = false;
  bool ended_ = false;
};

}  // namespace cellguard::daq
