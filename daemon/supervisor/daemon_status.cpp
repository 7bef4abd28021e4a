#include "daemon/supervisor/daemon_status.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace cellguard::supervisor {
namespace {

std::string printf_string(const char* format, auto... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, format, args...);
  return buffer;
}

std::string number(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  return printf_string("%.*f", decimals, value);
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "-";
  const auto total = static_cast<long long>(seconds);
  const long long h = total / 3600;
  const long long m = (total / 60) % 60;
  const long long s = total % 60;
  if (h > 0) return printf_string("%lldh %02lldm %02llds", h, m, s);
  if (m > 0) return printf_string("%lldm %02llds", m, s);
  return printf_string("%.1fs", seconds);
}

std::string micros(double seconds) { return number(seconds * 1e6, 0); }

std::string stats_us(const DurationStats& d) {
  return micros(d.min_s) + "/" + micros(d.mean_s) + "/" + micros(d.p99_s) + "/" + micros(d.max_s);
}

}  // namespace

const char* to_string(DaemonState state) noexcept {
  switch (state) {
    case DaemonState::starting:
      return "starting";
    case DaemonState::running:
      return "running";
    case DaemonState::stopping:
      return "stopping";
    case DaemonState::fault:
      return "fault";
  }
  return "unknown";
}

std::optional<DaemonState> daemon_state_from_string(const std::string& text) {
  for (DaemonState s :
       {DaemonState::starting, DaemonState::running, DaemonState::stopping, DaemonState::fault}) {
    if (text == to_string(s)) return s;
  }
  return std::nullopt;
}

std::string format_status(const DaemonStatus& s) {
  std::string out;
  out += "cellguardd " + s.version + ": " + to_string(s.state);
  if (!s.state_detail.empty()) out += " (" + s.state_detail + ")";
  out += ", pid " + std::to_string(s.pid) + ", up " + duration(s.uptime_s) + "\n";
  out += "config:   " + s.config_path + " (" + s.config_hash + ")\n";

  const LinkSummary& l = s.link;
  out += "link:     " + l.protocol + " " + l.state;
  if (!l.fault.empty() && l.fault != "none") out += ", fault " + l.fault;
  out += ", quality " + l.quality + " (" + number(l.success_rate * 100.0, 1) + " % fresh, rtt " +
         number(l.rtt_mean_s * 1e3, 2) + " ms), missed " + std::to_string(l.missed_periods) + ", dropped " +
         std::to_string(l.dropped_datagrams) + "\n";
  out += "          late answers " + std::to_string(l.late_answers) + ", held " +
         std::to_string(l.held_answers) + ", send failures " + std::to_string(l.send_failures) +
         ", peer filter failures " + std::to_string(l.peer_filter_failures) + "\n";
  if (l.path.count > 0) {
    const StatePath& p = l.path;
    const auto median_p99 = [](const DurationStats& d) { return micros(d.p50_s) + "/" + micros(d.p99_s); };
    out += "          state to command us p50/p99 " + median_p99(p.total) + ": receive " +
           median_p99(p.receive) + ", to control " + median_p99(p.to_control) + ", step " +
           median_p99(p.step) + ", to link " + median_p99(p.to_link) + ", send " + median_p99(p.send) + "\n";
  }

  out += "danger:   " + s.danger_level + ", CDF_n " + number(s.cdf_n, 3);
  if (s.cdf_n_spot >= 0) out += " (spot " + std::to_string(s.cdf_n_spot) + ")";
  out += ", m " + number(s.m, 3) + ", f " + number(s.f, 3) + "\n";
  out += "override: " + s.override_reason;
  if (s.override_spot >= 0) out += " (spot " + std::to_string(s.override_spot) + ")";
  out += "\n";
  out += "limited:  " + (s.limited.empty() ? std::string("no") : s.limited) + "\n";

  out += "spots:    " + std::to_string(s.spots.size()) + "\n";
  if (!s.spots.empty()) {
    out += printf_string("  %5s  %-22s  %10s  %8s  %s\n", "id", "status", "distance_m", "age_ms", "reason");
    for (const SpotHealth& spot : s.spots) {
      out += printf_string("  %5d  %-22s  %10s  %8s  %s\n", spot.id, spot.status.c_str(),
                           number(spot.distance_m, 3).c_str(), number(spot.age_s * 1e3, 1).c_str(),
                           spot.reason.c_str());
    }
  }

  out += "threads:  " + std::to_string(s.threads.size()) + "\n";
  if (!s.threads.empty()) {
    out += printf_string("  %-10s %10s  %-27s  %-27s %9s %7s %8s %8s\n", "name", "cycles",
                         "wake-up us min/mean/p99/max", "compute us min/mean/p99/max", "overruns", "missed",
                         "dropped", "mode-sw");
    std::string last_switches;
    for (const ThreadTiming& t : s.threads) {
      const std::string switches = t.mode_switches ? std::to_string(*t.mode_switches) : "n/a";
      out += printf_string("  %-10s %10llu  %-27s  %-27s %9llu %7llu %8llu %8s\n", t.name.c_str(),
                           static_cast<unsigned long long>(t.cycles), stats_us(t.wakeup_latency).c_str(),
                           stats_us(t.compute).c_str(), static_cast<unsigned long long>(t.overruns),
                           static_cast<unsigned long long>(t.missed_messages),
                           static_cast<unsigned long long>(t.dropped_records), switches.c_str());
      if (t.mode_switches && *t.mode_switches > 0) {
        last_switches += (last_switches.empty() ? "; last: " : ", ") + t.name + " " + t.last_mode_switch;
      }
    }
    out += s.realtime_platform == "xenomai"
               ? "  mode switches: to secondary mode since start (SIGDEBUG)" + last_switches + "\n"
               : "  mode switches: n/a (" + s.realtime_platform + ")\n";
  }
  return out;
}

std::string format_notify_status(const DaemonStatus& s) {
  std::string out = to_string(s.state);
  if (!s.state_detail.empty()) out += " (" + s.state_detail + ")";
  out += "; link " + s.link.state + " (" + s.link.quality + ")";
  out += "; danger " + s.danger_level;
  if (s.override_reason != "none" && !s.override_reason.empty()) out += "; override " + s.override_reason;
  return out;
}

}  // namespace cellguard::supervisor
