// DaemonStatus: the JSON schema cellguard-status/1 round trip, strict reading, the human format.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "daemon/supervisor/daemon_status.hpp"
#include "daemon/supervisor/status_json.hpp"
#include "tests/supervisor/sample_status.hpp"

namespace cellguard::supervisor {
namespace {

using nlohmann::json;

void expect_same(const DurationStats& a, const DurationStats& b) {
  EXPECT_DOUBLE_EQ(a.min_s, b.min_s);
  EXPECT_DOUBLE_EQ(a.mean_s, b.mean_s);
  EXPECT_DOUBLE_EQ(a.max_s, b.max_s);
  EXPECT_DOUBLE_EQ(a.p99_s, b.p99_s);
  EXPECT_DOUBLE_EQ(a.p50_s, b.p50_s);
}

TEST(StatusJson, RoundTripKeepsEveryMember) {
  const DaemonStatus s = testing::sample_status();
  const std::string text = status_to_json(s).dump();
  const DaemonStatus r = status_from_json(json::parse(text));

  EXPECT_EQ(r.state, s.state);
  EXPECT_EQ(r.state_detail, s.state_detail);
  EXPECT_EQ(r.pid, s.pid);
  EXPECT_DOUBLE_EQ(r.uptime_s, s.uptime_s);
  EXPECT_EQ(r.version, s.version);
  EXPECT_EQ(r.realtime_platform, s.realtime_platform);
  EXPECT_EQ(r.config_path, s.config_path);
  EXPECT_EQ(r.config_hash, s.config_hash);
  EXPECT_EQ(r.link.protocol, s.link.protocol);
  EXPECT_EQ(r.link.state, s.link.state);
  EXPECT_EQ(r.link.fault, s.link.fault);
  EXPECT_EQ(r.link.quality, s.link.quality);
  EXPECT_DOUBLE_EQ(r.link.success_rate, s.link.success_rate);
  EXPECT_DOUBLE_EQ(r.link.rtt_mean_s, s.link.rtt_mean_s);
  EXPECT_EQ(r.link.missed_periods, s.link.missed_periods);
  EXPECT_EQ(r.link.dropped_datagrams, s.link.dropped_datagrams);
  EXPECT_EQ(r.link.late_answers, s.link.late_answers);
  EXPECT_EQ(r.link.held_answers, s.link.held_answers);
  EXPECT_EQ(r.link.send_failures, s.link.send_failures);
  EXPECT_EQ(r.link.peer_filter_failures, s.link.peer_filter_failures);
  EXPECT_EQ(r.link.path.count, s.link.path.count);
  expect_same(r.link.path.receive, s.link.path.receive);
  expect_same(r.link.path.to_control, s.link.path.to_control);
  expect_same(r.link.path.step, s.link.path.step);
  expect_same(r.link.path.to_link, s.link.path.to_link);
  expect_same(r.link.path.send, s.link.path.send);
  expect_same(r.link.path.total, s.link.path.total);
  EXPECT_EQ(r.danger_level, s.danger_level);
  EXPECT_DOUBLE_EQ(r.cdf_n, s.cdf_n);
  EXPECT_EQ(r.cdf_n_spot, s.cdf_n_spot);
  EXPECT_DOUBLE_EQ(r.m, s.m);
  EXPECT_DOUBLE_EQ(r.f, s.f);
  EXPECT_EQ(r.override_reason, s.override_reason);
  EXPECT_EQ(r.override_spot, s.override_spot);
  EXPECT_EQ(r.limited, s.limited);

  ASSERT_EQ(r.spots.size(), s.spots.size());
  for (std::size_t i = 0; i < s.spots.size(); ++i) {
    EXPECT_EQ(r.spots[i].id, s.spots[i].id);
    EXPECT_EQ(r.spots[i].status, s.spots[i].status);
    EXPECT_EQ(r.spots[i].reason, s.spots[i].reason);
    if (std::isnan(s.spots[i].distance_m)) {
      EXPECT_TRUE(std::isnan(r.spots[i].distance_m));
      EXPECT_TRUE(std::isnan(r.spots[i].age_s));
    } else {
      EXPECT_DOUBLE_EQ(r.spots[i].distance_m, s.spots[i].distance_m);
      EXPECT_DOUBLE_EQ(r.spots[i].age_s, s.spots[i].age_s);
      EXPECT_DOUBLE_EQ(r.spots[i].volts, s.spots[i].volts);
    }
    EXPECT_EQ(r.spots[i].link, s.spots[i].link);
    EXPECT_EQ(r.spots[i].channel, s.spots[i].channel);
    EXPECT_EQ(r.spots[i].fate, s.spots[i].fate);
    // Nothing expected within range (+inf) and no model (NaN) stay apart on the wire.
    if (std::isnan(s.spots[i].expected_m)) {
      EXPECT_TRUE(std::isnan(r.spots[i].expected_m));
    } else {
      EXPECT_EQ(r.spots[i].expected_m, s.spots[i].expected_m);
    }
  }
  ASSERT_EQ(r.threads.size(), s.threads.size());
  for (std::size_t i = 0; i < s.threads.size(); ++i) {
    EXPECT_EQ(r.threads[i].name, s.threads[i].name);
    EXPECT_EQ(r.threads[i].cycles, s.threads[i].cycles);
    expect_same(r.threads[i].wakeup_latency, s.threads[i].wakeup_latency);
    expect_same(r.threads[i].compute, s.threads[i].compute);
    EXPECT_EQ(r.threads[i].overruns, s.threads[i].overruns);
    EXPECT_EQ(r.threads[i].missed_messages, s.threads[i].missed_messages);
    EXPECT_EQ(r.threads[i].dropped_records, s.threads[i].dropped_records);
    EXPECT_EQ(r.threads[i].mode_switches, s.threads[i].mode_switches);
    EXPECT_EQ(r.threads[i].last_mode_switch, s.threads[i].last_mode_switch);
  }
}

TEST(StatusJson, ADocumentWithoutTheLinkThreadCountersReadsAsZeroAndAWrongTypeIsRefused) {
  json j = status_to_json(testing::sample_status());
  for (const char* key : {"late_answers", "held_answers", "send_failures", "peer_filter_failures"})
    j["link"].erase(key);
  const DaemonStatus r = status_from_json(j);  // a daemon from before the counters
  EXPECT_EQ(r.link.late_answers, 0u);
  EXPECT_EQ(r.link.held_answers, 0u);
  EXPECT_EQ(r.link.send_failures, 0u);
  EXPECT_EQ(r.link.peer_filter_failures, 0u);
  EXPECT_EQ(r.link.dropped_datagrams, testing::sample_status().link.dropped_datagrams);

  // Nor a path by stage, nor medians: absent, not zero.
  j = status_to_json(testing::sample_status());
  j["link"].erase("path");
  j["threads"][0]["compute"].erase("p50_s");
  const DaemonStatus older = status_from_json(j);
  EXPECT_EQ(older.link.path.count, 0u);
  EXPECT_TRUE(std::isnan(older.threads[0].compute.p50_s));
  EXPECT_DOUBLE_EQ(older.threads[0].compute.p99_s, testing::sample_status().threads[0].compute.p99_s);
  j = status_to_json(testing::sample_status());

  j["link"]["send_failures"] = "two";
  try {
    status_from_json(j);
    FAIL() << "a text counter was accepted";
  } catch (const StatusFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("link.send_failures"), std::string::npos) << e.what();
  }
}

TEST(StatusJson, ModeSwitchesThatAreNotCountedAreNullAndADocumentWithoutThemReadsAsPosix) {
  DaemonStatus s = testing::sample_status();
  s.realtime_platform = "posix";
  s.threads[0].mode_switches.reset();
  s.threads[0].last_mode_switch.clear();
  json j = status_to_json(s);
  EXPECT_TRUE(j["threads"][0]["mode_switches"].is_null());
  EXPECT_EQ(j["threads"][1]["mode_switches"], 0);
  EXPECT_FALSE(status_from_json(j).threads[0].mode_switches.has_value());

  // A daemon from before the mode-switch members.
  j.erase("realtime_platform");
  for (json& thread : j["threads"]) {
    thread.erase("mode_switches");
    thread.erase("last_mode_switch");
  }
  const DaemonStatus r = status_from_json(j);
  EXPECT_EQ(r.realtime_platform, "posix");
  for (const ThreadTiming& t : r.threads) EXPECT_FALSE(t.mode_switches.has_value()) << t.name;

  json wrong = status_to_json(testing::sample_status());
  wrong["threads"][0]["mode_switches"] = "three";
  EXPECT_THROW(status_from_json(wrong), StatusFormatError);
}

TEST(StatusJson, HasTheDocumentedShape) {
  const json j = status_to_json(testing::sample_status());
  EXPECT_EQ(j["schema"], kStatusSchema);
  EXPECT_EQ(j["state"], "running");
  EXPECT_EQ(j["link"]["state"], "commanding");
  EXPECT_EQ(j["danger"]["level"], "medium");
  EXPECT_EQ(j["config"]["hash"], "0123456789abcdef");
  EXPECT_TRUE(j["spots"][1]["distance_m"].is_null()) << "NaN must be written as null";
  EXPECT_EQ(j["threads"][0]["wakeup_latency"]["p99_s"].get<double>(), 23e-6);
}

TEST(StatusJson, EveryDaemonStateRoundTrips) {
  for (DaemonState state :
       {DaemonState::starting, DaemonState::running, DaemonState::stopping, DaemonState::fault}) {
    DaemonStatus s = testing::sample_status();
    s.state = state;
    EXPECT_EQ(status_from_json(status_to_json(s)).state, state);
  }
}

TEST(StatusJson, MissingMemberIsNamed) {
  json j = status_to_json(testing::sample_status());
  j["link"].erase("state");
  try {
    status_from_json(j);
    FAIL() << "a status without link.state was accepted";
  } catch (const StatusFormatError& e) {
    EXPECT_STREQ(e.what(), "link.state: missing");
  }
}

TEST(StatusJson, AnExpectedRangeIsMetresNoneOrNullWithoutAModel) {
  DaemonStatus s = testing::sample_status();
  s.spots[1].expected_m = std::numeric_limits<double>::quiet_NaN();  // detection.mode: paper
  const json j = status_to_json(s);
  EXPECT_EQ(j["spots"][0]["expected_m"], 0.418);
  EXPECT_TRUE(j["spots"][1]["expected_m"].is_null());
  EXPECT_EQ(j["spots"][2]["expected_m"], "none");  // nothing within range
  const DaemonStatus r = status_from_json(j);
  EXPECT_TRUE(std::isnan(r.spots[1].expected_m));
  EXPECT_EQ(r.spots[2].expected_m, std::numeric_limits<double>::infinity());
  json other_word = j;
  other_word["spots"][2]["expected_m"] = "far";
  EXPECT_THROW(status_from_json(other_word), StatusFormatError);
}

TEST(StatusJson, WrongTypesAndSchemaAreRefused) {
  json wrong_type = status_to_json(testing::sample_status());
  wrong_type["spots"][2]["id"] = "twenty";
  EXPECT_THROW(status_from_json(wrong_type), StatusFormatError);

  json negative = status_to_json(testing::sample_status());
  negative["threads"][0]["overruns"] = -1;
  EXPECT_THROW(status_from_json(negative), StatusFormatError);

  json other_schema = status_to_json(testing::sample_status());
  other_schema["schema"] = "cellguard-status/2";
  EXPECT_THROW(status_from_json(other_schema), StatusFormatError);

  json unknown_state = status_to_json(testing::sample_status());
  unknown_state["state"] = "sleeping";
  EXPECT_THROW(status_from_json(unknown_state), StatusFormatError);

  EXPECT_THROW(status_from_json(json::array()), StatusFormatError);
}

TEST(StatusFormat, HumanFormatShowsTheEssentials) {
  const DaemonStatus s = testing::sample_status();
  const std::string text = format_status(s);
  for (const char* expected :
       {"running", "pid 4242", "up 1h 02m 05s", "/etc/cellguard/cellguard.yaml", "commanding", "quality good",
        "medium", "open wire", "control", "sensor", "900001",
        "late answers 4, held 9, send failures 2, peer filter failures 1", "limited:  presence",
        "state to command us p50/p99 80/150: receive 10/25, to control 5/15, step 33/60, to link 4/8, send "
        "25/50"}) {
    EXPECT_NE(text.find(expected), std::string::npos) << expected << " missing in\n" << text;
  }
  // One line per spot and per thread, plus the headers, the path's line and the mode-switch line.
  const auto lines = std::count(text.begin(), text.end(), '\n');
  EXPECT_EQ(lines, 10 + 1 + static_cast<long>(s.spots.size()) + 1 + static_cast<long>(s.threads.size()) + 1);
  // Before the first answered state there is no path to show.
  DaemonStatus idle = s;
  idle.link.path = {};
  const std::string idle_text = format_status(idle);
  EXPECT_EQ(idle_text.find("state to command"), std::string::npos) << idle_text;
}

TEST(StatusFormat, ModeSwitchesAreCountedUnderXenomaiAndNotApplicableOnPosix) {
  DaemonStatus s = testing::sample_status();
  const std::string xenomai = format_status(s);
  EXPECT_NE(xenomai.find("mode-sw"), std::string::npos) << xenomai;
  EXPECT_NE(xenomai.find("mode switches: to secondary mode since start (SIGDEBUG); last: control syscall\n"),
            std::string::npos)
      << xenomai;
  // The control thread's row ends in its count.
  const auto control_row = xenomai.find("  control ");
  ASSERT_NE(control_row, std::string::npos);
  const std::string row = xenomai.substr(control_row, xenomai.find('\n', control_row) - control_row);
  EXPECT_EQ(row.back(), '3') << row;

  s.realtime_platform = "posix";
  for (ThreadTiming& t : s.threads) t.mode_switches.reset();
  const std::string posix = format_status(s);
  EXPECT_NE(posix.find("mode switches: n/a (posix)\n"), std::string::npos) << posix;
  EXPECT_EQ(posix.find("last:"), std::string::npos) << posix;
  const auto sensor_row = posix.find("  sensor ");
  ASSERT_NE(sensor_row, std::string::npos);
  const std::string sensor = posix.substr(sensor_row, posix.find('\n', sensor_row) - sensor_row);
  EXPECT_EQ(sensor.substr(sensor.size() - 3), "n/a") << sensor;
}

// Spots are named by their id, as in the spot table, the export's columns and the calibration files.
TEST(StatusFormat, SpotsAreNamedByTheirId) {
  DaemonStatus s = testing::sample_status();
  s.cdf_n_spot = 12;
  s.override_reason = "minimum_range";
  s.override_spot = 7;
  const std::string text = format_status(s);
  EXPECT_NE(text.find("CDF_n "), std::string::npos) << text;
  EXPECT_NE(text.find("(spot 12)"), std::string::npos) << text;
  EXPECT_NE(text.find("minimum_range (spot 7)"), std::string::npos) << text;
  EXPECT_EQ(text.find("index"), std::string::npos) << text;
}

TEST(StatusFormat, LimitedNamesItsReasons) {
  DaemonStatus s = testing::sample_status();
  s.limited = "";
  EXPECT_NE(format_status(s).find("limited:  no\n"), std::string::npos) << format_status(s);
  s.limited = "joints,presence";
  EXPECT_NE(format_status(s).find("limited:  joints,presence\n"), std::string::npos) << format_status(s);
  // Through the JSON document and back.
  EXPECT_EQ(status_from_json(status_to_json(s)).limited, "joints,presence");
}

TEST(StatusFormat, NotifyStatusIsOneLineWithStateLinkAndDanger) {
  DaemonStatus s = testing::sample_status();
  s.override_reason = "spot fault";
  const std::string line = format_notify_status(s);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(line, "running; link commanding (good); danger medium; override spot fault");
}

}  // namespace
}  // namespace cellguard::supervisor
