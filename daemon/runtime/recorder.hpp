#pragma once

// The recorder thread (an ordinary thread): drains the control thread's rings of cycle records and events
// into the log (docs/log-format.md) with size-based rotation. The control thread never waits for it: when
// the ring is full or the disk fails, records are dropped and counted, and a "records dropped" event says
// how many once the recorder catches up.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "daemon/handoff/spsc_ring.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/cyclelog/log_writer.hpp"

namespace cellguard::runtime {

struct RecorderOptions {
  std::string path;  // the active log file
  std::uint64_t max_file_bytes = 64ULL * 1024 * 1024;
  int files_kept = 20;
  std::size_t buffer_bytes = 1 << 20;
  int compression_level = 0;  // see cyclelog::WriterOptions
};

struct RecorderCounters {
  std::uint64_t records_written = 0;
  std::uint64_t records_lost = 0;     // write errors (full disk)
  std::uint64_t records_dropped = 0;  // ring full (as counted by the ring)
  std::uint64_t events_written = 0;
  std::uint64_t write_errors = 0;
  int last_errno = 0;
};

class Recorder {
 public:
  // Throws cyclelog::LogError when the log cannot be created.
  Recorder(const RecorderOptions& options, const cyclelog::LogHeader& header,
           handoff::SpscRing<cyclelog::CycleRecord>& records, handoff::SpscRing<cyclelog::LogEvent>& events);

  // Writes the queued records, each after the events up to its time; returns the number of samples
  // written. An event of a cycle whose record is not queued yet waits for it (or for run()'s end).
  std::size_t drain() noexcept;
  // From the supervisor (one thread at a time: reloads are serialised), before the configuration is
  // published to the control thread: goes into the file before the first record that names its version.
  // False when kPendingSnapshots are still waiting for the recorder (the snapshot is dropped).
  static constexpr std::size_t kPendingSnapshots = 16;
  bool add_config_snapshot(std::unique_ptr<cyclelog::ConfigSnapshot> snapshot) noexcept;
  ~Recorder();

  // Until `stop` is set, then drains and closes.
  void run(const std::atomic<bool>& stop) noexcept;
  void close() noexcept;

  RecorderCounters counters() const noexcept;
  const std::string& path() const noexcept { return options_.path; }

 private:
  RecorderOptions options_;
  std::vector<std::uint8_t> buffer_;
  cyclelog::LogWriter writer_;
  handoff::SpscRing<cyclelog::CycleRecord>& records_;
  handoff::SpscRing<cyclelog::LogEvent>& events_;
  std::unique_ptr<cyclelog::CycleRecord> record_;
  // Writes the queued events up to `t_s` (on the cycle clock); returns how many.
  std::size_t write_events_until(double t_s) noexcept;
  // Writes the snapshots added so far.
  void write_config_snapshots() noexcept;

  cyclelog::LogEvent event_{};
  bool event_held_ = false;  // event_ was taken from the ring and is not written yet
  // Added, not written yet; owned by the ring's entries (no lock: the recorder is not a real-time thread,
  // but under Xenomai a std::thread may not take the wrapped pthread mutexes, daemon/README.md).
  handoff::SpscRing<cyclelog::ConfigSnapshot*> snapshots_{kPendingSnapshots};
  std::int64_t snapshot_version_ = 1;  // the newest configuration version in the file (1: the header's)
  std::uint64_t drops_reported_ = 0;
  std::atomic<std::uint64_t> records_written_{0};
  std::atomic<std::uint64_t> records_lost_{0};
  std::atomic<std::uint64_t> events_written_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  std::atomic<int> last_errno_{0};
};

// "<folder>/cellguard-YYYYmmdd-HHMMSS.log" in UTC.
std::string new_log_path(const std::string& folder);

}  // namespace cellguard::runtime
