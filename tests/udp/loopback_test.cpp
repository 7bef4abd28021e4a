// The daemon side of the ORCA link (DaemonCodec + SessionRules over cellguard_udp) against the simulated
// controller over 127.0.0.1: session start, steady state, faults, timeout, restart, strangers.

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iostream>
#include <thread>

#include "drivers/labcomm/labcomm.hpp"
#include "tests/udp/host_timing.hpp"
#include "tests/udp/loopback_daemon.hpp"
#include "tools/cli/arguments.hpp"
#include "tools/cli/sim_controller_command.hpp"
#include "tools/sim_controller/simulated_controller.hpp"

namespace cellguard::test {
namespace {

using orca::LinkFault;
using orca::LinkState;

constexpr double kPeriodS = 0.004;

struct PairRun {
  sim::ControllerStats controller;
  orca::JointVector final_q{};
  bool realtime = false;           // both loops ran SCHED_FIFO
  std::int64_t host_stall_us = 0;  // the longest a 1 ms sleeper woke late during the run
};

// Runs the controller for `duration_s` in its own thread against `daemon`, which runs a little longer.
PairRun run_pair(LoopbackDaemon& daemon, sim::SimulatedController& controller, const orca::LinkConfig& link,
                 double duration_s) {
  PairRun run;
  std::atomic<bool> controller_realtime{false};
  StallMonitor monitor;
  std::thread controller_thread([&] {
    controller_realtime = try_realtime();
    run.controller = controller.run();
  });
  std::thread daemon_thread([&] {
    run.realtime = try_realtime();
    daemon.run(link, duration_s + 0.1, sinusoid);
  });
  daemon_thread.join();
  controller_thread.join();
  const std::int64_t stall_us = monitor.stop();
  run.realtime = run.realtime && controller_realtime;
  // A stall may hit one thread only (one vCPU): the loops' own lateness counts too.
  run.host_stall_us = std::max({stall_us, run.controller.max_tick_late_us, daemon.record().max_loop_gap_us});
  report_unsteady_host(run);
  run.final_q = controller.servo().q();
  return run;
}

sim::ControllerConfig controller_config(const LoopbackDaemon& daemon, double duration_s) {
  sim::ControllerConfig c;
  c.daemon = daemon.address();
  c.duration_s = duration_s;
  c.seed = 7;
  return c;
}

bool reached(const DaemonRecord& r, LinkState state) {
  return std::any_of(r.changes.begin(), r.changes.end(),
                     [&](const StateChange& c) { return c.state == state; });
}

// The controller ends every run with a bye (to idle); the state the link was in until then.
LinkState state_before_bye(const LoopbackDaemon& daemon) {
  const std::vector<StateChange>& changes = daemon.record().changes;
  EXPECT_EQ(daemon.counters().byes, 1u);
  EXPECT_EQ(daemon.final_state(), LinkState::idle);
  if (changes.size() < 2) return LinkState::idle;
  return changes[changes.size() - 2].state;
}

TEST(OrcaLoopback, SessionStartsAndRunsAt250HzWithoutMisses) {
  LoopbackDaemon daemon;
  sim::SimulatedController controller(controller_config(daemon, 2.0));
  const PairRun run = run_pair(daemon, controller, loopback_link_config(), 2.0);
  const sim::ControllerStats& s = run.controller;
  const orca::LinkCounters& c = daemon.counters();
  EXPECT_EQ(s.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_EQ(s.sessions, 1u);
  EXPECT_EQ(s.accepts, 1u);
  EXPECT_EQ(c.hellos_accepted, 1u);
  // Every state after the accept was answered before the controller's next tick.
  const std::uint64_t allowed = allowed_misses(run, s.cycles);
  EXPECT_NEAR(static_cast<double>(s.cycles), 2.0 / kPeriodS, 5.0 + static_cast<double>(allowed));  // overruns
  EXPECT_LE(s.overruns, allowed);
  EXPECT_LE(s.missed, allowed);
  EXPECT_LE(s.late, allowed);
  EXPECT_GE(s.commands_on_time + 3 + allowed, s.states_sent);
  EXPECT_LE(c.missed_periods, allowed);
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(c.stale + c.malformed + c.not_finite, 0u);
  if (host_was_steady(run)) {
    EXPECT_LE(s.rtt_max_us, 4000);  // answered before the next tick
  }

  // Commanding began after the quality window filled, bumpless, and the robot followed the sinusoid.
  const DaemonRecord& r = daemon.record();
  ASSERT_TRUE(reached(r, LinkState::commanding));
  ASSERT_EQ(r.commanding_starts.size(), 1u);
  EXPECT_EQ(r.commanding_starts[0].commanded, r.commanding_starts[0].measured);
  EXPECT_GT(std::abs(run.final_q[0] - sim::ControllerConfig{}.q0[0]), 0.005);
  EXPECT_TRUE(orca::has_status(s.status, orca::StatusBit::external_control_active));
}

TEST(OrcaLoopback, LossBurstShorterThanTheLimitIsHeldAndCounted) {
  LoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.5);
  cc.faults.burst_at_s = 1.0;
  cc.faults.burst_length = 3;  // 12 ms < 20 ms limit
  sim::SimulatedController controller(cc);
  const PairRun run = run_pair(daemon, controller, loopback_link_config(), 1.5);
  const orca::LinkCounters& c = daemon.counters();
  EXPECT_EQ(run.controller.states_lost, 3u);
  EXPECT_EQ(run.controller.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_GE(run.controller.missed, 3u);
  EXPECT_GE(c.missed_periods, 2u);  // 3 states missing = 2..3 own-deadline ticks
  EXPECT_LE(c.missed_periods, 4u + allowed_misses(run, run.controller.cycles));
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(state_before_bye(daemon), LinkState::commanding);
}

TEST(OrcaLoopback, SilenceStopsWithinTheLimitAndANewSessionReArmsBumplessly) {
  LoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 2.4);
  cc.faults.silence_at_s = 0.8;
  cc.faults.silence_s = 0.3;
  cc.faults.restart_at_s = 1.4;
  sim::SimulatedController controller(cc);
  const orca::LinkConfig link = loopback_link_config();
  const PairRun run = run_pair(daemon, controller, link, 2.4);
  const DaemonRecord& r = daemon.record();
  const orca::LinkCounters& c = daemon.counters();
  EXPECT_EQ(run.controller.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  // The stop is decided no later than the limit after the last state (plus one tick of granularity).
  ASSERT_NE(r.first_stop_us, 0);
  const std::int64_t limit_us = static_cast<std::int64_t>(link.timeout_periods) * link.period_us;
  const std::int64_t stop_after_us = r.first_stop_us - r.state_before_stop_us;
  EXPECT_GE(stop_after_us, limit_us);
  EXPECT_LE(stop_after_us, limit_us + link.period_us);
  EXPECT_EQ(c.timeouts, 1u);
  const auto fault = std::find_if(r.changes.begin(), r.changes.end(),
                                  [](const StateChange& ch) { return ch.state == LinkState::fault; });
  ASSERT_NE(fault, r.changes.end());
  EXPECT_EQ(fault->fault, LinkFault::comm_timeout);

  // The new session left the fault and commanding began again from the measured position.
  EXPECT_EQ(run.controller.sessions, 2u);
  EXPECT_EQ(c.hellos_accepted, 2u);
  ASSERT_EQ(r.commanding_starts.size(), 2u);
  EXPECT_NE(r.commanding_starts[0].session_id, r.commanding_starts[1].session_id);
  EXPECT_EQ(r.commanding_starts[1].commanded, r.commanding_starts[1].measured);
  EXPECT_EQ(state_before_bye(daemon), LinkState::commanding);
}

TEST(OrcaLoopback, DatagramsFromAnotherSourceAreIgnored) {
  LoopbackDaemon daemon;
  sim::SimulatedController controller(controller_config(daemon, 1.2));
  const orca::LinkConfig link = loopback_link_config(controller.local_address().port);

  // A stranger on the same host sends well-formed hellos of its own session from another port.
  std::thread stranger([&] {
    udp::UdpSocket socket(udp::Address{udp::kLoopback, 0});
    labcomm::Encoder encoder;
    const auto tx_session = encoder.add<orca::Session>();
    std::array<std::uint8_t, 512> buffer{};
    orca::Session hello;
    hello.kind = static_cast<std::int32_t>(orca::SessionKind::hello);
    hello.session_id = 0x5eed;
    hello.protocol_version = orca::kProtocolVersion;
    hello.period_us = orca::kDefaultPeriodUs;
    hello.n_joints = static_cast<std::int32_t>(orca::kJoints);
    for (int i = 0; i < 20; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
      const labcomm::EncodeResult e = encoder.write(tx_session, hello, buffer);
      (void)socket.send_to(std::span(buffer).first(e.size), daemon.address());
    }
  });
  const PairRun run = run_pair(daemon, controller, link, 1.2);
  stranger.join();
  SKIP_IF_HOST_STALLED(run);
  const orca::LinkCounters& c = daemon.counters();

  EXPECT_EQ(c.wrong_source, 20u);
  EXPECT_EQ(c.hellos_accepted, 1u);
  EXPECT_EQ(c.bad_faults, 0u);
  EXPECT_EQ(state_before_bye(daemon), LinkState::commanding);
  EXPECT_EQ(run.controller.sessions, 1u);
  EXPECT_LE(run.controller.missed, allowed_misses(run, run.controller.cycles));
}

TEST(OrcaLoopback, DuplicatesReorderingAndDamageAreDroppedAndCounted) {
  LoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.5);
  cc.faults.duplicate = 0.05;
  cc.faults.reorder = 0.03;
  cc.faults.corrupt = 0.02;
  cc.faults.truncate = 0.02;
  sim::SimulatedController controller(cc);
  const PairRun run = run_pair(daemon, controller, loopback_link_config(), 1.5);
  SKIP_IF_HOST_STALLED(run);
  const sim::ControllerStats& s = run.controller;
  const orca::LinkCounters& c = daemon.counters();

  EXPECT_GT(s.duplicated, 0u);
  EXPECT_GT(s.reordered, 0u);
  EXPECT_GT(s.truncated, 0u);
  // Each duplicate and each reordered state arrives after a newer or equal one: stale.
  EXPECT_GE(c.stale, s.duplicated + s.reordered - 2);
  // A truncated state never decodes; a flipped byte may still decode (a changed value) or be caught.
  EXPECT_GE(c.malformed, s.truncated);
  EXPECT_EQ(c.timeouts, 0u);
}

TEST(OrcaLoopback, EmergencyStopEndsCommandingAndTheRobotStandsStill) {
  LoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.4);
  cc.faults.estop_at_s = 1.0;
  sim::SimulatedController controller(cc);
  const PairRun run = run_pair(daemon, controller, loopback_link_config(), 1.4);
  SKIP_IF_HOST_STALLED(run);
  const orca::LinkCounters& c = daemon.counters();

  EXPECT_TRUE(orca::has_status(run.controller.status, orca::StatusBit::emergency_stop));
  EXPECT_FALSE(orca::has_status(run.controller.status, orca::StatusBit::motors_on));
  EXPECT_EQ(c.status_drops, 1u);
  EXPECT_EQ(state_before_bye(daemon), LinkState::monitoring);
  EXPECT_EQ(controller.servo().qd(), orca::JointVector{});
}

// 5 % random loss: each lost state is a missed period, but never 5 in a row, so no timeout. The quality
// window grades the link by its success rate (good needs 95 %): the link commands if the grade allowed
// it once, else it keeps monitoring; either way it never faults.
TEST(OrcaLoopback, RandomLossIsCountedWithoutATimeout) {
  LoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.5);
  cc.faults.loss = 0.05;
  sim::SimulatedController controller(cc);
  const PairRun run = run_pair(daemon, controller, loopback_link_config(), 1.5);
  const sim::ControllerStats& s = run.controller;
  const orca::LinkCounters& c = daemon.counters();
  const DaemonRecord& r = daemon.record();
  EXPECT_EQ(s.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  // Seeded: about 5 % of the states are lost.
  EXPECT_GE(s.states_lost, s.cycles / 50);
  EXPECT_LE(s.states_lost, s.cycles / 10);
  // Each lost state is a period without a command on the controller and a missed period on the daemon.
  EXPECT_GE(s.missed + 3, s.states_lost);
  EXPECT_GE(c.missed_periods, s.states_lost / 2);
  EXPECT_LE(c.missed_periods, s.states_lost + 2 + allowed_misses(run, s.cycles));
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_FALSE(reached(r, LinkState::fault));
  const LinkState before_bye = state_before_bye(daemon);
  EXPECT_TRUE(before_bye == LinkState::commanding || before_bye == LinkState::monitoring);
  if (reached(r, LinkState::commanding)) {
    ASSERT_EQ(r.commanding_starts.size(), 1u);
    EXPECT_EQ(r.commanding_starts[0].commanded, r.commanding_starts[0].measured);
  }
  EXPECT_EQ(c.stale + c.malformed + c.not_finite, 0u);
}

TEST(OrcaLoopback, MotorsOffEndsCommandingAndTheRobotHolds) {
  LoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.4);
  cc.faults.motors_off_at_s = 1.0;
  sim::SimulatedController controller(cc);
  const PairRun run = run_pair(daemon, controller, loopback_link_config(), 1.4);
  const orca::LinkCounters& c = daemon.counters();
  const DaemonRecord& r = daemon.record();
  EXPECT_EQ(run.controller.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_FALSE(orca::has_status(run.controller.status, orca::StatusBit::motors_on));
  EXPECT_FALSE(orca::has_status(run.controller.status, orca::StatusBit::emergency_stop));
  // Commanding ran before the motors went off and ended with them: the link keeps monitoring.
  ASSERT_TRUE(reached(r, LinkState::commanding));
  EXPECT_EQ(c.status_drops, 1u);
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_FALSE(reached(r, LinkState::fault));
  EXPECT_EQ(state_before_bye(daemon), LinkState::monitoring);
  EXPECT_EQ(r.commanding_starts.size(), 1u);
  EXPECT_EQ(controller.servo().qd(), orca::JointVector{});
}

TEST(OrcaLoopback, DelayAndJitterShowInTheRoundTrip) {
  LoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.2);
  cc.faults.delay_ms = 1.0;
  cc.faults.jitter_ms = 0.5;
  sim::SimulatedController controller(cc);
  const PairRun run = run_pair(daemon, controller, loopback_link_config(), 1.2);
  const sim::ControllerStats& s = run.controller;
  EXPECT_GT(s.delayed, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_GE(s.rtt_min_us, 1000);
  EXPECT_EQ(daemon.counters().timeouts, 0u);
  EXPECT_LE(s.missed, allowed_misses(run, s.cycles));
}

TEST(SimControllerCommand, RefusesBadOptions) {
  auto parse = [](std::vector<std::string> args) {
    CLI::App app;
    tools::add_sim_controller_command(app);
    args.insert(args.begin(), "sim-controller");
    std::reverse(args.begin(), args.end());
    app.parse(args);
  };
  EXPECT_THROW(parse({"--protocol", "rsi"}), tools::UsageError);
  EXPECT_THROW(parse({"--daemon", "127.0.0.1"}), tools::UsageError);
  EXPECT_THROW(parse({"--loss", "1.5", "--duration", "0.1"}), tools::UsageError);
  EXPECT_THROW(parse({"--burst", "1.0", "--duration", "0.1"}), tools::UsageError);
  EXPECT_THROW(parse({"--port", "70000"}), CLI::ValidationError);
  EXPECT_THROW(parse({"--help"}), CLI::CallForHelp);
}

TEST(SimControllerCommand, RunsForTheGivenDuration) {
  CLI::App app;
  tools::add_sim_controller_command(app);
  LoopbackDaemon daemon;  // only for a free port: nobody answers
  const std::string target = udp::to_string(daemon.address());
  std::vector<std::string> args{"sim-controller", "--daemon", target, "--duration", "0.3", "--quiet"};
  std::reverse(args.begin(), args.end());
  const std::int64_t t0 = monotonic_us();
  app.parse(args);
  const std::int64_t took = monotonic_us() - t0;
  EXPECT_GE(took, 290'000);
  EXPECT_LT(took, 1'000'000);
}

}  // namespace
}  // namespace cellguard::test
