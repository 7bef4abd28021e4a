#include "daemon/runtime/recorder.hpp"

#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>
#include <thread>

namespace cellguard::runtime {
namespace {

// The recorder wakes this often: the rings hold seconds of cycles, so latency here costs nothing.
constexpr auto kDrainInterval = std::chrono::milliseconds(20);
constexpr auto kFlushInterval = std::chrono::milliseconds(500);

cyclelog::WriterOptions writer_options(const RecorderOptions& options) {
  cyclelog::WriterOptions w;
  w.max_file_bytes = options.max_file_bytes;
  w.keep_files = options.files_kept;
  w.compression_level = options.compression_level;
  return w;
}

}  // namespace

std::string new_log_path(const std::string& folder) {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char name[64];
  std::strftime(name, sizeof name, "cellguard-%Y%m%d-%H%M%S.log", &utc);
  return (std::filesystem::path(folder) / name).string();
}

Recorder::Recorder(const RecorderOptions& options, const cyclelog::LogHeader& header,
                   handoff::SpscRing<cyclelog::CycleRecord>& records,
                   handoff::SpscRing<cyclelog::LogEvent>& events)
    : options_(options),
      buffer_(std::max(options.buffer_bytes, cyclelog::LogWriter::min_buffer_bytes())),
      writer_(buffer_, writer_options(options)),
      records_(records),
      events_(events),
      record_(std::make_unique<cyclelog::CycleRecord>()) {
  const std::filesystem::path folder = std::filesystem::path(options.path).parent_path();
  if (!folder.empty()) std::filesystem::create_directories(folder);
  (void)writer_.open(options.path, header);
}

std::size_t Recorder::write_events_until(double t_s) noexcept {
  std::size_t written = 0;
  for (;;) {
    if (!event_held_) event_held_ = events_.try_pop(event_);
    if (!event_held_ || !(event_.t_s <= t_s || std::isnan(event_.t_s))) return written;
    (void)writer_.write(event_);
    event_held_ = false;
    ++written;
  }
}

Recorder::~Recorder() {
  for (cyclelog::ConfigSnapshot* snapshot = nullptr; snapshots_.try_pop(snapshot);) delete snapshot;
}

bool Recorder::add_config_snapshot(std::unique_ptr<cyclelog::ConfigSnapshot> snapshot) noexcept {
  if (!snapshots_.try_push(snapshot.get())) return false;
  (void)snapshot.release();  // the ring's entry owns it now
  return true;
}

void Recorder::write_config_snapshots() noexcept {
  for (cyclelog::ConfigSnapshot* taken = nullptr; snapshots_.try_pop(taken);) {
    const std::unique_ptr<cyclelog::ConfigSnapshot> snapshot(taken);
    (void)writer_.write(*snapshot);
    snapshot_version_ = std::max(snapshot_version_, snapshot->config_version);
  }
  // A record of a version without a snapshot (it was dropped) does not look for one at every record.
  snapshot_version_ = std::max(snapshot_version_, record_->config_version);
}

std::size_t Recorder::drain() noexcept {
  // The control thread pushes a cycle's events before its record, with the cycle's time: once a record is
  // taken, every event up to its time is in the ring, and goes into the file before it. The file holds
  // events and records in the order they happened (an event of a later cycle waits for that cycle's
  // record, or for the end).
  std::size_t taken = 0;
  while (records_.try_pop(*record_)) {
    ++taken;
    taken += write_events_until(record_->t_s);
    // A reload's configuration is added before it is published: it is here when its first record is.
    if (record_->config_version > snapshot_version_) write_config_snapshots();
    (void)writer_.write(*record_);
  }
  const std::uint64_t dropped = records_.dropped();
  if (dropped > drops_reported_) {
    cyclelog::LogEvent drop{};
    drop.t_s = record_->t_s;
    drop.kind = static_cast<std::int32_t>(cyclelog::EventKind::kRecordsDropped);
    drop.value = static_cast<std::int64_t>(dropped - drops_reported_);
    (void)drop.text.assign("recorder ring full");
    (void)writer_.write(drop);
    drops_reported_ = dropped;
  }
  const cyclelog::WriterStats& stats = writer_.stats();
  records_written_.store(stats.records_written, std::memory_order_relaxed);
  records_lost_.store(stats.records_lost, std::memory_order_relaxed);
  events_written_.store(stats.events_written, std::memory_order_relaxed);
  write_errors_.store(stats.write_errors, std::memory_order_relaxed);
  last_errno_.store(stats.last_errno, std::memory_order_relaxed);
  return taken;
}

void Recorder::run(const std::atomic<bool>& stop) noexcept {
  auto last_flush = std::chrono::steady_clock::now();
  while (!stop.load(std::memory_order_relaxed)) {
    drain();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_flush >= kFlushInterval) {
      (void)writer_.flush();
      last_flush = now;
    }
    std::this_thread::sleep_for(kDrainInterval);
  }
  drain();
  (void)write_events_until(std::numeric_limits<double>::infinity());
  close();
}

void Recorder::close() noexcept {
  (void)writer_.close();
  const cyclelog::WriterStats& stats = writer_.stats();
  records_written_.store(stats.records_written, std::memory_order_relaxed);
  records_lost_.store(stats.records_lost, std::memory_order_relaxed);
  write_errors_.store(stats.write_errors, std::memory_order_relaxed);
}

RecorderCounters Recorder::counters() const noexcept {
  RecorderCounters c;
  c.records_written = records_written_.load(std::memory_order_relaxed);
  c.records_lost = records_lost_.load(std::memory_order_relaxed);
  c.records_dropped = records_.dropped();
  c.events_written = events_written_.load(std::memory_order_relaxed);
  c.write_errors = write_errors_.load(std::memory_order_relaxed);
  c.last_errno = last_errno_.load(std::memory_order_relaxed);
  return c;
}

}  // namespace cellguard::runtime
