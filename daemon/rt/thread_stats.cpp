#include "daemon/rt/thread_stats.hpp"

#include <cstdio>

namespace cellguard::rt {

namespace {

double to_us(double ns) { return ns / 1000.0; }
double to_us(std::int64_t ns) { return static_cast<double>(ns) / 1000.0; }

}  // namespace

std::string mode_switches_text(const ThreadStats& s) {
  if (!mode_switches_counted()) return std::string("n/a (") + realtime_platform_name() + ")";
  std::string text = std::to_string(s.mode_switches);
  if (s.mode_switches > 0) text += std::string(" (last: ") + to_string(s.last_mode_switch) + ")";
  return text;
}

std::string format_histogram_us(const LatencyHistogram& h) {
  if (h.count() == 0) return "no samples";
  char line[200];
  std::snprintf(line, sizeof line, "min %.1f  mean %.1f  p50 <= %.1f  p99 <= %.1f  p99.9 <= %.1f  max %.1f",
                to_us(h.min_ns()), to_us(h.mean_ns()), to_us(h.percentile_ns(0.5)),
                to_us(h.percentile_ns(0.99)), to_us(h.percentile_ns(0.999)), to_us(h.max_ns()));
  return line;
}

std::string format_thread_stats(std::string_view thread_name, const ThreadStats& s) {
  char head[320];
  std::snprintf(head, sizeof head,
                ": %llu cycles, overruns %llu (%llu releases skipped, at most %u in a row), missed messages "
                "%llu, dropped records %llu, mode switches %s\n",
                static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.overruns),
                static_cast<unsigned long long>(s.skipped_releases), s.max_consecutive_overruns,
                static_cast<unsigned long long>(s.missed_messages),
                static_cast<unsigned long long>(s.dropped_records), mode_switches_text(s).c_str());
  std::string out(thread_name);
  out += head;
  out += "  wake-up latency us: " + format_histogram_us(s.wake_latency) + "\n";
  out += "  compute us:         " + format_histogram_us(s.compute) + "\n";
  return out;
}

}  // namespace cellguard::rt
