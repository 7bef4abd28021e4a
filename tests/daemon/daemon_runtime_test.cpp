// cellguardd in-process over loopback with the simulated IRC5: start-up, steady operation, reload (also
// concurrent with the supervisor's housekeeping), link faults, a stalled sensor thread, a failing and a
// lost DAQ, a DAQ that does not start, and the recorded log. Each test runs a daemon for a few seconds
// (slow: about 3-5 s each; ctest label `timing`, run serially).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <vector>

#include "control/cycle.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/runtime/handoff_types.hpp"
#include "daemon/supervisor/control_client.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/labcomm/labcomm.hpp"
#include "drivers/udp/udp_socket.hpp"
#include "tests/daemon/daemon_test_support.hpp"
#include "tests/orca/link_harness.hpp"

namespace cellguard::daemon_test {
namespace {

using namespace std::chrono_literals;

class DaemonRuntimeTest : public ::testing::Test {
 protected:
  runtime::DaemonOptions options(const std::string& config = kConfig) const {
    return daemon_options(dir_, config);
  }

  static bool commanding(runtime::Daemon& d) { return d.status().link.state == "commanding"; }

  // The repository's configuration with `daq.source: replay` of `replay_file` instead of the simulated
  // cell, and the pick-and-place task from the command line.
  runtime::DaemonOptions replay_options(const std::string& replay_file) const {
    std::string text = absolute_config_text();
    EXPECT_TRUE(replace_once(text, "source: simulated", "source: replay"));
    text = std::regex_replace(text, std::regex(R"(\n\s*scenario: [^\n]*)"),
                              "\n    replay_file: " + replay_file, std::regex_constants::format_first_only);
    const std::string config = dir_.file("replay.yaml");
    write_text(config, text);
    runtime::DaemonOptions o = options(config);
    o.scenario_path = source_path("config/scenarios/pick-and-place.yaml");
    return o;
  }

  static std::uint64_t control_cycles(const supervisor::DaemonStatus& s) {
    for (const auto& t : s.threads) {
      if (t.name == "control") return t.cycles;
    }
    return 0;
  }

  TempDir dir_;
  orca::JointVector q0_ = start_pose();
};

struct LogSummary {
  std::vector<cyclelog::CycleRecord> records;
  std::uint64_t events = 0;
  std::vector<std::string> notes;  // the text of kNote events
  std::vector<double> note_t_s;    // and their times
  bool truncated = true;
  std::int32_t spot_count = -1;
  double delta_th = 0.0;
  double period_s = 0.0;
};

LogSummary read_log(const std::string& path) {
  LogSummary s;
  cyclelog::LogReader reader(path);
  s.spot_count = reader.header().spot_count;
  s.delta_th = reader.header().delta_th;
  s.period_s = reader.header().period_s;
  for (;;) {
    const auto item = reader.next();
    if (item == cyclelog::LogReader::Item::kEnd) break;
    if (item == cyclelog::LogReader::Item::kRecord) s.records.push_back(reader.record());
    if (item == cyclelog::LogReader::Item::kEvent) {
      ++s.events;
      if (reader.event().kind == static_cast<std::int32_t>(cyclelog::EventKind::kNote)) {
        s.notes.emplace_back(reader.event().text.view());
        s.note_t_s.push_back(reader.event().t_s);
      }
    }
  }
  s.truncated = reader.truncated();
  return s;
}

TEST_F(DaemonRuntimeTest, StartsCommandsSteadilyAndRecordsItsCycles) {
  DaemonThread d(options());
  ASSERT_TRUE(d.wait_ready()) << "the daemon did not become ready";
  EXPECT_EQ(d.daemon().status().state, supervisor::DaemonState::running);
  ASSERT_NE(d.daemon().bound_port(), 0);
  EXPECT_NE(d.daemon().status().link.state, "commanding") << "commanding before any controller";
  if (const std::string report = d.daemon().realtime_report(); !report.empty()) {
    std::cout << "note: real-time set-up degraded:\n" << report << '\n';
  }

  StallMonitor stalls;
  ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);

  const auto s0 = d.daemon().status();
  const std::int64_t t0 = monotonic_ns();
  std::this_thread::sleep_for(3s);
  const auto s1 = d.daemon().status();
  const std::int64_t t1 = monotonic_ns();
  const sim::ControllerStats stats = controller.stop();
  const double worst_stall_ms = stalls.stop();

  ASSERT_EQ(d.stop(), 0);

  // The controller's view: the daemon answered (nearly) every state before the next one.
  ASSERT_GT(stats.commands, 0u);
  const double on_time = static_cast<double>(stats.commands_on_time) / static_cast<double>(stats.cycles);
  std::cout << "controller: " << stats.cycles << " cycles, " << stats.commands << " commands, "
            << stats.commands_on_time << " on time (" << on_time * 100 << " %), rtt mean "
            << stats.rtt_mean_us << " us max " << stats.rtt_max_us << " us; host stalled up to "
            << worst_stall_ms << " ms\n";
  EXPECT_EQ(stats.speed_violations, 0u);
  EXPECT_EQ(stats.sessions, 1u);
  // The status carries the link thread's counters: the session's first answers hold the robot while the
  // controller waits for controller.ready_frames good sensing frames, and nothing failed to send.
  EXPECT_GE(s1.link.held_answers, 1u);  // 7 here: ready_frames is 5
  EXPECT_EQ(s1.link.send_failures, 0u);
  EXPECT_EQ(s1.link.peer_filter_failures, 0u);

  // The recorder's view: one record per control cycle, ~250 per second, nearly all on fresh states.
  const LogSummary log = read_log(d.daemon().log_path());
  EXPECT_FALSE(log.truncated);
  EXPECT_EQ(log.spot_count, 22);
  // The header carries the thresholds the controller ran with (config/thresholds/derived.yaml).
  EXPECT_DOUBLE_EQ(log.delta_th, config::load_controller_params(kConfig).delta_th);
  EXPECT_DOUBLE_EQ(log.period_s, 0.004);
  ASSERT_FALSE(log.records.empty());
  const double a = static_cast<double>(t0) * 1e-9, b = static_cast<double>(t1) * 1e-9;
  std::size_t in_window = 0, fresh = 0;
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    const auto& r = log.records[i];
    if (i > 0) {
      EXPECT_GT(r.cycle, log.records[i - 1].cycle);
      EXPECT_GE(r.t_s, log.records[i - 1].t_s);
    }
    if (r.t_s >= a && r.t_s < b) {
      ++in_window;
      if (r.robot_fresh) ++fresh;
      EXPECT_EQ(r.counts.size(), 22u);
    }
  }
  const double rate = static_cast<double>(in_window) / (b - a);
  const double fresh_share =
      static_cast<double>(fresh) / static_cast<double>(std::max<std::size_t>(1, in_window));
  std::cout << "daemon: " << rate << " control cycles/s, " << fresh_share * 100 << " % on fresh states, "
            << log.records.size() << " records, " << log.events << " events\n";
  // The status' thread figures are published every 250 cycles (1 s): over the window the control
  // thread's count advanced by 250 per second, give or take one publication.
  const double window_s = static_cast<double>(t1 - t0) * 1e-9;
  const double status_cycles = static_cast<double>(control_cycles(s1) - control_cycles(s0));
  const bool steady = s1.link.state == "commanding" && on_time > 0.9 && std::abs(rate - 250.0) <= 12.5 &&
                      fresh_share > 0.9 &&
                      std::abs(status_cycles - 250.0 * window_s) <= 250.0 + 12.5 * window_s;
  CG_SKIP_IF_A_STALL_EXPLAINS(!steady, worst_stall_ms, "timing");
  EXPECT_EQ(s1.link.state, "commanding");
  EXPECT_EQ(s1.link.fault, "none");
  EXPECT_GT(on_time, 0.9);
  EXPECT_NEAR(rate, 250.0, 12.5);
  EXPECT_GT(fresh_share, 0.9);
  EXPECT_NEAR(status_cycles, 250.0 * window_s, 250.0 + 12.5 * window_s);
}

TEST_F(DaemonRuntimeTest, ReloadAppliesAValidFileAndRejectsATypoWhileCommanding) {
  const std::string config = dir_.file("cellguard.yaml");
  std::string text = absolute_config_text();
  // Spot 7 on its own calibration table, a copy that the test rewrites in place below.
  const std::string table = dir_.file("spot-07.yaml");
  const std::string table_text = read_text(source_path("config/calibration/spot-07.yaml"));
  write_text(table, table_text);
  std::string spots = read_text(source_path("config/spots/irb140-22.yaml"));
  const std::size_t spot7 = spots.find("{id: 7,");
  ASSERT_NE(spot7, std::string::npos);
  const std::size_t nominal = spots.find("calibration: nominal", spot7);
  ASSERT_NE(nominal, std::string::npos);
  spots.replace(nominal, std::string("calibration: nominal").size(), "calibration: " + table);
  write_text(dir_.file("spots.yaml"), spots);
  ASSERT_TRUE(replace_once(text, "spots: " + source_path("config/spots/irb140-22.yaml"),
                           "spots: " + dir_.file("spots.yaml")));
  write_text(config, text);
  DaemonThread d(options(config));
  ASSERT_TRUE(d.wait_ready());
  StallMonitor stalls;
  ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  const std::string hash0 = d.daemon().status().config_hash;
  ASSERT_FALSE(hash0.empty());

  // Valid: new release thresholds, inline instead of the shipped thresholds file.
  ASSERT_TRUE(replace_once(text, "thresholds: " + source_path("config/thresholds/derived.yaml"),
                           "delta_th: 12.0\n  epsilon: 0.15\n  delta_th_f: 7.5\n  epsilon_f: 0.25"));
  write_text(config, text);
  const supervisor::ReloadOutcome applied = d.daemon().reload();
  ASSERT_TRUE(applied.is_applied()) << applied.reason;
  EXPECT_TRUE(std::any_of(applied.changes.begin(), applied.changes.end(), [](const std::string& c) {
    return c.find("controller.delta_th") != std::string::npos;
  })) << "changes do not name controller.delta_th";
  const std::string hash1 = d.daemon().status().config_hash;
  EXPECT_NE(hash1, hash0);

  // Invalid: a misspelt key, through the control socket as `cellguard reload` sends it.
  std::string typo = text;
  ASSERT_TRUE(replace_once(typo, "epsilon: 0.15", "epsilonn: 0.15"));
  write_text(config, typo);
  const int line = line_of(typo, "epsilonn:");
  const supervisor::ReloadOutcome rejected = supervisor::request_reload(d.daemon().socket_path(), 30s);
  EXPECT_FALSE(rejected.is_applied());
  EXPECT_NE(rejected.reason.find(config + ":" + std::to_string(line) + ":"), std::string::npos)
      << rejected.reason;
  EXPECT_NE(rejected.reason.find("epsilonn"), std::string::npos) << rejected.reason;
  EXPECT_EQ(d.daemon().status().config_hash, hash1) << "a rejected file replaced the running configuration";

  // The sensing chain is the sensor thread's, read at start: a changed conversion is refused, not applied
  // to the controller alone.
  std::string sensing = text;
  ASSERT_TRUE(replace_once(sensing, "range_noise_v: 0.005", "range_noise_v: 0.008"));
  write_text(config, sensing);
  const supervisor::ReloadOutcome refused = d.daemon().reload();
  EXPECT_FALSE(refused.is_applied());
  EXPECT_NE(refused.reason.find("the sensing chain"), std::string::npos) << refused.reason;
  EXPECT_NE(refused.reason.find("needs a restart"), std::string::npos) << refused.reason;
  EXPECT_EQ(d.daemon().status().config_hash, hash1);
  write_text(config, text);
  // The same for a table rewritten under its old name, as `cellguard calibrate --out` does.
  std::string refitted = table_text;
  ASSERT_TRUE(
      replace_once(refitted, "{distance_m: 0.3000, volts: 2.13828}", "{distance_m: 0.3000, volts: 2.13000}"));
  write_text(table, refitted);
  const supervisor::ReloadOutcome table_refused = d.daemon().reload();
  EXPECT_FALSE(table_refused.is_applied());
  EXPECT_NE(table_refused.reason.find("the sensing chain"), std::string::npos) << table_refused.reason;
  write_text(table, table_text);

  // The daemon kept commanding through both.
  const std::uint64_t cycles = control_cycles(d.daemon().status());
  std::this_thread::sleep_for(1200ms);
  const auto after = d.daemon().status();
  if (after.link.state != "commanding") CG_SKIP_IF_HOST_STALLED(stalls, "left commanding");
  EXPECT_EQ(after.link.state, "commanding");
  EXPECT_GT(control_cycles(after), cycles);
  const sim::ControllerStats stats = controller.stop();
  EXPECT_EQ(stats.sessions, 1u);
  EXPECT_EQ(d.stop(), 0);
}

TEST_F(DaemonRuntimeTest, SilenceTimesTheLinkOutAndANewSessionRearms) {
  DaemonThread d(options());
  ASSERT_TRUE(d.wait_ready());
  sim::ControllerConfig c = controller_for(d.daemon().bound_port(), q0_);
  c.faults.silence_at_s = 1.0;
  c.faults.silence_s = 0.3;
  c.faults.restart_at_s = 2.0;
  StallMonitor stalls;
  ControllerThread controller(c);
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);

  CG_ASSERT_WITHIN(
      stalls, [&] { return d.daemon().status().link.fault == "comm timeout"; }, 3s,
      "no comm timeout during the silence (fault " << d.daemon().status().link.fault << ")");
  EXPECT_NE(d.daemon().status().link.state, "commanding");
  // The same session's states after the silence do not re-arm; the new session (at 2 s) does.
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  EXPECT_EQ(d.daemon().status().link.fault, "none");
  std::this_thread::sleep_for(300ms);
  const sim::ControllerStats stats = controller.stop();
  const double worst_stall_ms = stalls.stop();
  EXPECT_EQ(stats.sessions, 2u);
  EXPECT_EQ(stats.accepts, 2u);
  EXPECT_EQ(d.stop(), 0);
  std::cout << "controller: " << stats.commands << " commands, " << stats.states_lost
            << " states lost; host stalled up to " << worst_stall_ms << " ms\n";

  // While the controller was silent the control output held the robot: every cycle that ran on a robot
  // state older than the stale limit commanded a hold at zero speed.
  const LogSummary log = read_log(d.daemon().log_path());
  EXPECT_FALSE(log.truncated);
  const double robot_stale_s = config::load_controller_params(kConfig).robot_stale_s;
  std::size_t stale = 0, held = 0;
  for (const auto& r : log.records) {
    if (r.robot_fresh || !(r.robot_age_s > robot_stale_s)) continue;
    ++stale;
    const bool at_rest = std::all_of(r.qd_ref.begin(), r.qd_ref.end(), [](double v) { return v == 0.0; });
    if (r.hold && at_rest) ++held;
  }
  std::cout << stale << " cycles on a stale robot state, " << held << " of them held at zero speed\n";
  EXPECT_GE(stale, 50u) << "the 0.3 s silence should leave about 75 cycles on the own deadline";
  EXPECT_EQ(held, stale) << "a cycle on a stale robot state commanded motion";
}

TEST_F(DaemonRuntimeTest, ResetRearmsTheLinkAfterACommTimeoutOnlyOnceTheControllerIsBack) {
  DaemonThread d(options());
  ASSERT_TRUE(d.wait_ready());
  sim::ControllerConfig c = controller_for(d.daemon().bound_port(), q0_);
  c.faults.silence_at_s = 1.0;
  c.faults.silence_s = 1.0;  // long enough to ask for a reset while the controller is silent
  StallMonitor stalls;
  const auto started = std::chrono::steady_clock::now();
  ControllerThread controller(c);
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  // Ask only once the silence has begun: a host stall before it can time the link out too, and a reset
  // while the controller still sends is rightly accepted.
  std::this_thread::sleep_until(started + 1100ms);
  CG_ASSERT_WITHIN(
      stalls, [&] { return d.daemon().status().link.fault == "comm timeout"; }, 3s,
      "no comm timeout during the silence (fault " << d.daemon().status().link.fault << ")");

  // Through the control socket, as `cellguard reset` sends it: refused while the cause is there.
  const supervisor::ResetOutcome refused = supervisor::request_reset(d.daemon().socket_path(), 5s);
  EXPECT_FALSE(refused.rearmed);
  EXPECT_NE(refused.reason.find("silent"), std::string::npos) << refused.reason;
  EXPECT_EQ(d.daemon().status().link.fault, "comm timeout");

  // The controller is back in the same session: the fault stays latched until acknowledged.
  std::this_thread::sleep_until(started + 2300ms);
  EXPECT_EQ(d.daemon().status().link.fault, "comm timeout") << "the fault cleared itself";
  const supervisor::ResetOutcome rearmed = supervisor::request_reset(d.daemon().socket_path(), 5s);
  // A stall just before the reset leaves the latest state older than the timeout: rightly refused.
  if (!rearmed.rearmed) {
    CG_SKIP_IF_HOST_STALLED(stalls, "reset refused: " << rearmed.reason);
  }
  EXPECT_TRUE(rearmed.rearmed) << rearmed.reason;
  // Once seen in CI: after the accepted reset "comm timeout" again and no commanding. The link's rules do
  // not do that while the states keep coming (OrcaHardening.ARearmedLinkCommandsAgainUnlessTheStatesStop-
  // OnceMore, at every phase of the reset); it needs 20 ms without a state. The log says whose: the
  // controller's own time stamps (robot_time_s) of consecutive states far apart, its thread was held up
  // (the host: the stall monitor sees only stalls of the whole machine); 4 ms apart but received 20 ms
  // apart, or states lost, the delivery or the daemon.
  if (!wait_for([&] { return commanding(d.daemon()); }, 3s)) {
    const std::string fault = d.daemon().status().link.fault;
    controller.stop();
    ASSERT_EQ(d.stop(), 0);
    const LogSummary log = read_log(d.daemon().log_path());
    ASSERT_FALSE(log.note_t_s.empty()) << "no re-arm in the log";
    // Between states of consecutive sequence numbers: the controller's own lateness (a lost state is a
    // gap in the numbers instead).
    double sent_gap_s = 0.0, received_gap_s = 0.0;
    const cyclelog::CycleRecord* previous = nullptr;
    for (const auto& r : log.records) {
      if (r.t_s < log.note_t_s.back()) continue;
      received_gap_s = std::max(received_gap_s, r.robot_age_s);
      if (!r.robot_fresh) continue;
      if (previous != nullptr && r.robot_seq == previous->robot_seq + 1) {
        sent_gap_s = std::max(sent_gap_s, r.robot_time_s - previous->robot_time_s);
      }
      previous = &r;
    }
    const std::string figures = "after the re-arm the controller sent states up to " +
                                std::to_string(sent_gap_s * 1e3) + " ms apart, the daemon went up to " +
                                std::to_string(received_gap_s * 1e3) + " ms without one (link fault " +
                                fault + ")";
    // Three periods late or more, the controller alone leaves the daemon a gap near the comm timeout.
    const config::LinkSettings link = config::load_daemon_config(kConfig).link;
    if (sent_gap_s >= link.comm_timeout - link.period || stalls.worst_ms() >= kInconclusiveStallMs) {
      GTEST_SKIP() << "the host held the simulated controller up: " << figures;
    }
    FAIL() << "not commanding after the reset: " << figures;
  }
  EXPECT_EQ(d.daemon().status().link.fault, "none");
  const supervisor::ResetOutcome nothing = supervisor::request_reset(d.daemon().socket_path(), 5s);
  EXPECT_FALSE(nothing.rearmed);
  EXPECT_NE(nothing.reason.find("no latched"), std::string::npos) << nothing.reason;
  std::this_thread::sleep_for(200ms);
  const sim::ControllerStats stats = controller.stop();
  EXPECT_EQ(d.stop(), 0);
  EXPECT_EQ(stats.sessions, 1u) << "re-armed by a new session, not by the reset";
  const LogSummary log = read_log(d.daemon().log_path());
  EXPECT_EQ(std::count(log.notes.begin(), log.notes.end(), "link re-armed by cellguard reset"), 1)
      << "the reset is not in the cycle log";
}

TEST_F(DaemonRuntimeTest, AStrangerOnASecondPortCannotTakeOverOrEndTheSession) {
  DaemonThread d(options());
  ASSERT_TRUE(d.wait_ready());
  StallMonitor stalls;
  ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  const std::uint64_t cycles_before = control_cycles(d.daemon().status());
  const std::uint64_t dropped_before = d.daemon().status().link.dropped_datagrams;

  // From the controller's address (127.0.0.1) on another port: its definitions, a hello of a session of
  // its own, a state of it far ahead, a hello the daemon must reject and a bye. The link socket is
  // connected to the controller: the kernel drops them all before the link reads them.
  {
    udp::UdpSocket stranger(udp::Address{udp::kLoopback, 0});
    const udp::Address daemon{udp::kLoopback, d.daemon().bound_port()};
    labcomm::Encoder encoder;
    const auto tx_state = encoder.add<orca::RobotState>();
    const auto tx_session = encoder.add<orca::Session>();
    std::array<std::uint8_t, 1024> buffer{};
    auto send = [&](labcomm::EncodeResult r) {
      (void)stranger.send_to(std::span(buffer).first(r.size), daemon);
    };
    send(encoder.write_version(buffer));
    for (std::size_t i = 0; i < encoder.sample_count(); ++i) send(encoder.write_sample_def(i, buffer));
    const orca::Session hello = orca::test::make_hello(0x0bad);
    send(encoder.write(tx_session, hello, buffer));
    orca::RobotState far;
    far.session_id = hello.session_id;
    far.seq = 1'000'000'000;
    send(encoder.write(tx_state, far, buffer));
    orca::Session rejected = hello;
    rejected.period_us = 1000;
    send(encoder.write(tx_session, rejected, buffer));
    orca::Session bye = hello;
    bye.kind = static_cast<std::int32_t>(orca::SessionKind::bye);
    send(encoder.write(tx_session, bye, buffer));
    std::this_thread::sleep_for(1s);
    std::array<std::uint8_t, 2048> rx{};
    std::size_t answers = 0;
    while (stranger.try_receive(rx).status != udp::RecvStatus::no_data) ++answers;
    EXPECT_EQ(answers, 0u) << "the daemon answered the stranger";
  }
  const auto s = d.daemon().status();
  const sim::ControllerStats stats = controller.stop();
  const double worst_stall_ms = stalls.stop();
  EXPECT_EQ(d.stop(), 0);
  const double on_time = static_cast<double>(stats.commands_on_time) / static_cast<double>(stats.cycles);
  std::cout << "after the hijack attempt: " << stats.commands << " commands for " << stats.cycles
            << " states (" << on_time * 100 << " % on time), link " << s.link.state << "; host stalled up to "
            << worst_stall_ms << " ms\n";
  EXPECT_EQ(stats.sessions, 1u);
  EXPECT_EQ(stats.wrong_session, 0u) << "commands of another session reached the controller";
  EXPECT_EQ(s.link.dropped_datagrams, dropped_before) << "the stranger's datagrams reached the link";
  EXPECT_GT(control_cycles(s), cycles_before);
  EXPECT_EQ(s.link.state, "commanding");
  EXPECT_EQ(s.link.fault, "none");
}

TEST_F(DaemonRuntimeTest, FivePercentLossKeepsCommanding) {
  DaemonThread d(options());
  ASSERT_TRUE(d.wait_ready());
  sim::ControllerConfig c = controller_for(d.daemon().bound_port(), q0_);
  c.faults.loss = 0.05;
  c.seed = 7;
  StallMonitor stalls;
  ControllerThread controller(c);
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  bool left = false;
  const auto end = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < end) {
    const auto s = d.daemon().status();
    if (s.link.state != "commanding") left = true;
    std::this_thread::sleep_for(10ms);
  }
  const sim::ControllerStats stats = controller.stop();
  const double worst_stall_ms = stalls.stop();
  const auto s = d.daemon().status();
  EXPECT_EQ(d.stop(), 0);
  EXPECT_GT(stats.states_lost, 0u);
  std::cout << "controller: " << stats.states_lost << " of " << stats.cycles << " states lost, "
            << stats.commands << " commands; daemon missed " << s.link.missed_periods
            << " periods; host stalled up to " << worst_stall_ms << " ms\n";
  CG_SKIP_IF_A_STALL_EXPLAINS(left, worst_stall_ms, "the link left commanding");
  EXPECT_FALSE(left) << "5 % loss (single losses) made the link leave commanding: " << s.link.fault;
  EXPECT_EQ(stats.sessions, 1u);
  EXPECT_GT(s.link.missed_periods, 0u);
}

TEST_F(DaemonRuntimeTest, StalledSensorThreadStopsTheRobotWithinTwoSensorPeriods) {
  DaemonThread d(options());
  ASSERT_TRUE(d.wait_ready());
  StallMonitor stalls;
  ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  std::this_thread::sleep_for(500ms);

  const std::int64_t stalled_ns = monotonic_ns();
  runtime::DaemonTestAccess::stall_sensor(d.daemon(), true);
  EXPECT_TRUE(wait_for([&] { return d.daemon().status().override_reason == "sensor_stale"; }, 2s))
      << d.daemon().status().override_reason;
  EXPECT_EQ(d.daemon().status().danger_level, "stop");
  std::this_thread::sleep_for(200ms);
  runtime::DaemonTestAccess::stall_sensor(d.daemon(), false);
  std::this_thread::sleep_for(200ms);
  controller.stop();
  const double worst_stall_ms = stalls.stop();
  EXPECT_EQ(d.stop(), 0);

  // From the records: the last frame before the stall, and the first stop for a stale frame after it.
  const LogSummary log = read_log(d.daemon().log_path());
  const double stall_s = static_cast<double>(stalled_ns) * 1e-9;
  const cyclelog::CycleRecord* first_stop = nullptr;
  double last_scan_s = -1.0;
  bool stopped_at_stall =
      false;  // a stale-frame stop (from a host stall) still latched when the test stalled
  for (const auto& r : log.records) {
    if (r.t_s < stall_s - 0.1) continue;
    const bool stale_stop =
        r.override_reason == static_cast<std::uint8_t>(control::OverrideReason::kSensorStale);
    if (r.t_s < stall_s) {
      stopped_at_stall = stale_stop;
      if (!stale_stop) last_scan_s = std::max(last_scan_s, r.scan_time_s);
      continue;
    }
    if (!stale_stop && first_stop == nullptr) last_scan_s = std::max(last_scan_s, r.scan_time_s);
    if (stale_stop && first_stop == nullptr) first_stop = &r;
  }
  CG_SKIP_IF_A_STALL_EXPLAINS(stopped_at_stall, worst_stall_ms,
                              "a stale-frame stop was already latched when the sensor thread was stalled");
  ASSERT_FALSE(stopped_at_stall) << "a stale-frame stop was active before the sensor thread was stalled";
  ASSERT_NE(first_stop, nullptr) << "no record stops for a stale sensor frame";
  EXPECT_EQ(first_stop->level, static_cast<std::uint8_t>(control::DangerLevel::kStop));
  EXPECT_GT(first_stop->sensor_age_s, 0.008);
  // The stop is decided by the first cycle that sees the frame older than 2 sensor periods: the cycle
  // before it still saw a frame of at most 8 ms (plus the time it woke late).
  const auto at = std::find_if(log.records.begin(), log.records.end(),
                               [&](const cyclelog::CycleRecord& r) { return &r == first_stop; });
  ASSERT_NE(at, log.records.begin());
  const cyclelog::CycleRecord& before = *(at - 1);
  const double reaction_s = first_stop->t_s - stall_s;
  std::cout << "stall -> first sensor_stale stop: " << reaction_s * 1e3 << " ms (frame age "
            << first_stop->sensor_age_s * 1e3 << " ms; the cycle before saw " << before.sensor_age_s * 1e3
            << " ms); host stalled up to " << worst_stall_ms << " ms\n";
  // The stop is decided by the first control cycle after the frame is older than the stale limit. The
  // sensor thread may be inside a scan when the stall begins (one more frame, up to a sensor period
  // later); then the stale limit, plus one control period until a cycle runs, plus 1 ms of wake-up.
  const control::ControllerParams params = config::load_controller_params(kConfig);
  const double sensor_period_s = config::load_daemon_config(kConfig).daq.sample_period;
  const double wake_slack_s = 0.001;
  const double max_age_s = params.sensor_stale_s + params.period_s + wake_slack_s;
  const double max_reaction_s = sensor_period_s + max_age_s;
  EXPECT_LE(before.sensor_age_s, params.sensor_stale_s + 1e-6);
  const bool in_time = reaction_s < max_reaction_s && first_stop->sensor_age_s < max_age_s;
  CG_SKIP_IF_A_STALL_EXPLAINS(!in_time, worst_stall_ms, "timing");
  EXPECT_LT(reaction_s, max_reaction_s);
  EXPECT_LT(first_stop->sensor_age_s, max_age_s);
}

// The control thread stalls for 100 ms while the robot moves: the link answers every state on its own,
// braking from the last reference it sent (the speed falls by at most max_acceleration * period a period
// along the same path, the position advances by the mean speed: no jump), stops with the fault "control
// answers late" after daemon.link.max_late_answers states without an answer, and keeps the robot at rest
// after the control thread is back (the fault is latched until `cellguard reset`).
TEST_F(DaemonRuntimeTest, StalledControlThreadIsBrakedByTheLinkAndEndsInAControlledStop) {
  constexpr auto kStall = 100ms;
  DaemonThread d(options());
  ASSERT_TRUE(d.wait_ready());
  std::vector<sim::ReceivedCommand> commands;
  commands.reserve(6000);  // 24 s of commands at 250 Hz
  sim::ControllerConfig c = controller_for(d.daemon().bound_port(), q0_);
  c.command_samples = &commands;
  StallMonitor stalls;
  ControllerThread controller(c);
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  // The task under way: after the start pose, the move down to the first screw, 0.5 s to take it, the move
  // up, then the long move across to the box (or again after a protective stop).
  ASSERT_TRUE(wait_for([&] { return controller.controller().commanded_speed() > 0.2; }, 15s))
      << "the robot never moved faster than 0.2 rad/s";
  const std::int64_t stalled_ns = monotonic_ns();
  runtime::DaemonTestAccess::stall_control(d.daemon(), true);
  std::int64_t fault_ns = 0;
  while (monotonic_ns() - stalled_ns < std::chrono::nanoseconds(kStall).count()) {
    if (fault_ns == 0 && d.daemon().status().link.fault == "control answers late") fault_ns = monotonic_ns();
    std::this_thread::sleep_for(1ms);
  }
  runtime::DaemonTestAccess::stall_control(d.daemon(), false);
  const std::int64_t released_ns = monotonic_ns();
  std::this_thread::sleep_for(500ms);
  const auto after = d.daemon().status();
  const sim::ControllerStats stats = controller.stop();
  const double worst_stall_ms = stalls.stop();
  EXPECT_EQ(d.stop(), 0);

  // The fault, named, and latched after the control thread answers again.
  EXPECT_EQ(after.link.state, "fault");
  EXPECT_EQ(after.link.fault, "control answers late");
  // The status counts the states the link answered on its own.
  EXPECT_GE(after.link.late_answers, static_cast<std::uint64_t>(link_limits(kConfig).max_late_answers));
  EXPECT_EQ(after.link.send_failures, 0u);
  EXPECT_EQ(stats.speed_violations, 0u);
  EXPECT_EQ(stats.sessions, 1u);

  const LinkLimits limits = link_limits(kConfig);
  const double period_s = limits.period_s;
  const std::int64_t stall_us = stalled_ns / 1000, released_us = released_ns / 1000;
  const auto first_in_stall =
      std::find_if(commands.begin(), commands.end(),
                   [&](const sim::ReceivedCommand& r) { return r.received_us >= stall_us; });
  ASSERT_NE(first_in_stall, commands.begin()) << "no command before the stall";
  ASSERT_NE(first_in_stall, commands.end()) << "no command after the stall began";
  ASSERT_LT(commands.size(), commands.capacity()) << "the command trace is full: the end is missing";
  const orca::JointCommand& last_before = (first_in_stall - 1)->command;
  double speed_before = 0.0;
  for (const double v : last_before.qd_ref) speed_before = std::max(speed_before, std::abs(v));
  ASSERT_GT(speed_before, 0.05) << "the robot was not moving when the control thread stalled: braking unseen";

  // Every command from the last one before the stall on: the speed changes by at most the acceleration
  // limit a period, and, once the control thread's cycle in flight is over (2 periods), only falls, along
  // the same path, with the position advancing by the mean speed of the period.
  std::size_t in_stall = 0, accel_violations = 0, rises = 0, jumps = 0;
  std::int64_t rest_us = 0;
  double max_speed_after_3 = 0.0, max_speed_after_10 = 0.0;
  const std::int64_t braking_from_us = stall_us + static_cast<std::int64_t>(2 * period_s * 1e6);
  for (auto it = first_in_stall; it != commands.end(); ++it) {
    const orca::JointCommand& prev = (it - 1)->command;
    const orca::JointCommand& cmd = it->command;
    if (it->received_us < released_us) ++in_stall;
    double speed = 0.0;
    for (std::size_t j = 0; j < orca::kJoints; ++j) {
      speed = std::max(speed, std::abs(cmd.qd_ref[j]));
      const double dv = std::abs(cmd.qd_ref[j] - prev.qd_ref[j]);
      if (dv > limits.max_acceleration[j] * period_s * (1 + 1e-9) + 1e-12) ++accel_violations;
      if (it->received_us < braking_from_us) continue;
      if (std::abs(cmd.qd_ref[j]) > std::abs(prev.qd_ref[j]) + 1e-12 ||
          cmd.qd_ref[j] * prev.qd_ref[j] < 0.0) {
        ++rises;
      }
      const double expected_step = 0.5 * (cmd.qd_ref[j] + prev.qd_ref[j]) * period_s;
      if (cmd.mode != prev.mode || std::abs(cmd.q_ref[j] - prev.q_ref[j] - expected_step) > 1e-9) ++jumps;
    }
    const double periods = static_cast<double>(it->received_us - stall_us) * 1e-6 / period_s;
    if (periods >= 3.0) max_speed_after_3 = std::max(max_speed_after_3, speed);
    if (periods >= 10.0) max_speed_after_10 = std::max(max_speed_after_10, speed);
    if (rest_us == 0 && speed == 0.0) rest_us = it->received_us;
  }
  double periods_to_rest = 0.0;  // the slowest joint's speed over its deceleration limit
  for (std::size_t j = 0; j < orca::kJoints; ++j) {
    periods_to_rest =
        std::max(periods_to_rest, std::abs(last_before.qd_ref[j]) / (limits.max_acceleration[j] * period_s));
  }
  const double fault_ms = fault_ns != 0 ? static_cast<double>(fault_ns - stalled_ns) * 1e-6 : -1.0;
  const double rest_ms = rest_us != 0 ? static_cast<double>(rest_us - stall_us) * 1e-3 : -1.0;
  std::cout << "control thread stalled " << std::chrono::milliseconds(kStall).count() << " ms at "
            << speed_before << " rad/s: " << in_stall << " commands during the stall (" << stats.states_sent
            << " states in all), max |qd| " << max_speed_after_3 << " rad/s after 3 periods, "
            << max_speed_after_10 << " rad/s after 10; at rest after " << rest_ms << " ms ("
            << std::ceil(periods_to_rest) << " periods of braking needed); fault after " << fault_ms
            << " ms; host stalled up to " << worst_stall_ms << " ms\n";
  EXPECT_EQ(accel_violations, 0u) << "a speed step beyond the acceleration limit";
  EXPECT_EQ(rises, 0u) << "the speed rose or turned while the link braked";
  EXPECT_EQ(jumps, 0u) << "the position did not follow the braking speed";
  ASSERT_NE(rest_us, 0) << "the robot never came to rest";
  // After the stall began: the first late answer within 2 periods (the cycle in flight, then a state
  // unanswered for the answer deadline), rest once the braking is done, one period of slack each.
  const double braking_ms = (2.0 + std::ceil(periods_to_rest) + 1.0) * period_s * 1e3;
  const double max_fault_ms = (2.0 + limits.max_late_answers) * period_s * 1e3 +
                              static_cast<double>(runtime::kAnswerDeadlineNs) * 1e-6;
  const bool in_time = rest_ms <= braking_ms && fault_ns != 0 && fault_ms <= max_fault_ms;
  const std::size_t min_in_stall = static_cast<std::size_t>(0.1 / period_s) - 2;
  CG_SKIP_IF_A_STALL_EXPLAINS(!in_time || in_stall < min_in_stall, worst_stall_ms, "timing");
  EXPECT_GE(in_stall, min_in_stall) << "the link did not answer every state on its own";
  EXPECT_LE(rest_ms, braking_ms);
  EXPECT_NE(fault_ns, 0) << "no fault during the stall";
  EXPECT_LE(fault_ms, max_fault_ms);
}

// The main configuration with daemon.daq.lost_after replaced (absolute paths, in the test's folder).
std::string config_with_lost_after(const TempDir& dir, double lost_after_s) {
  std::string text = absolute_config_text();
  EXPECT_TRUE(replace_once(text, "lost_after: 0.5", "lost_after: " + std::to_string(lost_after_s)));
  const std::string path = dir.file("cellguard.yaml");
  write_text(path, text);
  return path;
}

// DAQ timeouts shorter than daemon.daq.lost_after are ridden out: counted, the robot stopped while no
// frame comes, and moving again once scans return. A DAQ that fails for longer is lost: a latched fault
// named in the status, the robot stays stopped, systemd's watchdog is no longer fed. A DAQ that fails at
// once (io_error) does not keep the sensor thread busy.
TEST_F(DaemonRuntimeTest, DaqTimeoutsAreRiddenOutAndALostDaqIsANamedFaultWithoutWatchdogPings) {
  FakeServiceManager manager(dir_.file("notify.sock"), std::chrono::microseconds(200'000));
  ASSERT_TRUE(manager.bound());
  {
    DaemonThread d(options(config_with_lost_after(dir_, 0.4)));
    ASSERT_TRUE(d.wait_ready());
    StallMonitor stalls;
    ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
    CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
    ASSERT_TRUE(wait_for([&] { return d.daemon().status().override_reason == "none"; }, 3s))
        << d.daemon().status().override_reason;

    // Transient: 150 ms of timeouts.
    runtime::DaemonTestAccess::inject_daq_error(d.daemon(), daq::DaqError::timeout);
    EXPECT_TRUE(wait_for([&] { return d.daemon().status().override_reason == "sensor_stale"; }, 1s))
        << "no stop while the DAQ timed out: " << d.daemon().status().override_reason;
    std::this_thread::sleep_for(150ms);
    runtime::DaemonTestAccess::inject_daq_error(d.daemon(), daq::DaqError::ok);
    const std::uint64_t timeouts = runtime::DaemonTestAccess::daq_read_errors(d.daemon());
    const bool recovered = wait_for([&] { return d.daemon().status().override_reason == "none"; }, 3s);
    EXPECT_EQ(d.daemon().status().state, supervisor::DaemonState::running)
        << d.daemon().status().state_detail;
    EXPECT_GE(timeouts, 10u) << "150 ms of timeouts are about 37 failed reads";
    EXPECT_TRUE(recovered) << "the robot did not move again after the DAQ came back: "
                           << d.daemon().status().override_reason;
    (void)manager.count("WATCHDOG=1");
    std::this_thread::sleep_for(300ms);
    const int pings_running = manager.count("WATCHDOG=1");
    EXPECT_GE(pings_running, 1) << "the watchdog was not fed while the daemon ran";

    // Lost: every read fails at once. The sensor thread paces its retries instead of spinning.
    const std::int64_t failed_ns = monotonic_ns();
    runtime::DaemonTestAccess::inject_daq_error(d.daemon(), daq::DaqError::io_error);
    const std::vector<double> shares = cpu_shares({"cg-sensor"}, 200ms);
    bool lost = false;
    EXPECT_TRUE(wait_for(
        [&] {
          lost = d.daemon().status().state == supervisor::DaemonState::fault;
          return lost;
        },
        3s))
        << "the DAQ was not declared lost";
    const double lost_after_s = static_cast<double>(monotonic_ns() - failed_ns) * 1e-9;
    const supervisor::DaemonStatus faulted = d.daemon().status();
    EXPECT_NE(faulted.state_detail.find("DAQ lost"), std::string::npos) << faulted.state_detail;
    EXPECT_NE(faulted.state_detail.find(std::string(daq::message(daq::DaqError::io_error))),
              std::string::npos)
        << faulted.state_detail;
    EXPECT_EQ(faulted.danger_level, "stop");
    (void)manager.count("WATCHDOG=1");
    // Latched: the DAQ coming back does not end the fault.
    runtime::DaemonTestAccess::inject_daq_error(d.daemon(), daq::DaqError::ok);
    std::this_thread::sleep_for(600ms);
    const int pings_lost = manager.count("WATCHDOG=1");
    const supervisor::DaemonStatus later = d.daemon().status();
    controller.stop();
    EXPECT_EQ(d.stop(), 0);

    std::cout << "DAQ: " << timeouts << " timeouts ridden out; io_error -> fault after " << lost_after_s * 1e3
              << " ms (lost_after 400 ms); sensor thread CPU while failing " << shares[0] * 100
              << " %; watchdog pings: " << pings_running << " in 300 ms running, " << pings_lost
              << " in 600 ms after the fault\n";
    EXPECT_EQ(pings_lost, 0);
    EXPECT_EQ(later.state, supervisor::DaemonState::fault);
    EXPECT_EQ(later.danger_level, "stop");
    EXPECT_LT(shares[0], 0.2) << "the sensor thread busy-waits on a failing DAQ";
    EXPECT_GE(lost_after_s, 0.4 - 0.02);
    EXPECT_LT(lost_after_s, 0.4 + 0.3);  // plus the supervisor's 100 ms tick and slack

    // The records: no cycle after the DAQ was lost commanded motion away from the stop.
    const LogSummary log = read_log(d.daemon().log_path());
    const double lost_s = static_cast<double>(failed_ns) * 1e-9 + lost_after_s;
    std::size_t after = 0, stopped = 0;
    for (const auto& r : log.records) {
      if (r.t_s < lost_s) continue;
      ++after;
      if (r.level == static_cast<std::uint8_t>(control::DangerLevel::kStop)) ++stopped;
    }
    EXPECT_GT(after, 50u);
    EXPECT_EQ(stopped, after);
  }
}

// A DAQ that refuses to start when run() begins: run() reports it and leaves no thread behind (before,
// the recorder thread was already running and left joinable: std::terminate).
TEST_F(DaemonRuntimeTest, ADaqThatDoesNotStartEndsRunWithAnErrorAndNoThreadLeft) {
  runtime::Daemon daemon(options());
  runtime::DaemonTestAccess::inject_daq_start_error(daemon, daq::DaqError::device_busy);
  try {
    (void)daemon.run();
    ADD_FAILURE() << "run() returned although the DAQ did not start";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("DAQ"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(daemon.ready());
  for (const char* name : {"cg-sensor", "cg-control", "cg-link"}) EXPECT_LT(thread_cpu_s(name), 0.0) << name;
}

// A throw on run()'s thread once every thread runs (here from the test hook; in the daemon any failure
// of the supervisor's start) ends run() with the exception, after the threads were stopped and joined.
TEST_F(DaemonRuntimeTest, AThrowAfterTheThreadsStartedStopsAndJoinsThem) {
  runtime::Daemon daemon(options());
  bool threads_ran = false;
  runtime::DaemonTestAccess::on_threads_started(daemon, [&threads_ran] {
    threads_ran = thread_cpu_s("cg-sensor") >= 0.0 && thread_cpu_s("cg-control") >= 0.0 &&
                  thread_cpu_s("cg-link") >= 0.0;
    throw std::runtime_error("injected start-up failure");
  });
  EXPECT_THROW((void)daemon.run(), std::runtime_error);
  EXPECT_TRUE(threads_ran) << "the hook ran before the real-time threads existed";
  for (const char* name : {"cg-sensor", "cg-control", "cg-link"}) {
    EXPECT_LT(thread_cpu_s(name), 0.0) << name << " still exists";
  }
}

// Reloads from another thread while the supervisor's housekeeping frees old snapshots (the race of the
// retained list): every applied reload reaches the control thread, whose reported configuration version
// catches up with the published one.
TEST_F(DaemonRuntimeTest, ConcurrentReloadsReachTheControlThread) {
  DaemonThread d(options());  // each reload reads the same file again: a new version all the same
  ASSERT_TRUE(d.wait_ready());
  StallMonitor stalls;
  ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  ASSERT_TRUE(
      wait_for([&] { return runtime::DaemonTestAccess::config_versions(d.daemon()).control == 1; }, 2s));

  constexpr int kReloads = 30;
  std::atomic<int> applied{0};
  std::atomic<bool> reloading{true};
  std::thread reloader([&] {
    for (int i = 0; i < kReloads; ++i) {
      if (d.daemon().reload().is_applied()) ++applied;
    }
    reloading = false;
  });
  // Meanwhile status requests, as `cellguard status` makes them.
  int polls = 0;
  while (reloading.load()) {
    const auto versions = runtime::DaemonTestAccess::config_versions(d.daemon());
    EXPECT_LE(versions.control, versions.published);
    ++polls;
    std::this_thread::sleep_for(5ms);
  }
  reloader.join();
  ASSERT_EQ(applied.load(), kReloads);
  const std::int64_t done_ns = monotonic_ns();
  const auto published = runtime::DaemonTestAccess::config_versions(d.daemon()).published;
  EXPECT_EQ(published, static_cast<std::uint64_t>(kReloads + 1));
  const bool reached = wait_for(
      [&] { return runtime::DaemonTestAccess::config_versions(d.daemon()).control == published; }, 2s);
  const double pickup_ms = static_cast<double>(monotonic_ns() - done_ns) * 1e-6;
  const auto s = d.daemon().status();
  controller.stop();
  EXPECT_EQ(d.stop(), 0);
  std::cout << kReloads << " reloads applied beside " << polls << " status polls; control thread at version "
            << published << " " << pickup_ms << " ms after the last (reports every 25 cycles); link "
            << s.link.state << '\n';
  EXPECT_TRUE(reached) << "the control thread never used version " << published;
  EXPECT_LT(pickup_ms, 500.0);
  if (s.link.state != "commanding") CG_SKIP_IF_HOST_STALLED(stalls, "left commanding");
  EXPECT_EQ(s.link.state, "commanding");
}

// No daemon thread busy-waits: with a controller commanding, and with none (the link waits for a
// session), each real-time thread uses a small share of a CPU.
TEST_F(DaemonRuntimeTest, NoDaemonThreadBusyWaits) {
  DaemonThread d(options());
  ASSERT_TRUE(d.wait_ready());
  const std::vector<std::string> names{"cg-sensor", "cg-control", "cg-link"};
  const std::vector<double> idle = cpu_shares(names, 1s);
  StallMonitor stalls;
  std::vector<double> commanding;
  {
    ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
    CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
    commanding = cpu_shares(names, 1s);
  }
  const std::vector<double> after_session = cpu_shares(names, 1s);
  EXPECT_EQ(d.stop(), 0);
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::cout << names[i] << ": CPU " << idle[i] * 100 << " % without a controller, " << commanding[i] * 100
              << " % commanding, " << after_session[i] * 100 << " % after the session ended\n";
    EXPECT_GE(idle[i], 0.0) << names[i] << " not found";
    EXPECT_LT(idle[i], 0.25) << names[i];
    EXPECT_LT(commanding[i], 0.25) << names[i];
    EXPECT_LT(after_session[i], 0.25) << names[i];
  }
}

// The distinct raw scans of a log's records, in order (as the replay source gives them).
std::vector<std::vector<std::int16_t>> distinct_scans(const LogSummary& log) {
  std::vector<std::vector<std::int16_t>> scans;
  std::int64_t last = -1;
  for (const auto& r : log.records) {
    if (r.counts.size() == 0 || r.scan_number == last) continue;
    last = r.scan_number;
    scans.emplace_back(r.counts.begin(), r.counts.end());
  }
  return scans;
}

// `daq.source: replay`: the raw counts of a recorded run feed the sensing chain in real time; the daemon
// commands the controller on them and records them again, in the recorded order.
TEST_F(DaemonRuntimeTest, ReplaySourceFeedsTheRecordedCountsInOrder) {
  const std::string recorded = dir_.file("recorded.log");
  {
    runtime::DaemonOptions o = options();
    o.log_path = recorded;
    DaemonThread d(o);
    ASSERT_TRUE(d.wait_ready());
    StallMonitor stalls;
    ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
    CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
    std::this_thread::sleep_for(1500ms);
    (void)controller.stop();
    EXPECT_EQ(d.stop(), 0);
  }
  const auto source_scans = distinct_scans(read_log(recorded));
  ASSERT_GT(source_scans.size(), 300u);

  const runtime::DaemonOptions o = replay_options(recorded);
  {
    DaemonThread d(o);
    ASSERT_TRUE(d.wait_ready());
    StallMonitor stalls;
    ControllerThread controller(controller_for(d.daemon().bound_port(), q0_));
    CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
    std::this_thread::sleep_for(1000ms);
    (void)controller.stop();
    EXPECT_EQ(d.stop(), 0);
  }
  const auto replayed = distinct_scans(read_log(o.log_path));
  ASSERT_GT(replayed.size(), 150u) << "about 250 scans a second";
  // Every scan the replayed run used is a recorded one, in the recorded order (the control thread may
  // skip a scan, never reorder or invent one).
  std::size_t at = 0;
  std::size_t first = 0;
  for (std::size_t i = 0; i < replayed.size(); ++i) {
    while (at < source_scans.size() && source_scans[at] != replayed[i]) ++at;
    ASSERT_LT(at, source_scans.size()) << "replayed scan " << i << " is not in the recorded order";
    if (i == 0) first = at;
  }
  // The replay starts at the beginning of the recording, not somewhere in it. The control thread may skip
  // the first scans too (a slow start, e.g. under ThreadSanitizer, missed the first one): within 0.1 s.
  EXPECT_LE(first, 25u) << "the replay starts at recorded scan " << first << ", not at the first ones";
}

TEST_F(DaemonRuntimeTest, AReplayFileThatIsNotALogIsAConfigurationError) {
  const std::string junk = dir_.file("junk.log");
  write_text(junk, "not a log\n");
  const runtime::DaemonOptions o = replay_options(junk);
  try {
    runtime::Daemon daemon(o);
    (void)daemon.run();
    ADD_FAILURE() << "a replay file that is not a log was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("daemon.daq.replay_file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a cellguard log"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cellguard::daemon_test
