#include "daemon/supervisor/status_json.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

namespace cellguard::supervisor {
namespace {

using nlohmann::json;

json real(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

constexpr const char* kNothingExpected = "none";  // expected_m: nothing within range

json stats_to_json(const DurationStats& d) {
  return {{"min_s", real(d.min_s)},
          {"mean_s", real(d.mean_s)},
          {"max_s", real(d.max_s)},
          {"p99_s", real(d.p99_s)},
          {"p50_s", real(d.p50_s)}};
}

json path_to_json(const StatePath& path) {
  json out{{"count", path.count}};
  for (const auto& [name, member] : kStatePathStages) out[name] = stats_to_json(path.*member);
  return out;
}

// Strict reading: each accessor names the member it could not read.
class Reader {
 public:
  Reader(const json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j_.is_object()) fail("", "must be an object");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    std::string name = where_;
    if (!key.empty()) name += (name.empty() ? "" : ".") + key;
    throw StatusFormatError((name.empty() ? std::string("status") : name) + ": " + why);
  }

  const json& member(const std::string& key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) fail(key, "missing");
    return *it;
  }

  std::string text(const std::string& key) const {
    const json& v = member(key);
    if (!v.is_string()) fail(key, "must be a string");
    return v.get<std::string>();
  }

  double real(const std::string& key) const {
    const json& v = member(key);
    if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!v.is_number()) fail(key, "must be a number or null");
    return v.get<double>();
  }

  double expected_range(const std::string& key) const {
    const json& v = member(key);
    if (v.is_string() && v.get<std::string>() == kNothingExpected)
      return std::numeric_limits<double>::infinity();
    if (v.is_string()) fail(key, std::string("must be a number, \"") + kNothingExpected + "\" or null");
    return real(key);
  }

  template <typename Int>
  Int integer(const std::string& key) const {
    const json& v = member(key);
    if (!v.is_number_integer()) fail(key, "must be an integer");
    if constexpr (std::is_unsigned_v<Int>) {
      if (v.is_number_unsigned()) return v.get<Int>();
      if (v.get<long long>() < 0) fail(key, "must not be negative");
    }
    return v.get<Int>();
  }

  // An integer or null (nullopt).
  template <typename Int>
  std::optional<Int> optional_integer(const std::string& key) const {
    if (member(key).is_null()) return std::nullopt;
    return integer<Int>(key);
  }

  bool has(const std::string& key) const { return j_.contains(key); }

  Reader object(const std::string& key) const { return Reader(member(key), name(key)); }

  const json& array(const std::string& key) const {
    const json& v = member(key);
    if (!v.is_array()) fail(key, "must be an array");
    return v;
  }

  std::string name(const std::string& key) const { return where_.empty() ? key : where_ + "." + key; }

 private:
  const json& j_;
  std::string where_;
};

DurationStats stats_from(const Reader& r) {
  // p50_s was added within schema 1: an older daemon's document has none.
  return {r.real("min_s"), r.real("mean_s"), r.real("max_s"), r.real("p99_s"),
          r.has("p50_s") ? r.real("p50_s") : std::numeric_limits<double>::quiet_NaN()};
}

StatePath path_from(const Reader& r) {
  StatePath path;
  path.count = r.integer<std::uint64_t>("count");
  for (const auto& [name, member] : kStatePathStages) path.*member = stats_from(r.object(name));
  return path;
}

}  // namespace

json expected_range_to_json(double expected_m) {
  if (expected_m == std::numeric_limits<double>::infinity()) return json(kNothingExpected);
  return real(expected_m);
}

json status_to_json(const DaemonStatus& s) {
  json spots = json::array();
  for (const SpotHealth& spot : s.spots) {
    spots.push_back({{"id", spot.id},
                     {"link", spot.link},
                     {"channel", spot.channel},
                     {"status", spot.status},
                     {"reason", spot.reason},
                     {"volts", real(spot.volts)},
                     {"distance_m", real(spot.distance_m)},
                     {"age_s", real(spot.age_s)},
                     {"fate", spot.fate},
                     {"expected_m", expected_range_to_json(spot.expected_m)}});
  }
  json threads = json::array();
  for (const ThreadTiming& t : s.threads) {
    threads.push_back({{"name", t.name},
                       {"cycles", t.cycles},
                       {"wakeup_latency", stats_to_json(t.wakeup_latency)},
                       {"compute", stats_to_json(t.compute)},
                       {"overruns", t.overruns},
                       {"missed_messages", t.missed_messages},
                       {"dropped_records", t.dropped_records},
                       {"mode_switches", t.mode_switches ? json(*t.mode_switches) : json(nullptr)},
                       {"last_mode_switch", t.last_mode_switch}});
  }
  const LinkSummary& l = s.link;
  return {{"schema", kStatusSchema},
          {"state", to_string(s.state)},
          {"state_detail", s.state_detail},
          {"pid", s.pid},
          {"uptime_s", real(s.uptime_s)},
          {"version", s.version},
          {"realtime_platform", s.realtime_platform},
          {"config", {{"path", s.config_path}, {"hash", s.config_hash}}},
          {"link",
           {{"protocol", l.protocol},
            {"state", l.state},
            {"fault", l.fault},
            {"quality", l.quality},
            {"success_rate", real(l.success_rate)},
            {"rtt_mean_s", real(l.rtt_mean_s)},
            {"missed_periods", l.missed_periods},
            {"dropped_datagrams", l.dropped_datagrams},
            {"late_answers", l.late_answers},
            {"held_answers", l.held_answers},
            {"send_failures", l.send_failures},
            {"peer_filter_failures", l.peer_filter_failures},
            {"path", path_to_json(l.path)}}},
          {"danger",
           {{"level", s.danger_level},
            {"cdf_n", real(s.cdf_n)},
            {"cdf_n_spot", s.cdf_n_spot},
            {"m", real(s.m)},
            {"f", real(s.f)},
            {"override_reason", s.override_reason},
            {"override_spot", s.override_spot},
            {"limited", s.limited}}},
          {"spots", spots},
          {"threads", threads}};
}

DaemonStatus status_from_json(const json& j) {
  const Reader r(j, "");
  if (r.text("schema") != kStatusSchema) r.fail("schema", std::string("expected '") + kStatusSchema + "'");
  DaemonStatus s;
  const std::string state = r.text("state");
  const auto parsed = daemon_state_from_string(state);
  if (!parsed) r.fail("state", "unknown state '" + state + "'");
  s.state = *parsed;
  s.state_detail = r.text("state_detail");
  s.pid = r.integer<int>("pid");
  s.uptime_s = r.real("uptime_s");
  s.version = r.text("version");
  if (r.has("realtime_platform")) s.realtime_platform = r.text("realtime_platform");

  const Reader config = r.object("config");
  s.config_path = config.text("path");
  s.config_hash = config.text("hash");

  const Reader link = r.object("link");
  s.link.protocol = link.text("protocol");
  s.link.state = link.text("state");
  s.link.fault = link.text("fault");
  s.link.quality = link.text("quality");
  s.link.success_rate = link.real("success_rate");
  s.link.rtt_mean_s = link.real("rtt_mean_s");
  s.link.missed_periods = link.integer<std::uint64_t>("missed_periods");
  s.link.dropped_datagrams = link.integer<std::uint64_t>("dropped_datagrams");
  // Members added within schema 1: absent in an older daemon's document, which published no such counts.
  if (link.has("late_answers")) s.link.late_answers = link.integer<std::uint64_t>("late_answers");
  if (link.has("held_answers")) s.link.held_answers = link.integer<std::uint64_t>("held_answers");
  if (link.has("send_failures")) s.link.send_failures = link.integer<std::uint64_t>("send_failures");
  if (link.has("peer_filter_failures"))
    s.link.peer_filter_failures = link.integer<std::uint64_t>("peer_filter_failures");
  if (link.has("path")) s.link.path = path_from(link.object("path"));

  const Reader danger = r.object("danger");
  s.danger_level = danger.text("level");
  s.cdf_n = danger.real("cdf_n");
  s.cdf_n_spot = danger.integer<int>("cdf_n_spot");
  s.m = danger.real("m");
  s.f = danger.real("f");
  s.override_reason = danger.text("override_reason");
  s.override_spot = danger.integer<int>("override_spot");
  if (danger.has("limited")) s.limited = danger.text("limited");  // added within schema 1

  const json& spots = r.array("spots");
  for (std::size_t i = 0; i < spots.size(); ++i) {
    const Reader e(spots[i], "spots[" + std::to_string(i) + "]");
    SpotHealth spot;
    spot.id = e.integer<int>("id");
    spot.link = e.text("link");
    spot.channel = e.integer<int>("channel");
    spot.status = e.text("status");
    spot.reason = e.text("reason");
    spot.volts = e.real("volts");
    spot.distance_m = e.real("distance_m");
    spot.age_s = e.real("age_s");
    spot.fate = e.text("fate");
    spot.expected_m = e.expected_range("expected_m");
    s.spots.push_back(spot);
  }
  const json& threads = r.array("threads");
  for (std::size_t i = 0; i < threads.size(); ++i) {
    const Reader e(threads[i], "threads[" + std::to_string(i) + "]");
    ThreadTiming t;
    t.name = e.text("name");
    t.cycles = e.integer<std::uint64_t>("cycles");
    t.wakeup_latency = stats_from(e.object("wakeup_latency"));
    t.compute = stats_from(e.object("compute"));
    t.overruns = e.integer<std::uint64_t>("overruns");
    t.missed_messages = e.integer<std::uint64_t>("missed_messages");
    t.dropped_records = e.integer<std::uint64_t>("dropped_records");
    // Members added within schema 1: absent in an older daemon's document, which counted no switches.
    if (e.has("mode_switches")) t.mode_switches = e.optional_integer<std::uint64_t>("mode_switches");
    if (e.has("last_mode_switch")) t.last_mode_switch = e.text("last_mode_switch");
    s.threads.push_back(std::move(t));
  }
  return s;
}

}  // namespace cellguard::supervisor
