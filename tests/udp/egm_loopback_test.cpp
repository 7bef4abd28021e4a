// The daemon side of the EGM link (EgmSession + EgmCodec over cellguard_udp) against the simulated
// controller in EGM mode over 127.0.0.1: bumpless session start, steady state, motors off, silence,
// restart, strangers. Scheduling is handled as in loopback_test.cpp: SCHED_FIFO where allowed, a 1 ms
// stall monitor, and a skip when the host stalled long enough to time the link out by itself.

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <iostream>
#include <thread>

#include "egm.pb.h"
#include "tests/support/allocation_counter.hpp"
#include "tests/udp/egm_loopback_daemon.hpp"
#include "tests/udp/host_timing.hpp"
#include "tools/cli/arguments.hpp"
#include "tools/cli/sim_controller_command.hpp"
#include "tools/sim_controller/egm_controller.hpp"

namespace cellguard::test {
namespace {

using orca::LinkFault;
using orca::LinkState;

constexpr double kPeriodS = 0.004;
// States answered with hold before commanding: the link grade needs a full window.
constexpr std::uint64_t kGradeWindow = orca::QualityWindow::kCycles;

struct EgmPairRun {
  sim::EgmControllerStats controller;
  orca::JointVector final_q{};
  bool realtime = false;
  std::int64_t host_stall_us = 0;
};

// The daemon is given a little longer than the controller, so every EgmRobot finds it listening, and stops
// when the controller is done.
EgmPairRun run_pair(EgmLoopbackDaemon& daemon, sim::EgmController& controller, const egm::EgmConfig& config,
                    double duration_s) {
  EgmPairRun run;
  std::atomic<bool> controller_realtime{false};
  StallMonitor monitor;
  std::thread daemon_thread([&] {
    run.realtime = try_realtime();
    daemon.run(config, duration_s + 0.1, sinusoid);
  });
  std::thread controller_thread([&] {
    controller_realtime = try_realtime();
    run.controller = controller.run();
    // EGM has no goodbye: the daemon would time the ended run out, so it stops with the controller.
    daemon.stop();
  });
  controller_thread.join();
  daemon_thread.join();
  const std::int64_t stall_us = monitor.stop();
  run.realtime = run.realtime && controller_realtime;
  // A stall may hit one thread only (one vCPU): the loops' own lateness counts too.
  run.host_stall_us = std::max({stall_us, run.controller.max_tick_late_us, daemon.record().max_loop_gap_us});
  report_unsteady_host(run);
  run.final_q = controller.servo().q();
  return run;
}

sim::ControllerConfig controller_config(const EgmLoopbackDaemon& daemon, double duration_s) {
  sim::ControllerConfig c;
  c.daemon = daemon.address();
  c.duration_s = duration_s;
  c.seed = 7;
  return c;
}

bool reached(const EgmDaemonRecord& r, LinkState state) {
  return std::any_of(r.changes.begin(), r.changes.end(),
                     [&](const StateChange& c) { return c.state == state; });
}

TEST(EgmLoopback, SessionStartsBumplesslyAndRunsAt250Hz) {
  EgmLoopbackDaemon daemon;
  sim::EgmController controller(controller_config(daemon, 1.5));
  const EgmPairRun run = run_pair(daemon, controller, loopback_egm_config(), 1.5);
  const sim::EgmControllerStats& s = run.controller;
  const egm::EgmCounters& c = daemon.counters();
  const EgmDaemonRecord& r = daemon.record();
  EXPECT_EQ(s.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_EQ(s.sessions, 1u);
  EXPECT_EQ(c.sessions, 1u);
  const std::uint64_t allowed = allowed_misses(run, s.cycles);
  // A late wake-up skips the periods it missed (counted as overruns) rather than sending a burst.
  EXPECT_NEAR(static_cast<double>(s.cycles), 1.5 / kPeriodS, 5.0 + static_cast<double>(allowed));
  EXPECT_EQ(s.seqno, s.cycles);  // seqno 0 first, one per cycle
  EXPECT_LE(s.overruns, allowed);
  EXPECT_LE(s.missed, allowed);
  EXPECT_LE(s.late, allowed);
  EXPECT_GE(s.commands_on_time + allowed, s.states_sent);
  EXPECT_EQ(c.accepted, s.states_sent);
  EXPECT_EQ(c.replies, c.accepted);
  EXPECT_LE(c.missed_periods, allowed);
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(c.stale + c.malformed + c.not_finite + c.wrong_source, 0u);
  EXPECT_EQ(s.malformed + s.stale + s.wrong_source, 0u);
  if (host_was_steady(run)) {
    EXPECT_LE(s.rtt_max_us, 4000);
  }

  // The first reply is the measured position: exactly in the daemon's units, to rounding on the wire.
  ASSERT_EQ(r.commanding_starts.size(), 1u);
  EXPECT_EQ(r.commanding_starts[0].commanded, r.commanding_starts[0].measured);
  EXPECT_LT(s.first_reply_step_deg, 1e-9);
  // Commanding starts once the link grade has a full window of fresh states, as on the ORCA link.
  EXPECT_GE(r.hold_replies, kGradeWindow - 1);
  EXPECT_LE(r.hold_replies, kGradeWindow + allowed);
  EXPECT_EQ(r.state_at_last_reply, LinkState::commanding);
  // The robot followed the sinusoid.
  EXPECT_GT(std::abs(run.final_q[0] - sim::ControllerConfig{}.q0[0]), 0.005);
}

TEST(EgmLoopback, LossBurstShorterThanTheLimitIsHeldAndCounted) {
  EgmLoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.2);
  cc.faults.burst_at_s = 0.8;
  cc.faults.burst_length = 3;  // 12 ms < 20 ms limit
  sim::EgmController controller(cc);
  const EgmPairRun run = run_pair(daemon, controller, loopback_egm_config(), 1.2);
  const egm::EgmCounters& c = daemon.counters();
  EXPECT_EQ(run.controller.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_EQ(run.controller.states_lost, 3u);
  EXPECT_EQ(c.accepted, run.controller.states_sent);
  EXPECT_GE(c.missed_periods, 2u);  // 3 EgmRobot missing = 2..3 own-deadline ticks
  EXPECT_LE(c.missed_periods, 4u + allowed_misses(run, run.controller.cycles));
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(c.sessions, 1u);
  EXPECT_EQ(daemon.record().state_at_last_reply, LinkState::commanding);
}

TEST(EgmLoopback, MotorsOffHoldsAtTheMeasuredPosition) {
  EgmLoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.3);
  cc.faults.motors_off_at_s = 0.8;
  sim::EgmController controller(cc);
  const EgmPairRun run = run_pair(daemon, controller, loopback_egm_config(), 1.3);
  const egm::EgmCounters& c = daemon.counters();
  const EgmDaemonRecord& r = daemon.record();
  EXPECT_EQ(run.controller.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_FALSE(run.controller.motors_on);
  EXPECT_GT(r.replies_while_motors_off, 50u);  // ~0.5 s of replies
  // The holds: the first window of the grade, then every reply while the motors are off.
  EXPECT_GE(r.hold_replies, r.replies_while_motors_off + kGradeWindow - 1);
  EXPECT_LE(r.hold_replies,
            r.replies_while_motors_off + kGradeWindow + allowed_misses(run, run.controller.cycles));
  EXPECT_EQ(r.hold_replies_measured, r.hold_replies);
  EXPECT_EQ(c.replies_hold, r.hold_replies);
  EXPECT_EQ(r.state_at_last_reply, LinkState::monitoring);
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(controller.servo().qd(), orca::JointVector{});
}

TEST(EgmLoopback, SilenceTimesOutWithinTheLimitAndTheFaultStaysLatched) {
  EgmLoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.5);
  cc.faults.silence_at_s = 0.7;
  cc.faults.silence_s = 0.3;
  sim::EgmController controller(cc);
  const egm::EgmConfig config = loopback_egm_config();
  const EgmPairRun run = run_pair(daemon, controller, config, 1.5);
  const egm::EgmCounters& c = daemon.counters();
  const EgmDaemonRecord& r = daemon.record();
  EXPECT_EQ(run.controller.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_NEAR(static_cast<double>(run.controller.states_lost), 0.3 / kPeriodS, 3.0);
  ASSERT_NE(r.first_stop_us, 0);
  const std::int64_t limit_us = static_cast<std::int64_t>(config.timeout_periods) * config.period_us;
  const std::int64_t stop_after_us = r.first_stop_us - r.state_before_stop_us;
  EXPECT_GE(stop_after_us, limit_us);
  EXPECT_LE(stop_after_us, limit_us + config.period_us);
  EXPECT_EQ(c.timeouts, 1u);
  const auto fault = std::find_if(r.changes.begin(), r.changes.end(),
                                  [](const StateChange& ch) { return ch.state == LinkState::fault; });
  ASSERT_NE(fault, r.changes.end());
  EXPECT_EQ(fault->fault, LinkFault::comm_timeout);

  // The controller did not restart (seqno goes on): the same session, whose fault stays latched until
  // the operator's re-arm (this minimal daemon has none), as on the ORCA link. Until then every reply
  // holds at the measured position.
  EXPECT_EQ(run.controller.sessions, 1u);
  EXPECT_EQ(c.sessions, 1u);
  EXPECT_EQ(r.commanding_starts.size(), 1u);
  EXPECT_EQ(r.state_at_last_reply, LinkState::fault);
  EXPECT_EQ(r.hold_replies_measured, r.hold_replies);
}

TEST(EgmLoopback, RestartWithSeqnoZeroStartsANewBumplessSession) {
  EgmLoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.4);
  cc.faults.restart_at_s = 0.8;
  sim::EgmController controller(cc);
  const EgmPairRun run = run_pair(daemon, controller, loopback_egm_config(), 1.4);
  const sim::EgmControllerStats& s = run.controller;
  const egm::EgmCounters& c = daemon.counters();
  const EgmDaemonRecord& r = daemon.record();
  EXPECT_EQ(s.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_EQ(s.sessions, 2u);
  EXPECT_NEAR(static_cast<double>(s.seqno), 0.6 / kPeriodS, 5.0 + allowed_misses(run, s.cycles));
  EXPECT_EQ(c.sessions, 2u);
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(c.stale, 0u);
  ASSERT_EQ(r.commanding_starts.size(), 2u);
  EXPECT_EQ(r.commanding_starts[0].commanded, r.commanding_starts[0].measured);
  EXPECT_EQ(r.commanding_starts[1].commanded, r.commanding_starts[1].measured);
  EXPECT_EQ(r.commanding_starts[1].session_id, 2);
  EXPECT_LT(s.first_reply_step_deg, 1e-9);
  EXPECT_EQ(r.state_at_last_reply, LinkState::commanding);
  EXPECT_FALSE(reached(r, LinkState::fault));
}

TEST(EgmLoopback, DatagramsFromAnotherSourceAreIgnored) {
  EgmLoopbackDaemon daemon;
  sim::EgmController controller(controller_config(daemon, 1.2));
  const egm::EgmConfig config = loopback_egm_config(controller.local_address().port);

  // A stranger on the same host sends well-formed EgmRobot with seqno 0 (a session start) from another port.
  std::thread stranger([&] {
    udp::UdpSocket socket(udp::Address{udp::kLoopback, 0});
    abb::egm::EgmRobot robot;
    robot.mutable_header()->set_seqno(0);
    for (int i = 0; i < 6; ++i) robot.mutable_feedback()->mutable_joints()->add_joints(10.0);
    robot.mutable_motorstate()->set_state(abb::egm::EgmMotorState::MOTORS_ON);
    robot.mutable_mcistate()->set_state(abb::egm::EgmMCIState::MCI_RUNNING);
    robot.mutable_rapidexecstate()->set_state(abb::egm::EgmRapidCtrlExecState::RAPID_RUNNING);
    std::array<std::uint8_t, 512> buffer{};
    const auto size = robot.ByteSizeLong();
    robot.SerializeToArray(buffer.data(), static_cast<int>(buffer.size()));
    for (int i = 0; i < 20; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
      (void)socket.send_to(std::span(buffer).first(size), daemon.address());
    }
  });
  const EgmPairRun run = run_pair(daemon, controller, config, 1.2);
  stranger.join();
  SKIP_IF_HOST_STALLED(run);
  const egm::EgmCounters& c = daemon.counters();

  EXPECT_EQ(c.wrong_source, 20u);
  EXPECT_EQ(c.sessions, 1u);
  EXPECT_EQ(c.bad_faults, 0u);
  EXPECT_EQ(c.accepted, run.controller.states_sent);
  EXPECT_EQ(daemon.record().state_at_last_reply, LinkState::commanding);
  EXPECT_LE(run.controller.missed, allowed_misses(run, run.controller.cycles));
}

// 1 ms delay plus up to 0.5 ms jitter: less than a period, so the EgmRobot keep their order, each is
// accepted and answered before the next tick, and the delay shows in the round trip.
TEST(EgmLoopback, DelayAndJitterAreAnsweredAndShowInTheRoundTrip) {
  EgmLoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.2);
  cc.faults.delay_ms = 1.0;
  cc.faults.jitter_ms = 0.5;
  sim::EgmController controller(cc);
  const EgmPairRun run = run_pair(daemon, controller, loopback_egm_config(), 1.2);
  const sim::EgmControllerStats& s = run.controller;
  const egm::EgmCounters& c = daemon.counters();
  EXPECT_EQ(s.delayed, s.states_sent);
  EXPECT_EQ(s.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_EQ(s.states_lost, 0u);
  // The last one or two may still be in the delay line or on the way when the run ends.
  EXPECT_LE(c.accepted, s.states_sent);
  EXPECT_GE(c.accepted + 2, s.states_sent);
  EXPECT_EQ(c.replies, c.accepted);
  EXPECT_GE(s.commands + 2, s.states_sent);
  EXPECT_EQ(c.stale, 0u);
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(c.sessions, 1u);
  // The controller takes the first reply after an EgmRobot as its answer: after a stall that may be the
  // late reply to the one before, so the minimum is checked on a steady host only.
  if (host_was_steady(run)) {
    EXPECT_GE(s.rtt_min_us, 1000);
  }
  EXPECT_GE(s.rtt_mean_us, 1000.0);
  EXPECT_LE(s.missed, allowed_misses(run, s.cycles));
  EXPECT_FALSE(reached(daemon.record(), LinkState::fault));
}

// A reordered EgmRobot goes out after the next one: the session has seen a newer seqno, so it drops the
// late one as stale (no reply) and the controller counts that period as missed.
TEST(EgmLoopback, ReorderedRobotsAreDroppedAsStaleAndCounted) {
  EgmLoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 1.5);
  cc.faults.reorder = 0.05;
  sim::EgmController controller(cc);
  const EgmPairRun run = run_pair(daemon, controller, loopback_egm_config(), 1.5);
  const sim::EgmControllerStats& s = run.controller;
  const egm::EgmCounters& c = daemon.counters();
  EXPECT_EQ(s.delayed, s.reordered);
  EXPECT_EQ(s.speed_violations, 0u);
  // The checks above hold whatever the host does; those below depend on the link's timing, which a host
  // stall long enough to time the link out changes by itself.
  SKIP_IF_HOST_STALLED(run);

  EXPECT_GT(s.reordered, 5u);
  // Two reordered in a row: the first still arrives before any newer one, so it is not stale. A held-back
  // EgmRobot leaves 1.25 periods late: a tick more than 1 ms late lets it out before the next one.
  EXPECT_LE(c.stale, s.reordered);
  EXPECT_GE(c.stale + 3 + allowed_misses(run, s.cycles), s.reordered);
  EXPECT_LE(c.accepted + c.stale, s.states_sent);
  EXPECT_GE(c.accepted + c.stale + 2, s.states_sent);
  EXPECT_GE(s.missed + 3, c.stale);
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(c.sessions, 1u);
  EXPECT_EQ(c.bad_faults, 0u);
  EXPECT_FALSE(reached(daemon.record(), LinkState::fault));
}

// The controller and the daemon side exchange EgmRobot and EgmSensor without touching the heap: the
// controller's messages are built once, the daemon's live in the codec's arena.
TEST(EgmLoopback, NeitherSideAllocatesPerCycle) {
  EgmLoopbackDaemon daemon;
  sim::ControllerConfig cc = controller_config(daemon, 0.5);
  cc.faults.restart_at_s = 0.25;
  sim::EgmController controller(cc);
  std::thread daemon_thread([&] { daemon.run(loopback_egm_config(), 2.0, sinusoid); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the daemon's set-up is done
  const cellguard::testing::AllocationCounter allocations;
  const sim::EgmControllerStats s = controller.run();
  const long during_run = allocations.count();
  daemon.stop();
  daemon_thread.join();
  EXPECT_GT(s.commands, 50u);
  EXPECT_EQ(s.sessions, 2u);
  EXPECT_EQ(during_run, 0);
}

TEST(SimControllerCommand, EgmRunsForTheGivenDurationAndRefusesBadDelays) {
  auto parse = [](std::vector<std::string> args) {
    CLI::App app;
    tools::add_sim_controller_command(app);
    args.insert(args.begin(), "sim-controller");
    std::reverse(args.begin(), args.end());
    app.parse(args);
  };
  EXPECT_THROW(parse({"--protocol", "egm", "--delay-ms", "-1", "--duration", "0.1"}), tools::UsageError);
  EXPECT_THROW(parse({"--protocol", "egm", "--jitter-ms", "2000", "--duration", "0.1"}), tools::UsageError);
  EXPECT_THROW(parse({"--protocol", "egm", "--reorder", "1.5", "--duration", "0.1"}), tools::UsageError);

  EgmLoopbackDaemon daemon;  // only for a free port: nobody answers
  const std::int64_t t0 = monotonic_us();
  parse({"--protocol", "egm", "--daemon", udp::to_string(daemon.address()), "--duration", "0.3", "--quiet"});
  const std::int64_t took = monotonic_us() - t0;
  EXPECT_GE(took, 290'000);
  EXPECT_LT(took, 1'000'000);
}

}  // namespace
}  // namespace cellguard::test
