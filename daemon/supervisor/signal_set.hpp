#pragma once

#include <chrono>
#include <optional>

// SIGTERM, SIGINT and SIGHUP delivered to the supervisor loop instead of asynchronous handlers: they are
// blocked in every thread and read from a signalfd, which the loop polls together with the control socket.
namespace cellguard::supervisor {

enum class SignalAction { stop, reload, ignore };

// SIGTERM, SIGINT: stop; SIGHUP: reload.
SignalAction action_for(int signal_number) noexcept;

class SignalSet {
 public:
  // Blocks the three signals in the calling thread and opens the signalfd. Construct it in main() before
  // any thread starts: threads inherit the mask, so no thread (real-time ones included) is ever
  // interrupted by them. Throws std::system_error.
  SignalSet();
  // Closes the signalfd; the signals stay blocked, so one arriving during shutdown does not kill the
  // process half-way.
  ~SignalSet();
  SignalSet(const SignalSet&) = delete;
  SignalSet& operator=(const SignalSet&) = delete;

  int fd() const { return fd_; }

  // The next pending signal, without waiting.
  std::optional<int> take();
  // The next signal, waiting up to `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout);

 private:
  int fd_ = -1;
};

}  // namespace cellguard::supervisor
