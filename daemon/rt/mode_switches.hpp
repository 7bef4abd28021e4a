#pragma once

#include <csignal>
#include <cstdint>

#include <atomic>

// Switches of a real-time thread from Xenomai Cobalt's primary (real-time) mode to secondary (Linux) mode.
//
// Under Cobalt a thread that asks for PTHREAD_WARNSW (pthread_setmode_np) gets SIGDEBUG (SIGXCPU) each time
// it leaves primary mode; si_value carries a marker and the reason. The handler installed here finds the
// thread's counter through a thread-local pointer and increments it: no lock, no allocation, only
// lock-free atomics, so it is async-signal-safe (a switch of a thread without a counter is dropped: it is
// never fatal). Notifications that are not switches (memory not locked,
// watchdog, lock imbalance ...) and signals not sent by Cobalt go to the handler that was there before
// (Cobalt's own, which reports them and ends the process as Cobalt does without this one).
//
// On the POSIX platform, and in a process of a Xenomai build that is not linked as a Cobalt application
// (the offline tools, the tests, the in-process demo), nothing asks for the notifications: the counters
// exist and stay 0, and mode_switches_counted() says false.
namespace cellguard::rt {

// Cobalt's SIGDEBUG reasons that are switches to secondary mode (include/cobalt/uapi/signal.h).
enum class ModeSwitchReason : int {
  none = 0,
  signal = 1,   // SIGDEBUG_MIGRATE_SIGNAL: a Linux signal had to be handled
  syscall = 2,  // SIGDEBUG_MIGRATE_SYSCALL: a Linux system call
  fault = 3,    // SIGDEBUG_MIGRATE_FAULT: a processor fault (e.g. a page fault)
};

const char* to_string(ModeSwitchReason reason) noexcept;

// Cobalt's layout of si_value.sival_int for SIGDEBUG: the marker in the upper 16 bits, the reason in the
// lower 8 (checked against Cobalt's own macros in the Xenomai build).
inline constexpr std::uint32_t kSigdebugMarker = 0xfccf0000U;
inline constexpr std::uint32_t kSigdebugMarkerMask = 0xffff0000U;
inline constexpr std::uint32_t kSigdebugReasonMask = 0xffU;

struct ModeSwitchCounter {
  std::atomic<std::uint64_t> switches{0};
  std::atomic<int> last_reason{static_cast<int>(ModeSwitchReason::none)};
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the SIGDEBUG handler may only touch lock-free atomics");

// The calling thread's switches go to `counter` from now on (nullptr: nowhere). Call it on the thread.
void count_mode_switches_of_this_thread(ModeSwitchCounter* counter) noexcept;

// Installs the handler for `signal_number` once per process (later calls with the same number do nothing).
// Returns 0 or the errno of sigaction. The daemon passes SIGDEBUG; tests may pass another signal.
int install_mode_switch_handler(int signal_number) noexcept;

// The handler itself (SA_SIGINFO), exposed so that tests can check what it does with a given siginfo.
void on_mode_switch_signal(int signal_number, siginfo_t* info, void* context) noexcept;

// True in a process linked as a Cobalt application (cellguardd of a CELLGUARD_RT=xenomai build).
bool mode_switches_counted() noexcept;

// In a Cobalt application: installs the handler for SIGDEBUG (at start-up, before the threads ask for the
// notifications). Returns 0 (also when nothing is counted, see mode_switches_counted) or the errno.
int prepare_mode_switch_counting() noexcept;

// In a Cobalt application: asks Cobalt to notify the calling thread's switches
// (pthread_setmode_np(0, PTHREAD_WARNSW, NULL)). Returns 0 (also when nothing is counted) or the error.
int warn_on_mode_switches_of_this_thread() noexcept;

// "posix" or "xenomai": the platform whose threads run this process.
const char* realtime_platform_name() noexcept;

}  // namespace cellguard::rt
