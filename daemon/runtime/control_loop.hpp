#pragma once

// The control thread's loop body (daemon/README.md, "Threads"): wakes on robot state k (or on its own 4 ms
// deadline when none comes), takes the latest sensor frame and the current configuration snapshot, runs
// SafetyController::step, hands the command to the link thread at once, and the record to the recorder.
#include <atomic>
#include <cstdint>

#include "control/safety_controller.hpp"
#include "daemon/handoff/latest_value.hpp"
#include "daemon/handoff/snapshot.hpp"
#include "daemon/handoff/spsc_ring.hpp"
#include "daemon/rt/monotonic_clock.hpp"
#include "daemon/rt/thread_stats.hpp"
#include "daemon/rt/wake_signal.hpp"
#include "daemon/runtime/handoff_types.hpp"
#include "drivers/cyclelog/log_samples.hpp"

namespace cellguard::runtime {

struct ControlLoopIo {
  handoff::LatestValue<RobotSample>& robot;
  rt::WakeSignal& state_ready;
  handoff::LatestValue<SensorSample>& sensor;
  handoff::LatestValue<CommandSample>& command;
  rt::WakeSignal& command_ready;
  handoff::SnapshotExchange<control::ControllerConfig>& config;
  handoff::SpscRing<cyclelog::CycleRecord>& records;
  handoff::SpscRing<cyclelog::LogEvent>& events;
  handoff::LatestValue<ControlStatus>& status;
  std::atomic<std::uint64_t>& heartbeat;  // advanced once per cycle (the watchdog's evidence)
  const std::atomic<bool>& daq_lost;      // set by the supervisor: no sensor frame counts any more
  rt::ThreadStatsRecorder& stats;
};

class ControlLoop {
 public:
  // Own deadline: the period plus this margin after the last fresh state, then every period.
  static constexpr std::int64_t kDeadlineMarginNs = 1'000'000;

  ControlLoop(ControlLoopIo io, rt::MonotonicClock& clock, std::int64_t period_ns);

  // Waits for the next state or the own deadline, then runs one cycle.
  void cycle() noexcept;

  // The control thread's body, on its SCHED_FIFO thread: real-time rules from the first line on (no
  // allocation, lock, log or file; docs/architecture.md). Cycles until `stop` is set, then publishes its
  // final figures. While `stall` is set (a test hook) it sleeps in steps of kStallStepNs instead of
  // cycling, as a thread held up by the host.
  void run(const std::atomic<bool>& stop, const std::atomic<bool>& stall) noexcept;
  static constexpr std::int64_t kStallStepNs = 1'000'000;

  // Test hook (from any thread): the next `cycles` cycles each hand their command to the link `late_ns`
  // after the step (a sleep), as a control thread held up by the host would. Unused: one relaxed load
  // per cycle.
  void make_late(int cycles, std::int64_t late_ns) noexcept {
    late_ns_.store(late_ns, std::memory_order_relaxed);
    late_cycles_.store(cycles, std::memory_order_release);
  }

  std::uint64_t cycles() const noexcept { return cycles_; }
  std::uint64_t stale_cycles() const noexcept { return stale_cycles_; }
  // Cycles that continued from the link's own braking reference (see RobotSample::sent_substituted).
  std::uint64_t adopted_references() const noexcept { return adopted_references_; }
  std::uint64_t failed_sensor_reads() const noexcept { return failed_sensor_reads_; }
  const control::ControllerState& state() const noexcept { return state_; }

 private:
  void compute(std::int64_t release_ns, std::int64_t woke_ns, bool fresh) noexcept;
  void emit_event(double t, cyclelog::EventKind kind, std::int64_t value, int spot,
                  const char* text) noexcept;

  ControlLoopIo io_;
  rt::MonotonicClock& clock_;
  std::int64_t period_ns_;
  std::int64_t deadline_ns_ = 0;
  control::SafetyController controller_;
  control::ControllerState state_;
  control::CycleInput input_;
  control::CycleOutput output_;
  handoff::Sample<RobotSample> robot_{};
  handoff::Sample<SensorSample> sensor_{};
  std::uint64_t last_robot_sequence_ = 0;
  std::int32_t session_id_ = 0;
  bool has_robot_state_ = false;
  std::uint64_t cycles_ = 0;
  std::uint64_t stale_cycles_ = 0;
  std::uint64_t adopted_references_ = 0;
  std::uint64_t failed_sensor_reads_ = 0;
  std::uint64_t config_version_ = 0;
  control::OverrideReason last_override_ = control::OverrideReason::kNone;
  int consecutive_overruns_ = 0;
  std::uint64_t link_rearms_ = 0;  // the link's count of `cellguard reset`s, noted in the log as they come
  std::atomic<int> late_cycles_{0};
  std::atomic<std::int64_t> late_ns_{0};
};

}  // namespace cellguard::runtime
