#include "daemon/rt/mode_switches.hpp"

#include <pthread.h>

#include <cerrno>
#include <csignal>
#include <mutex>

#if defined(CELLGUARD_RT_XENOMAI)
// Weak: the offline tools and tests of a Xenomai build link this library without libcobalt, and there the
// address is null. Only cellguardd is linked as a Cobalt application (cmake/RealtimePlatform.cmake).
extern "C" int pthread_setmode_np(int clrmask, int setmask, int* mode_r) __attribute__((weak));

static_assert(SIGDEBUG == SIGXCPU);
static_assert(cellguard::rt::kSigdebugMarker == sigdebug_marker);
static_assert(static_cast<int>(cellguard::rt::ModeSwitchReason::signal) == SIGDEBUG_MIGRATE_SIGNAL);
static_assert(static_cast<int>(cellguard::rt::ModeSwitchReason::syscall) == SIGDEBUG_MIGRATE_SYSCALL);
static_assert(static_cast<int>(cellguard::rt::ModeSwitchReason::fault) == SIGDEBUG_MIGRATE_FAULT);
#endif

namespace cellguard::rt {

namespace {

// constinit and trivial: read in the signal handler without any lazy initialisation.
constinit thread_local ModeSwitchCounter* this_thread_counter = nullptr;

// Written once by install_mode_switch_handler (under the mutex, before the handler can run), then only read.
struct sigaction previous_action {};
std::atomic<int> installed_signal{0};
std::mutex install_mutex;

void forward_to_previous(int signal_number, siginfo_t* info, void* context) noexcept {
  if ((previous_action.sa_flags & SA_SIGINFO) != 0 && previous_action.sa_sigaction != nullptr) {
    previous_action.sa_sigaction(signal_number, info, context);
  } else if (previous_action.sa_handler == SIG_DFL) {
    // The default action (for SIGXCPU: end the process with a core dump), as without this handler.
    ::signal(signal_number, SIG_DFL);
    ::raise(signal_number);
  } else if (previous_action.sa_handler != SIG_IGN) {
    previous_action.sa_handler(signal_number);
  }
}

ModeSwitchReason switch_reason(const siginfo_t& info) noexcept {
  const auto code = static_cast<std::uint32_t>(info.si_value.sival_int);
  if ((code & kSigdebugMarkerMask) != kSigdebugMarker) return ModeSwitchReason::none;
  const auto reason = static_cast<int>(code & kSigdebugReasonMask);
  switch (reason) {
    case static_cast<int>(ModeSwitchReason::signal):
    case static_cast<int>(ModeSwitchReason::syscall):
    case static_cast<int>(ModeSwitchReason::fault):
      return static_cast<ModeSwitchReason>(reason);
    default:
      return ModeSwitchReason::none;
  }
}

}  // namespace

const char* to_string(ModeSwitchReason reason) noexcept {
  switch (reason) {
    case ModeSwitchReason::none:
      return "none";
    case ModeSwitchReason::signal:
      return "signal";
    case ModeSwitchReason::syscall:
      return "syscall";
    case ModeSwitchReason::fault:
      return "fault";
  }
  return "unknown";
}

void count_mode_switches_of_this_thread(ModeSwitchCounter* counter) noexcept {
  this_thread_counter = counter;
}

void on_mode_switch_signal(int signal_number, siginfo_t* info, void* context) noexcept {
  const ModeSwitchReason reason = info != nullptr ? switch_reason(*info) : ModeSwitchReason::none;
  if (reason == ModeSwitchReason::none) {
    forward_to_previous(signal_number, info, context);
    return;
  }
  // A switch is never fatal: a thread without a counter (none of the daemon's) is not counted.
  ModeSwitchCounter* counter = this_thread_counter;
  if (counter == nullptr) return;
  counter->switches.fetch_add(1, std::memory_order_relaxed);
  counter->last_reason.store(static_cast<int>(reason), std::memory_order_relaxed);
}

int install_mode_switch_handler(int signal_number) noexcept {
  const std::lock_guard<std::mutex> lock(install_mutex);
  if (installed_signal != 0) return installed_signal == signal_number ? 0 : EBUSY;
  struct sigaction action {};
  action.sa_sigaction = on_mode_switch_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_SIGINFO | SA_RESTART;
  if (::sigaction(signal_number, &action, &previous_action) != 0) return errno;
  installed_signal = signal_number;
  return 0;
}

bool mode_switches_counted() noexcept {
#if defined(CELLGUARD_RT_XENOMAI)
  return pthread_setmode_np != nullptr;
#else
  return false;
#endif
}

int prepare_mode_switch_counting() noexcept {
#if defined(CELLGUARD_RT_XENOMAI)
  if (mode_switches_counted()) return install_mode_switch_handler(SIGDEBUG);
#endif
  return 0;
}

int warn_on_mode_switches_of_this_thread() noexcept {
#if defined(CELLGUARD_RT_XENOMAI)
  if (!mode_switches_counted()) return 0;
  // Without this handler Cobalt's would end the process at the first switch.
  if (installed_signal.load() != SIGDEBUG) return ENOTSUP;
  return pthread_setmode_np(0, PTHREAD_WARNSW, nullptr);
#else
  return 0;
#endif
}

const char* realtime_platform_name() noexcept { return mode_switches_counted() ? "xenomai" : "posix"; }

}  // namespace cellguard::rt
