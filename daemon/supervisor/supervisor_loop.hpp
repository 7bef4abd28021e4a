#pragma once

#include <atomic>
#include <chrono>
#include <functional>

#include "daemon/supervisor/control_server.hpp"
#include "daemon/supervisor/signal_set.hpp"

// The supervisor thread's loop: serves the control socket, turns SIGHUP into a reload and SIGTERM/SIGINT
// into the end of the loop, and calls a periodic hook (watchdog, STATUS=).
namespace cellguard::supervisor {

struct SupervisorHooks {
  std::function<void()> reload;  // on SIGHUP
  std::function<void()> tick;    // after every wake-up, at least every tick_interval
};

// Runs until SIGTERM or SIGINT (returns that signal number) or until `stop` becomes true (returns 0; it
// is checked at every wake-up, so at least every tick_interval). Exceptions of the hooks propagate.
int run_supervisor_loop(ControlServer& server, SignalSet& signals, const SupervisorHooks& hooks,
                        std::chrono::milliseconds tick_interval, const std::atomic<bool>* stop = nullptr);

}  // namespace cellguard::supervisor
