#include "daemon/rt/realtime_setup.hpp"

#include <alloca.h>
#include <semaphore.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <utility>

namespace cellguard::rt {

namespace {

constexpr std::size_t kStackReserve = 64 * 1024;  // kept free below the pre-faulted part
#if defined(__SANITIZE_THREAD__)
// ThreadSanitizer's per-thread state lives in the thread's static TLS, which glibc carves from the stack:
// the configured size (256 KiB) would not hold it. Only builds with -fsanitize=thread (preset tsan).
constexpr std::size_t kSanitizerStackExtra = 8 * 1024 * 1024;
#else
constexpr std::size_t kSanitizerStackExtra = 0;
#endif

int real_mlockall(int flags) { return ::mlockall(flags); }
int real_pthread_setaffinity(pthread_t thread, std::size_t size, const cpu_set_t* set) {
  return ::pthread_setaffinity_np(thread, size, set);
}
int real_getrlimit(int resource, rlimit* limit) {
  return ::getrlimit(static_cast<__rlimit_resource_t>(resource), limit);
}

const PosixCalls kPosixCalls{real_mlockall, ::pthread_create, real_pthread_setaffinity,
                             ::pthread_setschedparam, real_getrlimit};

std::string error_text(int error) {
  const char* name = strerrorname_np(error);
  return std::string(std::strerror(error)) + " (" + (name != nullptr ? name : std::to_string(error)) + ")";
}

std::string limit_value(rlim_t value) { return value == RLIM_INFINITY ? "unlimited" : std::to_string(value); }

std::string rlimit_text(const PosixCalls& calls, int resource, const char* name, const char* unit) {
  rlimit limit{};
  if (calls.getrlimit(resource, &limit) != 0) return std::string(name) + " unknown";
  return std::string(name) + " soft " + limit_value(limit.rlim_cur) + unit + ", hard " +
         limit_value(limit.rlim_max) + unit;
}

bool degradable(int error) { return error == EPERM || error == EACCES || error == ENOMEM || error == EAGAIN; }

// Records a failure; whether the caller may go on depends on the error and the policy.
void add_issue(SetupReport& report, SetupIssue issue, bool allow_degraded, const std::string& consequence) {
  if (allow_degraded && degradable(issue.error)) {
    issue.degraded = true;
    issue.consequence = consequence;
  } else {
    report.must_stop = true;
  }
  report.issues.push_back(std::move(issue));
}

std::string cpus_text(const std::vector<int>& cpus) {
  std::string text;
  for (int cpu : cpus) text += (text.empty() ? "" : ",") + std::to_string(cpu);
  return text;
}

std::string fifo_text(int priority) { return "SCHED_FIFO priority " + std::to_string(priority); }

std::string fifo_range_text() {
  return "SCHED_FIFO priorities are " + std::to_string(sched_get_priority_min(SCHED_FIFO)) + ".." +
         std::to_string(sched_get_priority_max(SCHED_FIFO));
}

// Validation before any system call: a CPU that cpu_set_t cannot hold, a pre-fault larger than the stack.
// (An out-of-range priority is left to the scheduling calls, which refuse it with EINVAL.)
bool check_policy(const ThreadPolicy& policy, SetupReport& report) {
  for (int cpu : policy.cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
      report.issues.push_back({"CPU_SET",
                               "CPU " + std::to_string(cpu),
                               EINVAL,
                               "cpu_set_t holds CPUs 0.." + std::to_string(CPU_SETSIZE - 1) +
                                   "; allowed CPUs " + allowed_cpus_text(),
                               false,
                               {}});
      report.must_stop = true;
    }
  }
  if (policy.stack_size != 0 && policy.prefault_stack != 0 &&
      policy.prefault_stack + kStackReserve > policy.stack_size) {
    report.issues.push_back({"prefault_stack",
                             std::to_string(policy.prefault_stack) + " bytes of a " +
                                 std::to_string(policy.stack_size) + "-byte stack",
                             EINVAL,
                             "at least " + std::to_string(kStackReserve) + " bytes must stay free",
                             false,
                             {}});
    report.must_stop = true;
  }
  return !report.must_stop;
}

// The steps the thread applies to itself: affinity, name, stack.
void apply_in_thread(const ThreadPolicy& policy, bool allow_degraded, const PosixCalls& calls,
                     SetupReport& report) {
  if (!policy.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : policy.cpus) CPU_SET(cpu, &set);
    if (const int error = calls.pthread_setaffinity(pthread_self(), sizeof set, &set); error != 0) {
      add_issue(report,
                {"pthread_setaffinity_np",
                 "CPUs " + cpus_text(policy.cpus),
                 error,
                 "allowed CPUs " + allowed_cpus_text(),
                 false,
                 {}},
                allow_degraded, "thread runs on any allowed CPU");
    }
  }
  if (!policy.name.empty()) {
    // The kernel keeps 15 characters; a failure here only affects tools like top, so it is not reported.
    const std::string name = policy.name.substr(0, 15);
    pthread_setname_np(pthread_self(), name.c_str());
  }
  prefault_stack(policy.prefault_stack);
  if (policy.mode_switches != nullptr) {
    count_mode_switches_of_this_thread(policy.mode_switches);
    if (const int error = warn_on_mode_switches_of_this_thread(); error != 0) {
      report.issues.push_back({"pthread_setmode_np",
                               "PTHREAD_WARNSW",
                               error,
                               {},
                               true,
                               "mode switches of this thread are not counted"});
    }
  }
}

// Shared between the creator and the new thread until the handshake is over.
struct StartContext {
  ThreadPolicy policy;
  bool allow_degraded = false;
  const PosixCalls* calls = nullptr;
  std::function<void()> body;
  SetupReport report;  // written by the thread before it posts `ready`
  bool run = false;    // written by the creator before it posts `go`
  sem_t ready{};
  sem_t go{};
};

void wait_on(sem_t& semaphore) {
  while (sem_wait(&semaphore) != 0 && errno == EINTR) {
  }
}

void* thread_main(void* arg) {
  // Owned by this thread once the creator has posted `go`: the creator does not touch it afterwards.
  StartContext& context = *static_cast<StartContext*>(arg);
  apply_in_thread(context.policy, context.allow_degraded, *context.calls, context.report);
  sem_post(&context.ready);
  wait_on(context.go);
  const bool run = context.run;
  std::function<void()> body = std::move(context.body);
  sem_destroy(&context.ready);
  sem_destroy(&context.go);
  delete &context;
  if (run) body();
  return nullptr;
}

// Attribute steps: each names its call.
bool set_attributes(pthread_attr_t& attr, const ThreadPolicy& policy, bool fifo, SetupReport& report) {
  if (policy.stack_size != 0) {
    // A size the platform refuses stays refused.
    const std::size_t size = policy.stack_size >= static_cast<std::size_t>(PTHREAD_STACK_MIN)
                                 ? policy.stack_size + kSanitizerStackExtra
                                 : policy.stack_size;
    if (const int error = pthread_attr_setstacksize(&attr, size); error != 0) {
      report.issues.push_back({"pthread_attr_setstacksize",
                               std::to_string(policy.stack_size) + " bytes",
                               error,
                               "PTHREAD_STACK_MIN is " + std::to_string(PTHREAD_STACK_MIN),
                               false,
                               {}});
      report.must_stop = true;
      return false;
    }
  }
  if (const int error = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED); error != 0) {
    report.issues.push_back({"pthread_attr_setinheritsched", "PTHREAD_EXPLICIT_SCHED", error, {}, false, {}});
    report.must_stop = true;
    return false;
  }
  const int sched_policy = fifo ? SCHED_FIFO : SCHED_OTHER;
  if (const int error = pthread_attr_setschedpolicy(&attr, sched_policy); error != 0) {
    report.issues.push_back(
        {"pthread_attr_setschedpolicy", fifo ? "SCHED_FIFO" : "SCHED_OTHER", error, {}, false, {}});
    report.must_stop = true;
    return false;
  }
  sched_param param{};
  param.sched_priority = fifo ? policy.priority : 0;
  if (const int error = pthread_attr_setschedparam(&attr, &param); error != 0) {
    report.issues.push_back({"pthread_attr_setschedparam",
                             fifo ? fifo_text(policy.priority) : std::string("SCHED_OTHER priority 0"),
                             error,
                             fifo_range_text(),
                             false,
                             {}});
    report.must_stop = true;
    return false;
  }
  return true;
}

}  // namespace

const PosixCalls& posix_calls() noexcept { return kPosixCalls; }

std::string SetupIssue::message() const {
  std::string text = call + "(" + asked + ") failed: " + error_text(error);
  if (!limits.empty()) text += "; " + limits;
  if (degraded) text += "; degraded: " + consequence;
  return text;
}

std::string SetupReport::message(const std::string& who) const {
  std::string text;
  for (const SetupIssue& issue : issues) {
    if (!who.empty()) text += who + ": ";
    text += issue.message() + "\n";
  }
  return text;
}

void SetupReport::merge(const SetupReport& other) {
  issues.insert(issues.end(), other.issues.begin(), other.issues.end());
  must_stop = must_stop || other.must_stop;
}

std::string allowed_cpus_text() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return "unknown";
  std::string text;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &set)) continue;
    int last = cpu;
    while (last + 1 < CPU_SETSIZE && CPU_ISSET(last + 1, &set)) ++last;
    if (!text.empty()) text += ",";
    text += last > cpu ? std::to_string(cpu) + "-" + std::to_string(last) : std::to_string(cpu);
    cpu = last;
  }
  return text;
}

void prefault_stack(std::size_t bytes) noexcept {
  if (bytes == 0) return;
  // alloca: the memory lies below this frame, where the loop's frames will be. Writing every page makes
  // the kernel map it now instead of at the first deep call of a cycle.
  auto* stack = static_cast<volatile unsigned char*>(alloca(bytes));
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  for (std::size_t i = 0; i < bytes; i += page) stack[i] = 0;
  stack[bytes - 1] = 0;
}

SetupReport lock_memory(bool allow_degraded, const PosixCalls& calls) {
  SetupReport report;
  if (calls.mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int error = errno;
    add_issue(report,
              {"mlockall",
               "MCL_CURRENT | MCL_FUTURE",
               error,
               rlimit_text(calls, RLIMIT_MEMLOCK, "RLIMIT_MEMLOCK", " bytes"),
               false,
               {}},
              allow_degraded, "memory not locked: page faults may delay real-time threads");
  }
  return report;
}

SetupReport apply_to_current_thread(const ThreadPolicy& policy, bool allow_degraded,
                                    const PosixCalls& calls) {
  SetupReport report;
  if (!check_policy(policy, report)) return report;
  sched_param param{};
  param.sched_priority = policy.priority;
  const int sched_policy = policy.priority > 0 ? SCHED_FIFO : SCHED_OTHER;
  if (const int error = calls.pthread_setschedparam(pthread_self(), sched_policy, &param); error != 0) {
    add_issue(report,
              {"pthread_setschedparam",
               policy.priority > 0 ? fifo_text(policy.priority) : std::string("SCHED_OTHER"),
               error,
               error == EINVAL ? fifo_range_text() : rlimit_text(calls, RLIMIT_RTPRIO, "RLIMIT_RTPRIO", ""),
               false,
               {}},
              allow_degraded, "thread keeps its scheduling (SCHED_OTHER)");
  }
  if (report.must_stop) return report;
  apply_in_thread(policy, allow_degraded, calls, report);
  return report;
}

RealtimeThread::StartResult RealtimeThread::start(const ThreadPolicy& policy, bool allow_degraded,
                                                  std::function<void()> body, const PosixCalls& calls) {
  StartResult result;
  if (!check_policy(policy, result.report)) return result;

  if (policy.mode_switches != nullptr) {
    if (const int error = prepare_mode_switch_counting(); error != 0) {
      result.report.issues.push_back(
          {"sigaction", "SIGDEBUG", error, {}, true, "mode switches are not counted"});
    }
  }

  auto context = std::make_unique<StartContext>();
  context->policy = policy;
  context->allow_degraded = allow_degraded;
  context->calls = &calls;
  context->body = std::move(body);
  sem_init(&context->ready, 0, 0);
  sem_init(&context->go, 0, 0);

  // SCHED_FIFO from the first instruction; if the system refuses it and degrading is allowed, the same
  // thread is created SCHED_OTHER.
  const bool fifo = policy.priority > 0;
  pthread_t handle{};
  int error = 0;
  for (bool try_fifo : {fifo, false}) {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    const bool attributes_ok = set_attributes(attr, policy, try_fifo, result.report);
    if (attributes_ok) error = calls.pthread_create(&handle, &attr, thread_main, context.get());
    pthread_attr_destroy(&attr);
    if (!attributes_ok) break;
    if (error == 0) break;
    const std::string asked = (try_fifo ? fifo_text(policy.priority) : std::string("SCHED_OTHER")) +
                              ", PTHREAD_EXPLICIT_SCHED, stack " + std::to_string(policy.stack_size) +
                              " bytes";
    add_issue(result.report,
              {"pthread_create",
               asked,
               error,
               try_fifo ? rlimit_text(calls, RLIMIT_RTPRIO, "RLIMIT_RTPRIO", "") +
                              rlimit_text(calls, RLIMIT_NPROC, "; RLIMIT_NPROC", "")
                        : rlimit_text(calls, RLIMIT_NPROC, "RLIMIT_NPROC", ""),
               false,
               {}},
              allow_degraded && try_fifo, "thread runs SCHED_OTHER");
    if (result.report.must_stop || !try_fifo) break;
  }
  if (result.report.must_stop || error != 0) {
    result.report.must_stop = true;
    sem_destroy(&context->ready);
    sem_destroy(&context->go);
    return result;
  }

  StartContext* shared = context.release();  // the thread deletes it
  wait_on(shared->ready);
  result.report.merge(shared->report);
  shared->run = !result.report.must_stop;
  sem_post(&shared->go);  // after this, `shared` belongs to the thread
  if (result.report.must_stop) {
    pthread_join(handle, nullptr);
    return result;
  }
  result.thread.handle_ = handle;
  result.thread.joinable_ = true;
  return result;
}

RealtimeThread::RealtimeThread(RealtimeThread&& other) noexcept
    : handle_(other.handle_), joinable_(std::exchange(other.joinable_, false)) {}

RealtimeThread& RealtimeThread::operator=(RealtimeThread&& other) noexcept {
  if (this != &other) {
    join();
    handle_ = other.handle_;
    joinable_ = std::exchange(other.joinable_, false);
  }
  return *this;
}

RealtimeThread::~RealtimeThread() { join(); }

void RealtimeThread::join() noexcept {
  if (joinable_) {
    pthread_join(handle_, nullptr);
    joinable_ = false;
  }
}

}  // namespace cellguard::rt
