#pragma once

// The test-only seam of runtime::Daemon: hooks that stall or delay a thread, make the DAQ fail, run code
// once the threads started, and read figures the status does not show. Only tests and benchmarks include
// this header; a production caller sees none of it in daemon.hpp. Every hook is off unless called, and an
// unused hook costs its thread one relaxed load per cycle.
#include <cstdint>
#include <functional>

#include "drivers/daq/daq_error.hpp"

namespace cellguard::runtime {

class Daemon;

class DaemonTestAccess {
 public:
  DaemonTestAccess() = delete;

  // Stall the sensor thread (it stops delivering frames) or the control thread (it stops answering
  // states: the link brakes on its own) until released; a stalled thread sleeps in 1 ms steps.
  static void stall_sensor(Daemon& daemon, bool stalled) noexcept;
  static void stall_control(Daemon& daemon, bool stalled) noexcept;
  // The next `cycles` control cycles each answer `late_ns` after their step (a late control thread: the
  // link brakes on its own, the cycles are overruns).
  static void make_control_late(Daemon& daemon, int cycles, std::int64_t late_ns) noexcept;
  // Every DAQ read (or the start in run()) fails with `error` until called with daq::DaqError::ok. An
  // injected timeout waits a scan period, as a real one does.
  static void inject_daq_error(Daemon& daemon, daq::DaqError error) noexcept;
  static void inject_daq_start_error(Daemon& daemon, daq::DaqError error) noexcept;
  // Runs on run()'s thread once every thread has started; may throw. Set it before run().
  static void on_threads_started(Daemon& daemon, std::function<void()> hook);

  // Failed DAQ reads so far (the supervisor logs them; status shows a lost DAQ as a fault).
  static std::uint64_t daq_read_errors(const Daemon& daemon) noexcept;
  // The newest configuration version the supervisor published (1: the one loaded at start, +1 per
  // applied reload) and the one the control thread last reported using (0: none yet; reported every
  // 25 cycles).
  struct ConfigVersions {
    std::uint64_t published = 0;
    std::uint64_t control = 0;
  };
  static ConfigVersions config_versions(const Daemon& daemon);
};

}  // namespace cellguard::runtime
