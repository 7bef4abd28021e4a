#include "daemon/plant/prometheus_text.hpp"

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string_view>
#include <tuple>
#include <utility>

namespace cellguard::plant {
namespace {

class Writer {
 public:
  // A metric's # HELP and # TYPE lines.
  void family(std::string_view name, std::string_view type, std::string_view help) {
    text_ += "# HELP cellguard_";
    text_ += name;
    text_ += ' ';
    text_ += help;
    text_ += "\n# TYPE cellguard_";
    text_ += name;
    text_ += ' ';
    text_ += type;
    text_ += '\n';
  }
  // One sample; `labels` is `key="value",...` without braces, or empty.
  void sample(std::string_view name, const std::string& labels, double value) {
    text_ += "cellguard_";
    text_ += name;
    if (!labels.empty()) text_ += "{" + labels + "}";
    text_ += ' ';
    text_ += number(value);
    text_ += '\n';
  }
  // One-hot: the given value 1, the others listed 0 (a value outside the list still gets its 1).
  void one_hot(std::string_view name, std::string_view label, const std::string& value,
               std::initializer_list<const char*> values) {
    bool listed = false;
    for (const char* v : values) {
      listed = listed || value == v;
      sample(name, label_text(label, v), value == v ? 1.0 : 0.0);
    }
    if (!listed) sample(name, label_text(label, value), 1.0);
  }
  static std::string label_text(std::string_view key, std::string_view value) {
    std::string out(key);
    out += "=\"";
    for (const char c : value) {
      if (c == '\\' || c == '"') out += '\\';
      if (c == '\n') {
        out += "\\n";
        continue;
      }
      out += c;
    }
    return out + "\"";
  }
  std::string& text() { return text_; }

 private:
  static std::string number(double value) {
    if (std::isnan(value)) return "NaN";
    if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.9g", value);
    return buffer;
  }
  std::string text_;
};

}  // namespace

std::string prometheus_text(const supervisor::DaemonStatus& s) {
  Writer w;
  w.family("up", "gauge", "1 while cellguardd answers");
  w.sample("up", "", 1.0);
  w.family("state", "gauge", "the daemon's state (one-hot)");
  w.one_hot("state", "state", supervisor::to_string(s.state), {"starting", "running", "stopping", "fault"});
  w.family("uptime_seconds", "gauge", "time since the daemon started");
  w.sample("uptime_seconds", "", s.uptime_s);

  w.family("danger_level", "gauge", "the danger level (one-hot): low, medium, high, stop");
  w.one_hot("danger_level", "level", s.danger_level, {"low", "medium", "high", "stop"});
  w.family("cdf_n", "gauge", "CDF_n, the largest danger field over the detected points (eq. 19)");
  w.sample("cdf_n", "", s.cdf_n);
  w.family("task_scale_m", "gauge", "m, the release of the task's position (eq. 19), 0..1");
  w.sample("task_scale_m", "", s.m);
  w.family("task_scale_f", "gauge", "f, the release of the task's orientation (eq. 21), 0..1");
  w.sample("task_scale_f", "", s.f);
  w.family("override", "gauge", "the active safety override (one-hot by reason; none: no override)");
  w.sample("override", Writer::label_text("reason", s.override_reason), 1.0);

  w.family("link_state", "gauge", "the controller link's state (one-hot)");
  w.one_hot("link_state", "state", s.link.state, {"idle", "monitoring", "commanding", "fault"});
  w.family("link_fault", "gauge", "the link's latched fault (one-hot; none: no fault)");
  w.sample("link_fault", Writer::label_text("fault", s.link.fault), 1.0);
  w.family("link_quality", "gauge", "the link grade (one-hot)");
  w.one_hot("link_quality", "grade", s.link.quality, {"poor", "fair", "good", "excellent"});
  w.family("link_fresh_ratio", "gauge", "share of the last 100 cycles with a fresh robot state");
  w.sample("link_fresh_ratio", "", s.link.success_rate);
  w.family("link_round_trip_seconds", "gauge", "mean command round trip (NaN: not measured, EGM)");
  w.sample("link_round_trip_seconds", "", s.link.rtt_mean_s);
  w.family("link_missed_periods_total", "counter", "cycles without a fresh robot state in a session");
  w.sample("link_missed_periods_total", "", static_cast<double>(s.link.missed_periods));
  w.family("link_dropped_datagrams_total", "counter", "datagrams dropped by the link rules");
  w.sample("link_dropped_datagrams_total", "", static_cast<double>(s.link.dropped_datagrams));
  w.family("link_late_answers_total", "counter", "robot states the control step did not answer in time");
  w.sample("link_late_answers_total", "", static_cast<double>(s.link.late_answers));
  w.family("link_held_answers_total", "counter", "answers that held the robot (braked)");
  w.sample("link_held_answers_total", "", static_cast<double>(s.link.held_answers));
  w.family("link_send_failures_total", "counter", "datagrams the socket refused to send");
  w.sample("link_send_failures_total", "", static_cast<double>(s.link.send_failures));
  w.family("link_peer_filter_failures_total", "counter",
           "times the kernel refused to pin or release the session's peer");
  w.sample("link_peer_filter_failures_total", "", static_cast<double>(s.link.peer_filter_failures));

  w.family("spot_distance_meters", "gauge", "each spot's distance reading (NaN: fault)");
  for (const auto& spot : s.spots) {
    w.sample("spot_distance_meters", Writer::label_text("spot", std::to_string(spot.id)), spot.distance_m);
  }
  w.family("spot_fault", "gauge", "1 while a spot reports a fault");
  for (const auto& spot : s.spots) {
    w.sample("spot_fault", Writer::label_text("spot", std::to_string(spot.id)),
             spot.status == "fault" ? 1 : 0);
  }

  // Each family's samples form one group, as the format requires.
  const auto per_thread = [&](std::string_view name, std::string_view type, std::string_view help,
                              auto value) {
    w.family(name, type, help);
    for (const auto& t : s.threads) w.sample(name, Writer::label_text("thread", t.name), value(t));
  };
  using Timing = supervisor::ThreadTiming;
  per_thread("thread_cycles_total", "counter", "cycles of each thread",
             [](const Timing& t) { return static_cast<double>(t.cycles); });
  for (const auto& [name, help, of_compute] :
       {std::tuple{"thread_wakeup_seconds", "wake-up latency of each thread over its window", false},
        std::tuple{"thread_compute_seconds", "compute time of each thread's cycle over its window", true}}) {
    w.family(name, "gauge", help);
    for (const auto& t : s.threads) {
      const supervisor::DurationStats& d = of_compute ? t.compute : t.wakeup_latency;
      const std::string thread = Writer::label_text("thread", t.name);
      w.sample(name, thread + "," + Writer::label_text("stat", "mean"), d.mean_s);
      w.sample(name, thread + "," + Writer::label_text("stat", "p99"), d.p99_s);
      w.sample(name, thread + "," + Writer::label_text("stat", "max"), d.max_s);
    }
  }
  // The daemon's share of state -> command, by stage (docs/performance.md, "State to command").
  w.family("state_to_command_seconds", "gauge",
           "the daemon's time from a robot state to its command, by stage");
  for (const auto& [stage, member] : supervisor::kStatePathStages) {
    if (s.link.path.count == 0) break;
    const supervisor::DurationStats& d = s.link.path.*member;
    const std::string labels = Writer::label_text("stage", stage);
    w.sample("state_to_command_seconds", labels + "," + Writer::label_text("stat", "p50"), d.p50_s);
    w.sample("state_to_command_seconds", labels + "," + Writer::label_text("stat", "p99"), d.p99_s);
  }
  per_thread("thread_overruns_total", "counter", "deadlines missed",
             [](const Timing& t) { return static_cast<double>(t.overruns); });
  per_thread("thread_missed_messages_total", "counter", "cycles without the message they wait for",
             [](const Timing& t) { return static_cast<double>(t.missed_messages); });
  per_thread("thread_dropped_records_total", "counter", "log records the recorder could not keep",
             [](const Timing& t) { return static_cast<double>(t.dropped_records); });
  return std::move(w.text());
}

}  // namespace cellguard::plant
