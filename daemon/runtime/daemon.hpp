#pragma once

// cellguardd as an object: the threads and parts of daemon/README.md, built from one configuration file.
// Construction loads and validates the whole configuration and opens the devices and sockets (errors name
// file, line and key, or the device); run() starts the real-time threads, serves the control socket and
// the signals on the calling (main) thread until SIGTERM/SIGINT or request_stop(), and shuts down cleanly.
// The constructor blocks SIGTERM, SIGINT and SIGHUP in the calling thread (so that every thread started
// later inherits the mask) and run() takes them from a signalfd; in-process users stop it with
// request_stop() or by sending the process one of those signals.
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "daemon/supervisor/control_protocol.hpp"
#include "daemon/supervisor/daemon_status.hpp"
#include "daemon/supervisor/reload_outcome.hpp"

namespace spdlog {
class logger;
}

namespace cellguard::daq {
class ScanSource;
}

namespace cellguard::runtime {

// A device the daemon needs (the DAQ board) cannot be opened or started: cellguardd exits 4 with it.
class DeviceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DaemonOptions {
  std::string config_path;
  // Where the supervisor and the set-up log (cellguardd's main passes make_daemon_logger(),
  // daemon/runtime/daemon_logger.hpp; the demo its own, quieter one). Null: the Daemon makes one with
  // make_daemon_logger(). The real-time threads never log.
  std::shared_ptr<spdlog::logger> logger;
  // Replaces the DAQ source of the configuration (tests: a source that can be made to stall). Not owned.
  daq::ScanSource* scan_source = nullptr;
  // Overrides of the configuration, for tests and the demo (empty / 0: as configured).
  std::string socket_path;
  std::string scenario_path;          // the task (before daemon.task), and the simulated cell's scenario
  std::uint64_t simulation_seed = 1;  // the simulated DAQ's sensor noise and update phases
  std::string log_path;               // the log file itself (default: a new file in the recorder folder)
  std::uint16_t bind_port = 0;        // 0: as configured; the bound port is bound_port()
  bool bind_any_port = false;         // bind port 0 (the kernel picks; see bound_port())
  bool egm = false;                   // run the EGM link whatever daemon.link.protocol says (the demo)
  // Run the three real-time threads on this CPU (-1: any) whatever daemon.threads says (the benchmark
  // compares thread layouts in one process).
  std::optional<int> realtime_cpu;
  // Serve the view (daemon.view) whatever daemon.view.enabled says, on any free port when the configured
  // one is taken (the demo).
  bool view = false;
};

class Daemon {
 public:
  explicit Daemon(const DaemonOptions& options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Returns the process exit code: 0 after a clean stop.
  int run();
  // From any thread: ends run() as SIGTERM does.
  void request_stop() noexcept;

  // True once the real-time threads run (READY=1 has been sent).
  bool ready() const noexcept;
  std::uint16_t bound_port() const noexcept;
  const std::string& socket_path() const noexcept;
  const std::string& log_path() const noexcept;
  // The view's address (http://address:port/); empty when it is off.
  std::string view_url() const;

  supervisor::DaemonStatus status() const;
  supervisor::ReloadOutcome reload();
  // `cellguard reset`: re-arms the link after a latched fault once its cause has gone (from any thread).
  supervisor::ResetOutcome reset();

  // The set-up report of the real-time threads (degraded scheduling, refused mlockall), empty when all
  // succeeded. Valid after run() started the threads.
  std::string realtime_report() const;

 private:
  // The tests' hooks (stalled or late threads, a failing DAQ) and figures: daemon/runtime/testing/.
  friend class DaemonTestAccess;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellguard::runtime
