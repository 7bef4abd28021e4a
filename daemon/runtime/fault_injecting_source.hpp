#pragma once

// The daemon's hook for a DAQ that fails (DaemonTestAccess::inject_daq_error): a ScanSource that forwards to
// the configured one until a test tells it to fail its reads or its start. Inert otherwise: one relaxed load
// per scan.
#include <atomic>
#include <string>

#include "daemon/rt/monotonic_clock.hpp"
#include "drivers/daq/scan_source.hpp"

namespace cellguard::runtime {

class FaultInjectingSource final : public daq::ScanSource {
 public:
  explicit FaultInjectingSource(daq::ScanSource& inner) noexcept : inner_(inner) {}

  // From any thread. daq::DaqError::ok forwards again.
  void fail_reads(daq::DaqError error) noexcept { read_error_.store(error, std::memory_order_relaxed); }
  void fail_start(daq::DaqError error) noexcept { start_error_.store(error, std::memory_order_relaxed); }

  daq::DaqError start() override {
    const daq::DaqError error = start_error_.load(std::memory_order_relaxed);
    return error != daq::DaqError::ok ? error : inner_.start();
  }
  void stop() noexcept override { inner_.stop(); }

  daq::DaqError read_scan(daq::Scan& out) noexcept override {
    const daq::DaqError error = read_error_.load(std::memory_order_relaxed);
    if (error == daq::DaqError::ok) return inner_.read_scan(out);
    // A real timeout has waited for the scan that did not come; other errors return at once.
    if (error == daq::DaqError::timeout) {
      rt::MonotonicClock& clock = rt::system_monotonic_clock();
      clock.sleep_until_ns(clock.now_ns() + inner_.info().period_ns);
    }
    return error;
  }

  const daq::SourceInfo& info() const noexcept override { return inner_.info(); }
  const daq::SourceCounters& counters() const noexcept override { return inner_.counters(); }
  std::string error_message() const override {
    const daq::DaqError start_error = start_error_.load(std::memory_order_relaxed);
    const daq::DaqError read_error = read_error_.load(std::memory_order_relaxed);
    const daq::DaqError injected = start_error != daq::DaqError::ok ? start_error : read_error;
    if (injected == daq::DaqError::ok) return inner_.error_message();
    return "injected fault: " + std::string(daq::message(injected));
  }

 private:
  daq::ScanSource& inner_;
  std::atomic<daq::DaqError> read_error_{daq::DaqError::ok};
  std::atomic<daq::DaqError> start_error_{daq::DaqError::ok};
};

}  // namespace cellguard::runtime
