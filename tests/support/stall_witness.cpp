// stall_witness: an independent witness of host stalls for tools/run-tests. It sleeps in 1 ms steps at
// SCHED_FIFO 95, above every thread of the daemon (cg-link 80) and of the tests' own monitors (90), and
// writes one line "<begin_ns> <end_ns>" (CLOCK_REALTIME, so that a shell's `date +%s%N` compares with it) for
// every wake-up more than --late-ms late: a timing test that failed is retried only when such a stall
// overlaps its run. Runs until SIGTERM or SIGINT.
#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

namespace {

std::atomic<bool> stop{false};

void on_signal(int) { stop.store(true); }

std::int64_t now_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

int usage(const char* message) {
  std::fprintf(stderr,
               "%s%sUsage: stall_witness --out FILE [--late-ms MS]\n"
               "Writes one line \"<begin_ns> <end_ns>\" (CLOCK_REALTIME) per wake-up of a 1 ms SCHED_FIFO 95 "
               "sleeper that came more than MS (default 1.0) late, until SIGTERM.\n",
               message, *message != '\0' ? "\n" : "");
  return *message != '\0' ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out;
  double late_ms = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return usage("");
    if (i + 1 >= argc) return usage(("stall_witness: " + arg + " needs a value or is unknown").c_str());
    if (arg == "--out") {
      out = argv[++i];
    } else if (arg == "--late-ms") {
      char* end = nullptr;
      late_ms = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0' || !(late_ms > 0.0))
        return usage("stall_witness: --late-ms must be > 0");
    } else {
      return usage(("stall_witness: unknown option " + arg).c_str());
    }
  }
  if (out.empty()) return usage("stall_witness: --out FILE is required");
  std::FILE* file = std::fopen(out.c_str(), "w");
  if (file == nullptr) {
    std::fprintf(stderr, "stall_witness: cannot write %s: %s\n", out.c_str(), std::strerror(errno));
    return 1;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  (void)mlockall(MCL_CURRENT | MCL_FUTURE);
  sched_param p{};
  p.sched_priority = 95;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
    std::fprintf(file, "# no SCHED_FIFO (%s): a witness at normal priority\n", std::strerror(errno));
  }
  std::fflush(file);
  const auto late_ns = static_cast<std::int64_t>(late_ms * 1e6);
  std::int64_t next = now_ns(CLOCK_MONOTONIC);
  while (!stop.load()) {
    next += 1'000'000;
    const timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    const std::int64_t late = now_ns(CLOCK_MONOTONIC) - next;
    if (late > late_ns) {
      const std::int64_t end = now_ns(CLOCK_REALTIME);
      // The stall began when the sleeper should have woken (1 ms period before the late wake-up at most).
      std::fprintf(file, "%lld %lld\n", static_cast<long long>(end - late - 1'000'000),
                   static_cast<long long>(end));
      std::fflush(file);
      next = now_ns(CLOCK_MONOTONIC);
    }
  }
  std::fclose(file);
  return 0;
}
