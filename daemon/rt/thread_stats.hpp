#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "daemon/handoff/latest_value.hpp"
#include "daemon/rt/latency_histogram.hpp"
#include "daemon/rt/mode_switches.hpp"

// Per-thread timing and loss statistics of a real-time loop. The loop owns a ThreadStatsRecorder and
// updates its private ThreadStats every cycle without allocating; every N cycles it publishes a copy
// through a LatestValue, from which the supervisor reads a consistent snapshot whenever it likes.
//
// Why a published snapshot and not per-field atomics: relaxed atomics would make each counter readable
// on its own, but not the counters together: the supervisor could see a histogram whose bins do not
// add up to its count, or cycles from one moment and overruns from another, and its percentiles would be
// computed from a mixture. A seqlock snapshot is consistent as a whole, costs the loop one copy of about
// 1 KiB every N cycles, and nothing at all in between.
namespace cellguard::rt {

struct ThreadStats {
  LatencyHistogram wake_latency;  // release -> the loop running
  LatencyHistogram compute;       // the loop body's own time
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;          // late releases (see PeriodicPacer)
  std::uint64_t skipped_releases = 0;  // period boundaries lost to overruns
  std::uint32_t max_consecutive_overruns = 0;
  std::uint64_t missed_messages = 0;  // expected input that did not arrive in time
  std::uint64_t dropped_records = 0;  // records the ring to the recorder had no room for
  std::int64_t last_cycle_ns = 0;     // release time of the last recorded cycle
  // Switches to Cobalt's secondary mode (mode_switches.hpp); 0 where they are not counted.
  std::uint64_t mode_switches = 0;
  ModeSwitchReason last_mode_switch = ModeSwitchReason::none;
};

// Written by the real-time thread only. Every function is noexcept and allocation-free.
class ThreadStatsRecorder {
 public:
  // publish_every: cycles between two publications (>= 1).
  ThreadStatsRecorder(handoff::LatestValue<ThreadStats>& out, std::uint32_t publish_every) noexcept
      : out_(out), publish_every_(publish_every == 0 ? 1 : publish_every) {}

  // One cycle: its release time, wake-up latency and compute time, and the pacer's overrun report for it
  // (skipped releases before this cycle, overruns in a row). Publishes every publish_every cycles.
  void record_cycle(std::int64_t release_ns, std::int64_t wake_latency_ns, std::int64_t compute_ns,
                    std::uint64_t skipped_releases = 0, std::uint32_t consecutive_overruns = 0) noexcept {
    stats_.wake_latency.record(wake_latency_ns);
    stats_.compute.record(compute_ns);
    ++stats_.cycles;
    stats_.last_cycle_ns = release_ns;
    if (skipped_releases > 0) {
      ++stats_.overruns;
      stats_.skipped_releases += skipped_releases;
    }
    if (consecutive_overruns > stats_.max_consecutive_overruns) {
      stats_.max_consecutive_overruns = consecutive_overruns;
    }
    if (++since_publish_ >= publish_every_) publish(release_ns);
  }

  void add_missed_messages(std::uint64_t n = 1) noexcept { stats_.missed_messages += n; }
  // Absolute count, e.g. SpscRing::dropped() of the ring this thread fills.
  void set_dropped_records(std::uint64_t total) noexcept { stats_.dropped_records = total; }
  void add_dropped_records(std::uint64_t n = 1) noexcept { stats_.dropped_records += n; }

  // Publishes now (e.g. when the loop stops), timestamped now_ns.
  void publish(std::int64_t now_ns) noexcept {
    stats_.mode_switches = mode_switches_.switches.load(std::memory_order_relaxed);
    stats_.last_mode_switch =
        static_cast<ModeSwitchReason>(mode_switches_.last_reason.load(std::memory_order_relaxed));
    out_.publish(stats_, now_ns);
    since_publish_ = 0;
  }

  [[nodiscard]] const ThreadStats& stats() const noexcept { return stats_; }

  // Where the SIGDEBUG handler counts this loop's thread (ThreadPolicy::mode_switches); publish() copies it.
  [[nodiscard]] ModeSwitchCounter& mode_switch_counter() noexcept { return mode_switches_; }

 private:
  handoff::LatestValue<ThreadStats>& out_;
  std::uint32_t publish_every_;
  std::uint32_t since_publish_ = 0;
  ThreadStats stats_;
  ModeSwitchCounter mode_switches_;
};

// A status report of one thread, for the supervisor (allocates; never on the real-time path):
//   control: 12500 cycles, overruns 2 (3 releases skipped, at most 1 in a row), missed messages 0, dropped
//   records 0, mode switches 0
//     wake-up latency us: min 2.1  mean 8.4  p50 <= 10  p99 <= 40  p99.9 <= 60  max 57.3
//     compute us:         min ...
std::string format_thread_stats(std::string_view thread_name, const ThreadStats& stats);

// "n/a (posix)" where switches are not counted, else e.g. "3 (last: syscall)".
std::string mode_switches_text(const ThreadStats& stats);

// One histogram's line, as in format_thread_stats ("min .. max" in microseconds).
std::string format_histogram_us(const LatencyHistogram& histogram);

}  // namespace cellguard::rt
