#include "daemon/supervisor/supervisor_loop.hpp"

namespace cellguard::supervisor {

int run_supervisor_loop(ControlServer& server, SignalSet& signals, const SupervisorHooks& hooks,
                        std::chrono::milliseconds tick_interval, const std::atomic<bool>* stop) {
  for (;;) {
    if (stop && stop->load(std::memory_order_acquire)) return 0;
    server.poll_once(tick_interval, signals.fd());
    while (const auto signal = signals.take()) {
      switch (action_for(*signal)) {
        case SignalAction::stop:
          return *signal;
        case SignalAction::reload:
          if (hooks.reload) hooks.reload();
          break;
        case SignalAction::ignore:
          break;
      }
    }
    if (hooks.tick) hooks.tick();
  }
}

}  // namespace cellguard::supervisor
