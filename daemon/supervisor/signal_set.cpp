#include "daemon/supervisor/signal_set.hpp"

#include <poll.h>
#include <pthread.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <system_error>

namespace cellguard::supervisor {
namespace {

sigset_t supervisor_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  return set;
}

}  // namespace

SignalAction action_for(int signal_number) noexcept {
  switch (signal_number) {
    case SIGTERM:
    case SIGINT:
      return SignalAction::stop;
    case SIGHUP:
      return SignalAction::reload;
    default:
      return SignalAction::ignore;
  }
}

SignalSet::SignalSet() {
  const sigset_t set = supervisor_signals();
  if (const int rc = pthread_sigmask(SIG_BLOCK, &set, nullptr); rc != 0) {
    throw std::system_error(rc, std::generic_category(), "pthread_sigmask");
  }
  fd_ = ::signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "signalfd");
}

SignalSet::~SignalSet() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<int> SignalSet::take() {
  signalfd_siginfo info{};
  for (;;) {
    const ssize_t n = ::read(fd_, &info, sizeof info);
    if (n == static_cast<ssize_t>(sizeof info)) return static_cast<int>(info.ssi_signo);
    if (n < 0 && errno == EINTR) continue;
    return std::nullopt;
  }
}

std::optional<int> SignalSet::wait(std::chrono::milliseconds timeout) {
  if (auto signal = take()) return signal;
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
  return take();
}

}  // namespace cellguard::supervisor
