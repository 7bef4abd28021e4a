// The daemon's pacing loop alone: rt::PeriodicPacer on CLOCK_MONOTONIC in an rt::RealtimeThread (SCHED_FIFO
// at the given priority, pinned to one CPU, memory locked as the daemon does), releasing every period for
// a number of cycles. Each wake-up latency (release -> running) goes into a histogram of whole
// microseconds, the same binning as cyclictest's -h, so that tools/bench reads both with the same code and
// compares them with cyclictest run at the same priority, CPU and period.
//
//   bench_loop_timing --priority 75 --cpu 1 --period-us 4000 --cycles 5000
//
// Prints one JSON object on stdout: the scheduling it got (a refused SCHED_FIFO is reported, not hidden),
// the histogram, its overflow count and the maximum, and the daemon's own LatencyHistogram percentiles.
#include <sched.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "daemon/rt/latency_histogram.hpp"
#include "daemon/rt/monotonic_clock.hpp"
#include "daemon/rt/periodic_pacer.hpp"
#include "daemon/rt/realtime_setup.hpp"

namespace {

using namespace cellguard;

struct Options {
  int priority = 75;  // the control thread's priority in config/cellguard.yaml
  int cpu = -1;       // -1: any CPU
  std::int64_t period_us = 4000;
  std::uint64_t cycles = 5000;
  std::size_t histogram_us = 10000;  // bins of 1 us from 0; later wake-ups count as overflow
};

[[noreturn]] void usage(const char* message) {
  std::fprintf(stderr,
               "bench_loop_timing: %s\nusage: bench_loop_timing [--priority P] [--cpu N] [--period-us US] "
               "[--cycles N] [--histogram-us US]\n",
               message);
  std::exit(2);
}

long long number_after(int& i, int argc, char** argv) {
  if (i + 1 >= argc) usage((std::string(argv[i]) + " needs a value").c_str());
  char* end = nullptr;
  const long long value = std::strtoll(argv[++i], &end, 10);
  if (end == argv[i] || *end != '\0') usage((std::string("not a number: ") + argv[i]).c_str());
  return value;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--priority") {
      o.priority = static_cast<int>(number_after(i, argc, argv));
    } else if (arg == "--cpu") {
      o.cpu = static_cast<int>(number_after(i, argc, argv));
    } else if (arg == "--period-us") {
      o.period_us = number_after(i, argc, argv);
    } else if (arg == "--cycles") {
      o.cycles = static_cast<std::uint64_t>(number_after(i, argc, argv));
    } else if (arg == "--histogram-us") {
      o.histogram_us = static_cast<std::size_t>(number_after(i, argc, argv));
    } else {
      usage(("unknown argument " + arg).c_str());
    }
  }
  if (o.priority < 0 || o.priority > 99) usage("--priority must be 0..99");
  if (o.period_us < 100 || o.cycles == 0 || o.histogram_us == 0)
    usage("period >= 100 us, cycles and bins > 0");
  return o;
}

std::string json_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

struct Measurement {
  std::vector<std::uint64_t> bins;  // bins[k]: latencies in [k, k+1) us
  std::uint64_t overflow = 0;
  std::int64_t max_ns = 0;
  std::uint64_t overruns = 0;
  int scheduling = SCHED_OTHER;           // what the pacing thread actually ran with
  rt::LatencyHistogram daemon_histogram;  // what the daemon's thread statistics would report
};

// The loop body: nothing but the wait and the recording, as cyclictest's.
void pace(const Options& o, Measurement& m) {
  m.scheduling = sched_getscheduler(0);
  rt::PeriodicPacer pacer(rt::system_monotonic_clock(), o.period_us * 1000);
  pacer.start();
  for (std::uint64_t k = 0; k < o.cycles; ++k) {
    const rt::PeriodicPacer::Release r = pacer.wait_next();
    const auto us = static_cast<std::size_t>(r.wake_latency_ns / 1000);
    if (us < m.bins.size()) {
      ++m.bins[us];
    } else {
      ++m.overflow;
    }
    if (r.wake_latency_ns > m.max_ns) m.max_ns = r.wake_latency_ns;
    m.daemon_histogram.record(r.wake_latency_ns);
  }
  m.overruns = pacer.overruns();
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  rt::SetupReport report = rt::lock_memory(true);

  Measurement m;
  m.bins.assign(o.histogram_us, 0);  // allocated before the loop starts
  rt::ThreadPolicy policy;
  policy.name = "cg-bench-pace";
  policy.priority = o.priority;
  if (o.cpu >= 0) policy.cpus = {o.cpu};
  rt::RealtimeThread::StartResult started = rt::RealtimeThread::start(policy, true, [&] { pace(o, m); });
  report.merge(started.report);
  if (report.must_stop) {
    std::fprintf(stderr, "bench_loop_timing: %s", report.message().c_str());
    return 1;
  }
  started.thread.join();

  const bool fifo = m.scheduling == SCHED_FIFO;
  std::printf("{\"scheduling\": \"%s\", \"setup_issues\": \"%s\", \"priority\": %d, \"cpu\": %d, ",
              fifo ? "SCHED_FIFO" : "SCHED_OTHER", json_escape(report.message()).c_str(), o.priority, o.cpu);
  std::printf(
      "\"period_us\": %lld, \"cycles\": %llu, \"overruns\": %llu, \"max_us\": %.3f, \"overflow\": %llu, ",
      static_cast<long long>(o.period_us), static_cast<unsigned long long>(o.cycles),
      static_cast<unsigned long long>(m.overruns), static_cast<double>(m.max_ns) / 1000.0,
      static_cast<unsigned long long>(m.overflow));
  std::printf("\"daemon_histogram_us\": {\"p50\": %.1f, \"p99\": %.1f, \"p99.9\": %.1f, \"max\": %.1f}, ",
              static_cast<double>(m.daemon_histogram.percentile_ns(0.5)) / 1000.0,
              static_cast<double>(m.daemon_histogram.percentile_ns(0.99)) / 1000.0,
              static_cast<double>(m.daemon_histogram.percentile_ns(0.999)) / 1000.0,
              static_cast<double>(m.daemon_histogram.max_ns()) / 1000.0);
  // Sparse: [microseconds, count] for every bin that is not empty.
  std::printf("\"histogram\": [");
  const char* separator = "";
  for (std::size_t k = 0; k < m.bins.size(); ++k) {
    if (m.bins[k] == 0) continue;
    std::printf("%s[%zu,%llu]", separator, k, static_cast<unsigned long long>(m.bins[k]));
    separator = ",";
  }
  std::printf("]}\n");
  return 0;
}
