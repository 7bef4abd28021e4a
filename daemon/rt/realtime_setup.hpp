#pragma once

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "daemon/rt/mode_switches.hpp"

// Real-time set-up of the process and its threads, done once at start-up and plainly:
//   1. lock_memory(): mlockall(MCL_CURRENT | MCL_FUTURE), so that no page of the process is paged out
//      or faulted in lazily later (new thread stacks and heap growth are locked as they are mapped);
//   2. RealtimeThread::start(): a thread created with explicit attributes (stack size,
//      PTHREAD_EXPLICIT_SCHED, SCHED_FIFO and its priority), which then pins itself to its CPUs, names
//      itself, touches its stack and (Xenomai) asks for mode-switch notifications before the body runs.
// Every failure is reported as a SetupIssue naming the call, what was asked, the error and the limits
// that explain it. Permission and resource failures (EPERM, EACCES, ENOMEM, EAGAIN) are what an
// unprivileged or development host produces: with allow_degraded the caller may continue (the thread runs
// SCHED_OTHER, or memory stays unlocked) and the report says so; otherwise it must stop. Invalid requests
// (a priority outside 1..99, a CPU that does not exist) are configuration errors and always stop.
namespace cellguard::rt {

struct ThreadPolicy {
  std::string name;                         // pthread_setname_np: at most 15 characters are kept
  int priority = 0;                         // SCHED_FIFO priority 1..99; 0: an ordinary SCHED_OTHER thread
  std::vector<int> cpus;                    // CPU affinity; empty: any CPU
  std::size_t stack_size = 512 * 1024;      // bytes; 0: the system default
  std::size_t prefault_stack = 256 * 1024;  // bytes of stack touched at thread start (< stack_size - 64 KiB)
  // Where the thread's switches to Cobalt's secondary mode are counted (mode_switches.hpp); nullptr: not
  // counted. Under Xenomai the thread asks for PTHREAD_WARNSW as the last step of its set-up.
  ModeSwitchCounter* mode_switches = nullptr;
};

struct SetupIssue {
  std::string call;         // the call that failed, e.g. "pthread_create"
  std::string asked;        // what was asked, e.g. "SCHED_FIFO priority 80, PTHREAD_EXPLICIT_SCHED"
  int error = 0;            // the errno value
  std::string limits;       // limits that explain the failure, e.g. "RLIMIT_RTPRIO soft 0, hard 0"
  bool degraded = false;    // the caller continues without what was asked
  std::string consequence;  // when degraded: what runs instead, e.g. "thread runs SCHED_OTHER"

  // "pthread_create(SCHED_FIFO priority 80, ...) failed: Operation not permitted (EPERM); RLIMIT_RTPRIO
  //  soft 0, hard 0; degraded: thread runs SCHED_OTHER"
  [[nodiscard]] std::string message() const;
};

struct SetupReport {
  std::vector<SetupIssue> issues;
  bool must_stop = false;  // an issue that allow_degraded does not cover

  [[nodiscard]] bool ok() const noexcept { return issues.empty(); }
  [[nodiscard]] bool degraded() const noexcept { return !issues.empty() && !must_stop; }
  // One line per issue, prefixed with `who` (e.g. the thread name) when given.
  [[nodiscard]] std::string message(const std::string& who = {}) const;
  void merge(const SetupReport& other);
};

// The system calls the set-up makes, replaceable so that tests can make them fail. posix_calls() are the
// real ones.
struct PosixCalls {
  int (*mlockall)(int flags);  // returns 0 or -1 with errno
  int (*pthread_create)(pthread_t*, const pthread_attr_t*, void* (*)(void*), void*);  // returns the error
  int (*pthread_setaffinity)(pthread_t, std::size_t, const cpu_set_t*);               // returns the error
  int (*pthread_setschedparam)(pthread_t, int, const sched_param*);                   // returns the error
  int (*getrlimit)(int resource, rlimit* limit);                                      // 0 or -1
};
const PosixCalls& posix_calls() noexcept;

// mlockall(MCL_CURRENT | MCL_FUTURE). On failure the issue names RLIMIT_MEMLOCK.
SetupReport lock_memory(bool allow_degraded, const PosixCalls& calls = posix_calls());

// Applies a policy to the calling thread (e.g. the main thread): pthread_setschedparam, affinity, name,
// stack pre-faulting. With allow_degraded a refused SCHED_FIFO leaves the thread as it was.
SetupReport apply_to_current_thread(const ThreadPolicy& policy, bool allow_degraded,
                                    const PosixCalls& calls = posix_calls());

// Touches `bytes` of the calling thread's stack, so that the pages exist (and, after mlockall, stay)
// before the loop needs them.
void prefault_stack(std::size_t bytes) noexcept;

// A joinable thread started with a ThreadPolicy. Move-only; joins in its destructor.
class RealtimeThread {
 public:
  struct StartResult;

  RealtimeThread() = default;
  RealtimeThread(RealtimeThread&& other) noexcept;
  RealtimeThread& operator=(RealtimeThread&& other) noexcept;
  RealtimeThread(const RealtimeThread&) = delete;
  RealtimeThread& operator=(const RealtimeThread&) = delete;
  ~RealtimeThread();

  // Creates the thread and waits until it has applied its policy. When the report says must_stop, the
  // body never runs and the returned thread is not joinable; otherwise the body runs (possibly degraded,
  // see the report). The body must not throw.
  static StartResult start(const ThreadPolicy& policy, bool allow_degraded, std::function<void()> body,
                           const PosixCalls& calls = posix_calls());

  [[nodiscard]] bool joinable() const noexcept { return joinable_; }
  [[nodiscard]] pthread_t native_handle() const noexcept { return handle_; }
  void join() noexcept;

 private:
  pthread_t handle_{};
  bool joinable_ = false;
};

struct RealtimeThread::StartResult {
  RealtimeThread thread;
  SetupReport report;
};

// The allowed CPUs of the process, e.g. "0-1" or "0,2,3" (for messages).
std::string allowed_cpus_text();

}  // namespace cellguard::rt
