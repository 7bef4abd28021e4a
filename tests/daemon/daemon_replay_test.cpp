// The daemon's log of a run in which things go wrong on purpose replays bit for bit (docs/replay.md): stale
// sensor frames (the sensor thread stalled), a late control thread (its answers come after the link's
// deadline: the link brakes on its own, the cycles are overruns, "control answers late" and a reset),
// robot states that stop (a silence: stale states, a comm timeout and a reset), a new session and a reload.
// The faults come from test hooks and the simulated controller's fault plan, not from the host's load; the
// replay's verdict does not depend on the host at all. About 7 s (ctest label `timing`, run serially).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <memory>
#include <vector>

#include "control/cycle.hpp"
#include "daemon/config/controller_config.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "tests/daemon/daemon_test_support.hpp"
#include "tools/replay/log_replay.hpp"
#include "tools/replay/recorded_config.hpp"

namespace cellguard::daemon_test {
namespace {

using namespace std::chrono_literals;

struct RecordedRun {
  std::unique_ptr<cyclelog::LogHeader> header;
  std::vector<cyclelog::CycleRecord> records;
  std::vector<cyclelog::LogEvent> events;
  std::vector<bool> event_first;  // file order: true for an event, false for a record
  std::map<std::int64_t, std::unique_ptr<cyclelog::ConfigSnapshot>> snapshots;  // the reloads'
};

RecordedRun read_run(const std::string& path) {
  RecordedRun run;
  cyclelog::LogReader reader(path);
  run.header = std::make_unique<cyclelog::LogHeader>(reader.header());
  for (auto item = reader.next(); item != cyclelog::LogReader::Item::kEnd; item = reader.next()) {
    if (item == cyclelog::LogReader::Item::kRecord) run.records.push_back(reader.record());
    if (item == cyclelog::LogReader::Item::kEvent) run.events.push_back(reader.event());
    run.event_first.push_back(item == cyclelog::LogReader::Item::kEvent);
  }
  EXPECT_FALSE(reader.truncated());
  for (const std::int64_t version : reader.config_snapshot_versions()) {
    run.snapshots[version] = std::make_unique<cyclelog::ConfigSnapshot>(*reader.config_snapshot(version));
  }
  return run;
}

RecordedRun copy_of(const RecordedRun& run) {
  RecordedRun copy;
  copy.header = std::make_unique<cyclelog::LogHeader>(*run.header);
  copy.records = run.records;
  copy.events = run.events;
  copy.event_first = run.event_first;
  for (const auto& [version, snapshot] : run.snapshots) {
    copy.snapshots[version] = std::make_unique<cyclelog::ConfigSnapshot>(*snapshot);
  }
  return copy;
}

// The records (and events, in file order) through the controller again, exact (the same build), with
// the configurations the log recorded: the header's, then each reload's.
replay::ReplaySummary replay_run(const RecordedRun& run) {
  const cyclelog::LogHeader& h = *run.header;
  const auto config = replay::load_recorded_config(h.config_path.view(), h.config_text.view(),
                                                   h.scenario_path.view(), h.scenario_text.view());
  replay::LogReplay replay(*config, replay::Match::kExact, h.period_s);
  replay.set_format_version(h.format_version);
  std::vector<std::unique_ptr<control::ControllerConfig>> reloaded;
  replay.set_config_source([&](std::int64_t version, std::string&) -> const control::ControllerConfig* {
    const auto found = run.snapshots.find(version);
    if (found == run.snapshots.end()) return nullptr;
    const cyclelog::ConfigSnapshot& s = *found->second;
    reloaded.push_back(replay::load_recorded_config(s.config_path.view(), s.config_text.view(),
                                                    s.scenario_path.view(), s.scenario_text.view()));
    return reloaded.back().get();
  });
  std::size_t record = 0, event = 0;
  for (const bool is_event : run.event_first) {
    if (is_event) {
      replay.event(run.events[event++]);
    } else {
      (void)replay.replay(run.records[record++]);
    }
  }
  return replay.summary();
}

std::size_t count_if_record(const RecordedRun& run,
                            const std::function<bool(const cyclelog::CycleRecord&)>& f) {
  return static_cast<std::size_t>(std::count_if(run.records.begin(), run.records.end(), f));
}

bool overridden(const cyclelog::CycleRecord& r, control::OverrideReason reason) {
  return r.override_reason == static_cast<std::uint8_t>(reason);
}

// Asks for `cellguard reset` until it is accepted (the link takes it once the cause has gone).
bool reset_until_rearmed(runtime::Daemon& daemon, std::chrono::milliseconds limit) {
  return wait_for([&] { return daemon.reset().rearmed; }, limit);
}

TEST(DaemonReplay, ALogOfStaleStatesLateAnswersResetsAndAReloadReplaysBitForBit) {
  TempDir dir;
  const std::string config = dir.file("cellguard.yaml");
  const std::string text = absolute_config_text();
  write_text(config, text);
  DaemonThread d(daemon_options(dir, config));
  ASSERT_TRUE(d.wait_ready());
  runtime::Daemon& daemon = d.daemon();

  sim::ControllerConfig c = controller_for(daemon.bound_port(), start_pose());
  c.faults.silence_at_s = 4.0;  // 0.1 s without states: stale states, then a comm timeout
  c.faults.silence_s = 0.1;
  c.faults.restart_at_s = 5.5;  // a new session (new id): the controller resets at the measured pose
  StallMonitor stalls;
  const auto started = std::chrono::steady_clock::now();
  ControllerThread controller(c);
  CG_ASSERT_COMMANDING(daemon, stalls, 3s);

  // Stale sensor frames: the sensor thread stops for 0.1 s (the stale limit is 8 ms).
  runtime::DaemonTestAccess::stall_sensor(daemon, true);
  std::this_thread::sleep_for(100ms);
  runtime::DaemonTestAccess::stall_sensor(daemon, false);

  // A late control thread: five answers 3 ms after their step, past the link's 1.5 ms deadline. The link
  // brakes on its own from its last reference, the third late answer in a row is a controlled stop, and the
  // control thread counts overruns (a protective stop at the third).
  runtime::DaemonTestAccess::make_control_late(daemon, 5, 3'000'000);
  CG_ASSERT_WITHIN(
      stalls, [&] { return daemon.status().link.fault == "control answers late"; }, 2s,
      "no \"control answers late\" (fault " << daemon.status().link.fault << ")");
  ASSERT_TRUE(reset_until_rearmed(daemon, 2s)) << "the reset after the late answers was not accepted";

  // The silence at 4.0 s: a comm timeout, then the states are back and a reset re-arms the link.
  std::this_thread::sleep_until(started + 4050ms);
  CG_ASSERT_WITHIN(
      stalls, [&] { return daemon.status().link.fault == "comm timeout"; }, 1s,
      "no comm timeout during the silence (fault " << daemon.status().link.fault << ")");
  std::this_thread::sleep_until(started + 4300ms);
  ASSERT_TRUE(reset_until_rearmed(daemon, 2s)) << "the reset after the silence was not accepted";

  // After the new session (5.5 s), a reload: new release thresholds and orientation gain.
  std::this_thread::sleep_until(started + 6000ms);
  std::string reloaded = text;
  ASSERT_TRUE(replace_once(reloaded, "thresholds: " + source_path("config/thresholds/derived.yaml"),
                           "delta_th: 12.0\n  epsilon: 0.15\n  delta_th_f: 7.5\n  epsilon_f: 0.25"));
  ASSERT_TRUE(replace_once(reloaded, "k_low: 10.0", "k_low: 8.0"));  // changes every running cycle's q_ref
  write_text(config, reloaded);
  const supervisor::ReloadOutcome applied = daemon.reload();
  ASSERT_TRUE(applied.is_applied()) << applied.reason;
  ASSERT_TRUE(wait_for([&] { return runtime::DaemonTestAccess::config_versions(daemon).control == 2; }, 1s));
  std::this_thread::sleep_for(300ms);
  const sim::ControllerStats stats = controller.stop();
  EXPECT_EQ(d.stop(), 0);
  EXPECT_EQ(stats.sessions, 2u);

  const RecordedRun run = read_run(daemon.log_path());
  ASSERT_FALSE(run.records.empty());
  EXPECT_EQ(run.header->format_version, cyclelog::kFormatVersion);

  // Everything the test made happen is in the log.
  using control::OverrideReason;
  EXPECT_GT(count_if_record(run, [](const auto& r) { return overridden(r, OverrideReason::kSensorStale); }),
            0u);
  EXPECT_GT(
      count_if_record(run, [](const auto& r) { return overridden(r, OverrideReason::kDeadlineOverrun); }),
      0u);
  EXPECT_GT(count_if_record(run, [](const auto& r) { return overridden(r, OverrideReason::kRobotStale); }),
            0u);
  EXPECT_GE(count_if_record(run, [](const auto& r) { return r.consecutive_overruns >= 3; }), 1u);
  const std::size_t braked = count_if_record(run, [](const auto& r) { return !r.link_q_ref.empty(); });
  EXPECT_GE(braked, 3u) << "the step never continued from the link's braking reference";
  EXPECT_EQ(count_if_record(run, [](const auto& r) { return r.controller_reset; }), 2u)
      << "one reset per session";
  const std::size_t rearms =
      static_cast<std::size_t>(std::count_if(run.events.begin(), run.events.end(), [](const auto& e) {
        return e.text.view() == "link re-armed by cellguard reset";
      }));
  EXPECT_EQ(rearms, 2u);
  EXPECT_TRUE(std::any_of(run.records.begin(), run.records.end(),
                          [](const auto& r) { return r.config_version == 2; }));

  // Events are in the file before the record of the cycle they happened in, never after a later one.
  {
    double last_record_t = -1.0;
    std::size_t record = 0, event = 0;
    for (const bool is_event : run.event_first) {
      if (is_event) {
        EXPECT_GE(run.events[event++].t_s, last_record_t) << "an event after a later cycle's record";
      } else {
        last_record_t = run.records[record++].t_s;
      }
    }
  }

  std::cout << run.records.size() << " records: " << braked
            << " continued from the link's braking reference, " << rearms << " resets, "
            << count_if_record(run, [](const auto& r) { return r.consecutive_overruns > 0; })
            << " after an overrun, " << count_if_record(run, [](const auto& r) { return !r.robot_fresh; })
            << " without a fresh state\n";

  // The replay: every cycle checked, through the reload, none divergent.
  ASSERT_EQ(run.snapshots.count(2), 1u) << "the reloaded configuration is not in the log";
  EXPECT_EQ(run.snapshots.at(2)->config_text.view(), reloaded);
  const replay::ReplaySummary summary = replay_run(run);
  EXPECT_EQ(summary.records, run.records.size());
  EXPECT_EQ(summary.checked, run.records.size());
  EXPECT_EQ(summary.reloads_followed, 1u);
  EXPECT_EQ(summary.divergent_cycles, 0u)
      << "first divergence: cycle " << summary.first->cycle << " " << summary.first->difference.field
      << " recorded " << summary.first->difference.recorded << " replayed "
      << summary.first->difference.replayed;
  EXPECT_TRUE(summary.unchecked.empty()) << summary.unchecked.front();
  EXPECT_TRUE(summary.lacks.empty());

  // The same through `cellguard replay`, with the configuration file as the reload left it.
  int code = -1;
  const std::string out = run_command(
      std::string(CELLGUARD_BINARY_DIR) + "/bin/cellguard replay --quiet " + daemon.log_path(), code);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find(std::to_string(run.records.size()) + " records, " + std::to_string(run.records.size()) +
                     " checked, 0 divergent"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("1 reload replayed through the configuration the log recorded"), std::string::npos)
      << out;
  EXPECT_NE(out.find("every checked cycle matched bit for bit"), std::string::npos) << out;

  // Without what the control thread did outside the step (a format-3 log of the same run) the replay
  // diverges: the check above could fail.
  RecordedRun stripped = copy_of(run);
  for (cyclelog::CycleRecord& r : stripped.records) {
    r.link_q_ref.resize(0);
    r.link_qd_ref.resize(0);
    r.controller_reset = false;
  }
  EXPECT_GT(replay_run(stripped).divergent_cycles, 0u);

  // Nor without the reload's configuration: the cycles after it replayed through the first one diverge.
  RecordedRun first_config_only = copy_of(run);
  for (cyclelog::CycleRecord& r : first_config_only.records) r.config_version = 1;
  const replay::ReplaySummary without_reload = replay_run(first_config_only);
  EXPECT_EQ(without_reload.reloads_followed, 0u);
  EXPECT_GT(without_reload.divergent_cycles, 0u);
}

}  // namespace
}  // namespace cellguard::daemon_test
