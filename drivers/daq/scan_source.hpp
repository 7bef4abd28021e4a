#pragma once
// The interface every source of scans implements: the Comedi board, a replay of recorded scans, the
// simulated cell. Pull model: the consumer (the sensor thread) asks for the next scan and blocks until it is
// due, so a source may read it from hardware or compute it on demand from the scan's number and time.

#include <cstdint>
#include <string>

#include "drivers/daq/daq_error.hpp"
#include "drivers/daq/scan.hpp"

namespace cellguard::daq {

// How a source's volts were obtained.
enum class Calibration : std::uint8_t {
  none,      // the source has no volts (counts only)
  linear,    // uncalibrated linear map of the range, as comedi_to_phys
  hardware,  // board calibrated in hardware (caldacs); comedi_get_hardcal_converter
  software,  // polynomial from a calibration file; comedi_get_softcal_converter
  recorded,  // volts replayed as recorded
};

// What a source delivers; fixed once start() succeeded.
struct SourceInfo {
  std::uint8_t channel_count = 0;
  std::int64_t period_ns = 4'000'000;
  bool has_counts = false;
  bool has_volts = false;
  // The ADC: codes 0..maxdata span range_min_v..range_max_v (of the first channel, all channels share the
  // selection policy). Lets a consumer convert counts itself (sensing::AdcRange).
  std::uint32_t maxdata = 4095;
  double range_min_v = 0.0;
  double range_max_v = 5.0;
  // The weakest calibration among the channels.
  Calibration calibration = Calibration::none;
};

// Monotonic event counters since construction; read them from the thread that calls read_scan.
struct SourceCounters {
  std::uint64_t scans_delivered = 0;  // scans handed out by read_scan, placeholders included
  std::uint64_t overruns = 0;         // EPIPE (buffer or FIFO overflow) recoveries
  std::uint64_t unexpected_stops =
      0;                              // the command ended on its own (read returned 0); recovered as overruns
  std::uint64_t scans_lost = 0;       // estimated scans lost in overruns (the placeholders' slots included)
  std::uint64_t scans_discarded = 0;  // settling scans dropped after a re-arm
  std::uint64_t late_scans = 0;       // scans flagged late
  std::uint64_t partial_reads = 0;    // reads that ended inside a scan
  std::uint64_t interrupted = 0;      // EINTR retries
  std::uint64_t timeouts = 0;         // read_scan calls that returned DaqError::timeout
};

class ScanSource {
 public:
  virtual ~ScanSource() = default;

  // Prepares the source if needed and starts acquisition: scan 0 begins now. Not real-time (may open
  // devices, allocate). Calling it while running restarts from scan 0.
  virtual DaqError start() = 0;

  // Stops acquisition; read_scan then returns not_running. Safe to call when not running.
  virtual void stop() noexcept = 0;

  // Blocks until the next whole scan is available and writes it to out. Real-time safe after start(): no
  // allocation, no exceptions, no locks, no logging. DaqError::ok means out holds a scan (which may be an
  // invalid placeholder: check out.valid); any other code leaves out unspecified.
  virtual DaqError read_scan(Scan& out) noexcept = 0;

  virtual const SourceInfo& info() const noexcept = 0;
  virtual const SourceCounters& counters() const noexcept = 0;

  // The last failure in words, naming the device and what to do (allocates: call it off the real-time path,
  // from the reading thread or after it stopped).
  virtual std::string error_message() const = 0;
};

}  // namespace cellguard::daq
