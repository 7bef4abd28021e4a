#pragma once
// Hardware-timed acquisition from a Comedi board (NI PCI-6071E): one command scans the configured channels
// every period (250 Hz) and wakes the reader at the end of every scan (TRIG_WAKE_EOS). read_scan returns
// whole scans, numbered from the start of acquisition and timestamped by their number; an overrun (EPIPE)
// yields one invalid placeholder scan, then the command is re-armed and numbering resumes past the gap.
// Facts about the board: docs/daq.md and the PCI-6071E reference.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "drivers/daq/comedi_api.hpp"
#include "drivers/daq/conversion.hpp"
#include "drivers/daq/daq_config.hpp"
#include "drivers/daq/lag_monitor.hpp"
#include "drivers/daq/monotonic_clock.hpp"
#include "drivers/daq/scan_assembler.hpp"
#include "drivers/daq/scan_source.hpp"

namespace cellguard::daq {

class ComediScanSource final : public ScanSource {
 public:
  // api is the seam to comedilib (make_comedilib_api() for the board). The clock stamps the acquisition
  // start and the read times and must outlive the source. About 10 kB: construct it once, on the heap.
  ComediScanSource(DaqConfig config, std::unique_ptr<ComediApi> api,
                   MonotonicClock& clock = system_monotonic_clock());
  ~ComediScanSource() override;

  ComediScanSource(const ComediScanSource&) = delete;
  ComediScanSource& operator=(const ComediScanSource&) = delete;

  // Opens the device and prepares the acquisition: finds the subdevice, checks the channels, selects the
  // ranges, gets the converters and has the board validate the command (comedi_command_test). start() calls
  // it when needed; call it at start-up to fail fast with error_message(). Not real-time.
  DaqError open();
  bool is_open() const noexcept { return open_; }

  DaqError start() override;
  void stop() noexcept override;
  DaqError read_scan(Scan& out) noexcept override;

  const SourceInfo& info() const noexcept override { return info_; }
  const SourceCounters& counters() const noexcept override { return counters_; }
  std::string error_message() const override;

  // The error number behind the last failure (0 when none), e.g. ENOENT or EPIPE.
  int last_errno() const noexcept { return errno_; }
  // The validated command that start() and every re-arm submit.
  const AcquisitionCommand& command() const noexcept { return command_; }
  unsigned subdevice() const noexcept { return subdevice_; }
  // Per scan channel: the selected range index and the code-to-volts polynomial.
  unsigned range_index(std::size_t channel) const noexcept { return ranges_[channel]; }
  const ConversionPolynomial& converter(std::size_t channel) const noexcept { return converters_[channel]; }

 private:
  DaqError prepare();
  DaqError fail(DaqError error, int error_number, std::string detail = {});
  DaqError fail_fatal(DaqError error, int error_number) noexcept;
  DaqError recover(Scan& out, bool command_ended) noexcept;
  void deliver(Scan& out) noexcept;
  std::int64_t timestamp_of(std::uint64_t scan_number) const noexcept;

  DaqConfig config_;
  std::unique_ptr<ComediApi> api_;
  MonotonicClock& clock_;

  // Fixed after open().
  bool open_ = false;
  unsigned subdevice_ = 0;
  std::uint8_t channels_ = 0;
  AcquisitionCommand command_{};
  std::array<unsigned, kMaxChannels> ranges_{};
  std::array<ConversionPolynomial, kMaxChannels> converters_{};
  std::array<std::uint32_t, kMaxChannels> maxdata_{};
  int timeout_ms_ = 12;
  SourceInfo info_{};

  // Acquisition state.
  bool running_ = false;
  DaqError fatal_ = DaqError::ok;
  std::uint64_t next_scan_ = 0;
  // The current command's scan 0: its number and CLOCK_MONOTONIC start (a new segment starts at every
  // re-arm).
  std::uint64_t segment_first_scan_ = 0;
  std::int64_t segment_start_ns_ = 0;
  unsigned settle_remaining_ = 0;
  bool pending_lost_ = false;
  bool pending_recovery_ = false;
  ScanAssembler assembler_;
  LagMonitor lag_;
  std::array<std::uint32_t, kMaxChannels> samples_{};
  SourceCounters counters_{};

  // Last failure, for error_message(); detail_ is only written during set-up.
  DaqError error_ = DaqError::ok;
  int errno_ = 0;
  std::string detail_;
};

}  // namespace cellguard::daq
