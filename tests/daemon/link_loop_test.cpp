// The link thread's loop (runtime::LinkLoop) on a loopback socket against a scripted controller on another
// socket, with a stand-in for the control thread that answers, stalls or says hold: late and held answers,
// hijack attempts from a second port (the socket connected to the session's peer filters them), the
// socket freed for a new controller when a session ends, backlog and junk floods, the comm timeout's
// timing, the hold before the bye, the real wait instead of polling, and `cellguard reset`.
//
// Most tests drive LinkLoop::pass() from the test thread with the real clock, so that what they check
// follows from the order of datagrams, not from how the host schedules threads.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/rt/monotonic_clock.hpp"
#include "daemon/runtime/link_loop.hpp"
#include "drivers/labcomm/labcomm.hpp"
#include "drivers/orca/sequence.hpp"
#include "tests/daemon/link_rig.hpp"
#include "tests/orca/link_harness.hpp"

namespace cellguard::runtime {
namespace {

using namespace test;  // NOLINT: the rig of tests/daemon/link_rig.hpp

using orca::LinkFault;
using orca::LinkState;

// SCHED_FIFO at `priority` for the calling thread, as the daemon's threads run; false where refused.
bool set_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}
void set_other() {
  sched_param p{};
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
}

// The controller side, scripted: hello, states (an ideal servo: the measured position is the last
// commanded one), and everything the daemon sends back.
class ScriptedController {
 public:
  ScriptedController()
      : tx_state_(encoder_.add<orca::RobotState>()),
        tx_session_(encoder_.add<orca::Session>()),
        rx_command_(decoder_.add<orca::JointCommand>()),
        rx_session_(decoder_.add<orca::Session>()) {}

  udp::Address address() const { return socket_.local_address(); }

  void send_definitions(udp::Address to) {
    send(encoder_.write_version(buffer_), to);
    for (std::size_t i = 0; i < encoder_.sample_count(); ++i) send(encoder_.write_sample_def(i, buffer_), to);
  }
  void hello(udp::Address to, std::int32_t session_id, std::int32_t period_us = orca::kDefaultPeriodUs) {
    session_id_ = session_id;
    send_definitions(to);
    orca::Session s = orca::test::make_hello(session_id);
    s.period_us = period_us;
    send(encoder_.write(tx_session_, s, buffer_), to);
  }
  void bye(udp::Address to, std::int32_t session_id) {
    orca::Session s = orca::test::make_hello(session_id);
    s.kind = static_cast<std::int32_t>(orca::SessionKind::bye);
    send(encoder_.write(tx_session_, s, buffer_), to);
  }
  // The next state of the session (seq counts up), or one with the given seq.
  void state(udp::Address to) { state_with_seq(to, seq_++); }
  void state_with_seq(udp::Address to, std::int32_t seq) {
    orca::RobotState s;
    s.session_id = session_id_;
    s.seq = seq;
    s.t_ctrl_us = now_ns() / 1000;
    s.ack_cmd_seq = commands.empty() ? 0 : commands.back().command.seq;
    s.status = kReady;
    s.q = q;
    send(encoder_.write(tx_state_, s, buffer_), to);
  }

  // Reads what arrived until `deadline_ns` (0: only what is queued now).
  void read_until(std::int64_t deadline_ns = 0) {
    read_datagrams(socket_, rx_, deadline_ns, [this](std::span<const std::uint8_t> bytes) { handle(bytes); });
  }
  // Waits up to `limit_ns` for the answer to the latest state.
  bool await_command(std::int64_t limit_ns = 3'000'000) {
    const std::size_t before = commands.size();
    const std::int64_t end = now_ns() + limit_ns;
    while (commands.size() == before && now_ns() < end) {
      if (socket_.wait_readable_until(end)) read_until();
    }
    return commands.size() > before;
  }

  std::int32_t session_id() const { return session_id_; }
  std::int32_t next_seq() const { return seq_; }

  std::vector<ReceivedCommand> commands;
  std::vector<orca::Session> sessions;
  orca::JointVector q{0.0, -0.3, 0.4, 0.0, 0.5, 0.0};

 private:
  void send(labcomm::EncodeResult r, udp::Address to) {
    ASSERT_TRUE(r.ok());
    (void)socket_.send_to(std::span(buffer_).first(r.size), to);
  }
  void handle(std::span<const std::uint8_t> bytes) {
    labcomm::Received rx;
    if (decoder_.read_datagram(bytes, rx) != labcomm::Error::ok || rx.kind != labcomm::PacketKind::sample) {
      return;
    }
    orca::JointCommand c;
    orca::Session s;
    if (rx.is(rx_command_) && decoder_.decode(rx, rx_command_, c) == labcomm::Error::ok) {
      commands.push_back({c, now_ns()});
      if (c.mode == static_cast<std::int32_t>(orca::CommandMode::position_velocity)) q = c.q_ref;
    } else if (rx.is(rx_session_) && decoder_.decode(rx, rx_session_, s) == labcomm::Error::ok) {
      sessions.push_back(s);
    }
  }

  udp::UdpSocket socket_{udp::Address{udp::kLoopback, 0}};
  labcomm::Encoder encoder_;
  labcomm::OutgoingSample<orca::RobotState> tx_state_;
  labcomm::OutgoingSample<orca::Session> tx_session_;
  labcomm::Decoder decoder_;
  labcomm::IncomingSample<orca::JointCommand> rx_command_;
  labcomm::IncomingSample<orca::Session> rx_session_;
  std::array<std::uint8_t, 2048> buffer_{};
  std::array<std::uint8_t, 2048> rx_{};
  std::int32_t session_id_ = 0;
  std::int32_t seq_ = 1;
};

// Independent witnesses of host stalls, above every thread of the test: one per CPU, each sleeping in
// 1 ms steps and noting every wake-up more than 0.3 ms late as a stalled interval. A timing figure of the
// code under test is excused only by a stall that overlaps the very window it failed in.
class StallWitnesses {
 public:
  StallWitnesses() {
    const unsigned cpus = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
    for (unsigned cpu = 0; cpu < cpus; ++cpu) {
      stalls_.emplace_back();
      stalls_.back().reserve(4096);
    }
    for (unsigned cpu = 0; cpu < cpus; ++cpu) threads_.emplace_back([this, cpu] { watch(cpu); });
  }
  ~StallWitnesses() { stop(); }
  StallWitnesses(const StallWitnesses&) = delete;
  StallWitnesses& operator=(const StallWitnesses&) = delete;

  void stop() {
    done_ = true;
    for (std::thread& t : threads_) {
      if (t.joinable()) t.join();
    }
  }
  // After stop(): did any witness stall within [from_ns, to_ns]?
  bool stalled_within(std::int64_t from_ns, std::int64_t to_ns) const {
    for (const auto& list : stalls_) {
      for (const auto& [begin, end] : list) {
        if (begin < to_ns && end > from_ns) return true;
      }
    }
    return false;
  }

 private:
  void watch(unsigned cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    (void)pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    sched_param p{};
    p.sched_priority = 40;
    (void)pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    std::vector<std::pair<std::int64_t, std::int64_t>>& list = stalls_[cpu];
    std::int64_t next = now_ns();
    while (!done_.load(std::memory_order_relaxed)) {
      next += 1'000'000;
      sleep_until(next);
      const std::int64_t woke = now_ns();
      if (woke - next > 300'000 && list.size() < list.capacity()) list.emplace_back(next - 1'000'000, woke);
      if (woke - next > 1'000'000) next = woke;
    }
  }

  std::atomic<bool> done_{false};
  std::vector<std::vector<std::pair<std::int64_t, std::int64_t>>> stalls_;
  std::vector<std::thread> threads_;
};

// A hello from `controller` (a port the link has not seen) is accepted and answered, and from then on the
// socket is connected to that port.
void expect_new_port_starts_a_session(LinkRig& rig, ScriptedController& controller, std::int32_t session) {
  controller.hello(rig.address(), session);
  rig.pass_when_readable(now_ns() + 10'000'000);
  controller.read_until(now_ns() + 2'000'000);
  ASSERT_FALSE(controller.sessions.empty()) << "the hello of a new port went unanswered";
  EXPECT_EQ(controller.sessions.back().kind, static_cast<std::int32_t>(orca::SessionKind::accept));
  EXPECT_EQ(rig.loop.link().session_id(), session);
  EXPECT_EQ(rig.loop.link().peer().port, controller.address().port);
  EXPECT_TRUE(rig.socket.connected());
  EXPECT_EQ(rig.socket.peer(), controller.address());
}

// --- item 1: late and held answers ------------------------------------------------------------------

TEST(LinkLoop, LateAnswersBrakeFromTheLastReferenceAndThenStopWithANamedFault) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  for (int i = 0; i < 20; ++i) rig.cycle(controller);
  ASSERT_TRUE(commanding_mode(controller.commands.back().command));
  ASSERT_DOUBLE_EQ(controller.commands.back().command.qd_ref[0], kCommandedSpeed);

  rig.mode = ControlMode::stall;
  const std::size_t stalled_at = controller.commands.size();
  const std::uint64_t late_before = rig.loop.late_answers();
  for (int i = 0; i < 30; ++i) rig.cycle(controller);
  const std::vector<ReceivedCommand>& commands = controller.commands;

  // Every state still got its answer, a braking one; the stop is named.
  ASSERT_EQ(commands.size(), stalled_at + 30);
  EXPECT_EQ(rig.loop.late_answers() - late_before, 30u);
  EXPECT_EQ(rig.loop.link().state(), LinkState::fault);
  EXPECT_EQ(rig.loop.link().fault(), LinkFault::answers_late);
  EXPECT_EQ(rig.link_status().fault, LinkFault::answers_late);
  expect_smooth(commands, stalled_at - 1);
  std::size_t to_rest = 0;
  for (std::size_t k = stalled_at; k < commands.size(); ++k) {
    EXPECT_TRUE(commanding_mode(commands[k].command)) << "braking is position+velocity, not a jump to hold";
    EXPECT_LT(commands[k].command.qd_ref[0], kCommandedSpeed) << "a late answer repeated the moving target";
    if (to_rest == 0 && commands[k].command.qd_ref[0] == 0.0) to_rest = k - stalled_at + 1;
  }
  const orca::JointCommand& last = commands.back().command;
  EXPECT_EQ(last.qd_ref[0], 0.0);
  EXPECT_EQ(commands[commands.size() - 2].command.q_ref, last.q_ref) << "at rest the reference stands still";
  // The state handed to the control thread names the link's own reference, for it to continue from.
  RobotSample handed{};
  {
    handoff::Sample<RobotSample> sample;
    ASSERT_TRUE(rig.robot.try_read(sample));
    handed = sample.value;
  }
  EXPECT_TRUE(handed.sent_substituted);
  EXPECT_EQ(handed.sent_q_ref, commands[commands.size() - 2].command.q_ref);
  // 0.3 rad/s at 10 rad/s^2: 0.03 s, 8 periods (a 9th if rounding leaves a last sliver).
  EXPECT_GE(to_rest, 8u);
  EXPECT_LE(to_rest, 9u);
  std::cout << "stall: " << commands.size() - stalled_at << " answers after it, all braking; fault after "
            << 3 << " late answers; qd 0.3 -> 0 rad/s in " << to_rest << " commands, max qd after the stall "
            << commands[stalled_at].command.qd_ref[0] << " rad/s\n";

  // The control thread answers again: the fault holds until it is acknowledged.
  rig.mode = ControlMode::answer;
  for (int i = 0; i < 5; ++i) rig.cycle(controller);
  EXPECT_EQ(rig.loop.link().state(), LinkState::fault);
  EXPECT_EQ(controller.commands.back().command.qd_ref[0], 0.0);
}

TEST(LinkLoop, AHoldAnswerBrakesWithoutAFault) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  for (int i = 0; i < 10; ++i) rig.cycle(controller);
  rig.mode = ControlMode::hold;
  const std::size_t held_at = controller.commands.size();
  const std::uint64_t late_before = rig.loop.late_answers();
  for (int i = 0; i < 15; ++i) rig.cycle(controller);
  ASSERT_EQ(controller.commands.size(), held_at + 15);
  expect_smooth(controller.commands, held_at - 1);
  EXPECT_EQ(controller.commands.back().command.qd_ref[0], 0.0) << "hold was ignored: still moving";
  EXPECT_EQ(rig.loop.link().state(), LinkState::commanding);
  // Every state answered with hold (a host that delays the control stand-in makes one late: it brakes too).
  EXPECT_EQ(rig.link_status().held_answers + (rig.loop.late_answers() - late_before), 15u);
  EXPECT_GE(rig.link_status().held_answers, 13u);
}

// The daemon's share of each round trip, by stage: the stages of every state answered in time (held ones
// too) add up to its total, the control thread's step is where the stand-in spends its time, and states
// whose answer came late are not counted.
TEST(LinkLoop, TheStatePathIsTimedByStage) {
  LinkRig rig;
  ScriptedController controller;
  constexpr std::int64_t kStepNs = 400'000;
  rig.step_ns = kStepNs;
  rig.start_commanding(controller);
  const std::uint64_t before = rig.link_status().path.total.count();
  const std::uint64_t late_before = rig.loop.late_answers();
  for (int i = 0; i < 20; ++i) rig.cycle(controller);
  rig.mode = ControlMode::hold;
  for (int i = 0; i < 5; ++i) rig.cycle(controller);

  const StatePathTiming& path = rig.loop.path_timing();
  const std::uint64_t late = rig.loop.late_answers() - late_before;
  EXPECT_EQ(path.total.count() - before, 25u - std::min<std::uint64_t>(late, 25u)) << late << " late answers";
  for (const rt::LatencyHistogram* stage :
       {&path.receive, &path.to_control, &path.step, &path.to_link, &path.send}) {
    EXPECT_EQ(stage->count(), path.total.count());
  }
  // Each state's stages partition its total, so their sums (and means) agree to the nanosecond.
  const double stages = path.receive.mean_ns() + path.to_control.mean_ns() + path.step.mean_ns() +
                        path.to_link.mean_ns() + path.send.mean_ns();
  EXPECT_NEAR(stages, path.total.mean_ns(), 1e-3 * static_cast<double>(path.total.count()));
  EXPECT_GE(path.step.percentile_ns(0.5), kStepNs);
  EXPECT_LT(path.receive.percentile_ns(0.5), kStepNs);
  EXPECT_LT(path.send.percentile_ns(0.5), kStepNs);
  EXPECT_EQ(rig.link_status().path.total.count(), path.total.count()) << "published with the status";
}

// --- item 6: hijack ---------------------------------------------------------------------------------

TEST(LinkLoop, AStrangerOnAnotherPortNeitherRedirectsNorEndsTheSession) {
  LinkRig rig;
  ScriptedController controller;
  ScriptedController stranger;  // same address (127.0.0.1), another port: peer_port is 0 ("any")
  rig.start_commanding(controller);
  const std::int32_t session = controller.session_id();
  const std::uint64_t wrong_source_before = rig.loop.link().counters().wrong_source;
  const std::size_t commands_before = controller.commands.size();
  EXPECT_TRUE(rig.socket.connected());
  EXPECT_EQ(rig.socket.peer(), controller.address());
  // The attack of the review: a hello of the running session, one state far ahead, then a bye; also a
  // hello of its own session and one that must be rejected.
  stranger.hello(rig.address(), session);
  stranger.state_with_seq(rig.address(), controller.next_seq() + 1'000'000);
  stranger.hello(rig.address(), 0x0bad);
  stranger.hello(rig.address(), 0x0bad, orca::kDefaultPeriodUs * 2);
  stranger.bye(rig.address(), session);
  // The kernel drops them: nothing is queued for the link (the controller waits for its next cycle).
  EXPECT_FALSE(rig.socket.wait_readable_until(now_ns() + 2'000'000)) << "a stranger's datagram was queued";
  const int cycles = 250;
  for (int i = 0; i < cycles; ++i) rig.cycle(controller);
  stranger.read_until(now_ns() + 2'000'000);

  const std::size_t answered = controller.commands.size() - commands_before;
  std::cout << "hijack attempt: " << answered << " commands for " << cycles << " states, the stranger got "
            << stranger.commands.size() + stranger.sessions.size() << " datagrams\n";
  EXPECT_EQ(answered, static_cast<std::size_t>(cycles)) << "commands lost after the hijack attempt";
  EXPECT_TRUE(stranger.commands.empty());
  EXPECT_TRUE(stranger.sessions.empty()) << "the stranger's hello was answered";
  EXPECT_EQ(rig.loop.link().state(), LinkState::commanding);
  EXPECT_EQ(rig.loop.link().session_id(), session);
  EXPECT_EQ(rig.loop.link().counters().wrong_source - wrong_source_before, 0u)
      << "a stranger's datagram reached the link";
  EXPECT_EQ(rig.loop.link().counters().bad_faults, 0u);
  EXPECT_TRUE(std::all_of(controller.commands.end() - cycles, controller.commands.end(),
                          [](const ReceivedCommand& c) { return commanding_mode(c.command); }));
}

TEST(LinkLoop, ASequenceNumberFarAheadIsDroppedAndTheSessionGoesOn) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  const std::size_t before = controller.commands.size();
  // From the peer itself (a broken or spoofing sender): far ahead of what its clock can have counted.
  controller.state_with_seq(rig.address(), controller.next_seq() + 100'000);
  rig.pass_when_readable(now_ns() + 10'000'000);
  for (int i = 0; i < 50; ++i) rig.cycle(controller);
  EXPECT_EQ(rig.loop.link().counters().seq_jumps, 1u);
  EXPECT_EQ(controller.commands.size() - before, 50u) << "the later states were taken as stale";
  EXPECT_EQ(rig.loop.link().state(), LinkState::commanding);
}

TEST(LinkLoop, AfterTheSessionTimedOutANewPortMayStartOne) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  rig.idle_until(now_ns() + 30'000'000);  // silence: comm timeout
  ASSERT_EQ(rig.loop.link().fault(), LinkFault::comm_timeout);
  EXPECT_FALSE(rig.socket.connected()) << "the timed-out session still filters the socket";
  ScriptedController restarted;  // the controller restarted on a new ephemeral port
  expect_new_port_starts_a_session(rig, restarted, 0x7777);
}

// The other ways a session ends: the controller's bye, and a hello of its own that must be rejected.
class LinkLoopSessionEnd : public ::testing::TestWithParam<bool> {};

TEST_P(LinkLoopSessionEnd, FreesTheSocketForAHelloFromAnotherPort) {
  const bool by_bye = GetParam();
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  for (int i = 0; i < 5; ++i) rig.cycle(controller);
  if (by_bye) {
    controller.bye(rig.address(), controller.session_id());
  } else {
    controller.hello(rig.address(), 0x0bad, orca::kDefaultPeriodUs * 2);
  }
  rig.pass_when_readable(now_ns() + 10'000'000);
  controller.read_until(now_ns() + 2'000'000);
  ASSERT_EQ(rig.loop.link().session_id(), 0);
  if (!by_bye) {
    ASSERT_FALSE(controller.sessions.empty()) << "the reject went nowhere";
    EXPECT_EQ(controller.sessions.back().kind, static_cast<std::int32_t>(orca::SessionKind::reject));
  }
  EXPECT_FALSE(rig.socket.connected());
  ScriptedController next;
  expect_new_port_starts_a_session(rig, next, 0x4444);
  // Now the old port is the stranger, and the kernel drops what it sends.
  controller.state(rig.address());
  EXPECT_FALSE(rig.socket.wait_readable_until(now_ns() + 2'000'000));
}

INSTANTIATE_TEST_SUITE_P(ByeOrRejectedHello, LinkLoopSessionEnd, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? std::string("Bye") : std::string("RejectedHello");
                         });

// A controller that dies leaves its port closed: the link's answer to its last state comes back as an
// ICMP port unreachable, which Linux reports on the connected socket. The loop reads past it, times out,
// and the next controller's hello and accept go through.
TEST(LinkLoop, AClosedControllerPortLeavesTheLoopServingTheNextController) {
  LinkRig rig;
  std::optional<ScriptedController> controller(std::in_place);
  rig.start_commanding(*controller);
  controller->state(rig.address());
  controller.reset();  // gone before the answer arrives
  rig.pass_when_readable(now_ns() + 10'000'000);
  ASSERT_TRUE(rig.socket.wait_readable_until(now_ns() + 100'000'000)) << "no ICMP error reported";
  rig.idle_until(now_ns() + 30'000'000);
  ASSERT_EQ(rig.loop.link().fault(), LinkFault::comm_timeout);
  // Read once and gone: a pending error would wake the loop's every wait at once.
  EXPECT_FALSE(rig.socket.wait_readable_until(now_ns() + 1'000'000));
  EXPECT_FALSE(rig.socket.connected());
  ScriptedController next;
  expect_new_port_starts_a_session(rig, next, 0x5555);
  for (int i = 0; i < 5; ++i) rig.cycle(next);
  EXPECT_EQ(next.commands.size(), 5u);
  EXPECT_EQ(rig.loop.send_failures(), 0u);
  EXPECT_EQ(rig.loop.peer_filter_failures(), 0u);
}

// --- item 7: backlog --------------------------------------------------------------------------------

TEST(LinkLoop, ABacklogIsDrainedToTheNewestStateAndAnsweredOnce) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  const std::size_t before = controller.commands.size();
  // The link thread stalls for 10 periods while the states queue up.
  std::int32_t newest = 0;
  for (int i = 0; i < 10; ++i) {
    newest = controller.next_seq();
    controller.state(rig.address());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  (void)rig.loop.pass(now_ns());
  controller.read_until(now_ns() + 3'000'000);
  ASSERT_EQ(controller.commands.size() - before, 1u) << "each stale queued state was answered in turn";
  EXPECT_EQ(controller.commands.back().command.echo_state_seq, newest);
  // A small kernel buffer bounds what a longer stall leaves queued (Linux doubles the request).
  EXPECT_LE(rig.socket.receive_buffer(), 2 * LinkLoop::kReceiveBufferBytes);
}

TEST(LinkLoop, AJunkFloodFromAnotherPortLeavesEveryStateAnsweredInTime) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  // As in the daemon: the link thread runs on its own above the control thread; the flood is an ordinary
  // process's (on the cell network it would come from another machine).
  std::atomic<bool> stop{false};
  std::thread link([&] {
    set_fifo(30);
    rig.loop.run(stop);
  });
  rig.set_control_priority(25);
  std::atomic<bool> flooding{true};
  std::atomic<std::uint64_t> junk{0};
  std::thread flood([&] {
    udp::UdpSocket socket(udp::Address{udp::kLoopback, 0});
    const std::array<std::uint8_t, 64> bytes{0xde, 0xad, 0xbe, 0xef};
    while (flooding.load(std::memory_order_relaxed)) {
      if (socket.send_to(bytes, rig.address()).status == udp::SendStatus::sent) ++junk;
    }
  });
  const bool realtime = set_fifo(35);
  const std::uint64_t wrong_source_before = rig.loop.link().counters().wrong_source;
  StallWitnesses witnesses;
  const std::size_t before = controller.commands.size();
  const std::int64_t start = now_ns() + kPeriodNs;
  const int cycles = 250;
  int on_time = 0;
  std::vector<std::int64_t> late_windows;  // when a state was sent that had no answer before the next
  late_windows.reserve(cycles);
  for (int i = 0; i < cycles; ++i) {
    const std::int64_t t = start + i * kPeriodNs;
    sleep_until(t);
    const std::int64_t sent = now_ns();
    controller.state(rig.address());
    const std::int32_t seq = controller.next_seq() - 1;
    controller.read_until(t + kPeriodNs - 100'000);
    if (!controller.commands.empty() && controller.commands.back().command.echo_state_seq == seq) {
      ++on_time;
    } else {
      late_windows.push_back(sent);
    }
  }
  set_other();
  witnesses.stop();
  flooding = false;
  flood.join();
  stop = true;
  link.join();
  const auto unexplained = std::count_if(late_windows.begin(), late_windows.end(), [&](std::int64_t sent) {
    return !witnesses.stalled_within(sent - 100'000, sent + kPeriodNs);
  });
  const double seconds = static_cast<double>(now_ns() - start) * 1e-9;
  const std::size_t answered = controller.commands.size() - before;
  std::cout << "junk flood: " << static_cast<double>(junk.load()) / seconds
            << " datagrams/s from another port; on_time " << on_time << " of " << cycles
            << " states answered before the next one, " << answered << " answers; "
            << late_windows.size() - static_cast<std::size_t>(unexplained) << " late in a host stall, "
            << unexplained << " late without one (" << (realtime ? "SCHED_FIFO" : "no real-time priority")
            << "); the link saw " << rig.loop.link().counters().wrong_source - wrong_source_before
            << " of the junk\n";
  // Many times what the receive buffer holds in every period, whatever the rate a loaded host allows the
  // flooder.
  EXPECT_GT(junk.load(), 250u * 100u) << "not much of a flood";
  // The socket is connected to the controller: the kernel drops the junk before it takes room in the
  // receive buffer, so every state is answered in its period unless the host stalled in it.
  EXPECT_EQ(unexplained, 0);
  EXPECT_EQ(rig.loop.link().counters().wrong_source, wrong_source_before) << "junk reached the link";
  EXPECT_GE(on_time, cycles / 2) << "the host stalled through most of the run";
  EXPECT_EQ(rig.loop.link().counters().bad_faults, 0u);
  EXPECT_EQ(rig.loop.link().fault(), LinkFault::none);
}

// --- item 8: timing -----------------------------------------------------------------------------------

TEST(LinkLoop, TheCommTimeoutIsDecidedAtTheConfiguredTwentyMilliseconds) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  handoff::Sample<RobotSample> last;
  ASSERT_TRUE(rig.robot.try_read(last));
  // The link's wake-ups after the last state: the fifth is the timeout, at exactly 20 ms.
  std::vector<std::int64_t> wakes;
  std::int64_t t = now_ns();
  while (rig.loop.link().state() != LinkState::fault && wakes.size() < 10) {
    t = rig.loop.next_deadline_ns(t);
    wakes.push_back(t - last.value.received_ns);
    (void)rig.loop.pass(t);
  }
  ASSERT_EQ(rig.loop.link().fault(), LinkFault::comm_timeout);
  const double decided_ms = static_cast<double>(wakes.back()) * 1e-6;
  std::cout << "comm timeout decided " << decided_ms << " ms after the last state, " << wakes.size()
            << " ticks\n";
  EXPECT_EQ(wakes.size(), 5u);
  EXPECT_NEAR(decided_ms, 20.0, 0.001);  // the link's clock counts whole microseconds
}

TEST(LinkLoop, ShutdownAnswersTheNextStateWithAHoldBeforeTheBye) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  for (int i = 0; i < 5; ++i) rig.cycle(controller);
  std::atomic<bool> stop{true};  // run() only shuts down
  // The next state is on its way when the shutdown starts (already in the socket: a state sent after a
  // sleep could come later than the one period the shutdown waits, on a loaded host).
  controller.state(rig.address());
  std::thread link([&] { rig.loop.run(stop); });
  link.join();
  controller.read_until(now_ns() + 5'000'000);
  ASSERT_FALSE(controller.sessions.empty());
  EXPECT_EQ(controller.sessions.back().kind, static_cast<std::int32_t>(orca::SessionKind::bye));
  ASSERT_FALSE(controller.commands.empty());
  EXPECT_EQ(controller.commands.back().command.mode, static_cast<std::int32_t>(orca::CommandMode::hold));
  EXPECT_EQ(controller.commands.back().command.echo_state_seq, controller.next_seq() - 1);
}

TEST(LinkLoop, TheLinkThreadSleepsInsteadOfPolling) {
  LinkRig rig;
  std::atomic<bool> stop{false};
  std::thread link([&] { rig.loop.run(stop); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::uint64_t idle_passes = rig.loop.passes();
  // With a session at 250 Hz: about one pass per state and per own deadline.
  ScriptedController controller;
  controller.hello(rig.address(), 0x4242);
  const std::int64_t start = now_ns();
  for (int i = 0; i < 250; ++i) {
    sleep_until(start + (i + 1) * kPeriodNs);
    controller.state(rig.address());
    controller.read_until();
  }
  stop = true;
  link.join();
  const std::uint64_t session_passes = rig.loop.passes() - idle_passes;
  std::cout << "link passes: " << idle_passes << " in 0.3 s without a session, " << session_passes
            << " in 1 s of a session at 250 Hz (0.2 ms polling made 1500 and 5000)\n";
  EXPECT_LE(idle_passes, 35u);
  EXPECT_LE(session_passes, 600u);
}

// Every reading of this clock is kAheadNs ahead of the system's; its sleeps end at the system's time of
// their deadline.
class AheadClock final : public rt::MonotonicClock {
 public:
  static constexpr std::int64_t kAheadNs = 10'000'000'000;
  std::int64_t now_ns() noexcept override { return test::now_ns() + kAheadNs; }
  void sleep_until_ns(std::int64_t deadline_ns) noexcept override { sleep_until(deadline_ns - kAheadNs); }
};

// The loop reads the clock it is given (the daemon's one real-time clock), not the system's: the time a
// command carries and the time a pass took come from it.
TEST(LinkLoop, TheInjectedClockStampsTheCommandsAndTimesThePass) {
  AheadClock clock;
  LinkRig rig(loop_config(), clock);
  ScriptedController controller;
  controller.hello(rig.address(), 0x5eed);
  rig.pass_when_readable(now_ns() + 100'000'000);
  controller.read_until(now_ns() + 2'000'000);
  const std::int64_t before_us = clock.now_ns() / 1000;
  rig.cycle(controller);
  const std::int64_t after_us = clock.now_ns() / 1000;
  ASSERT_FALSE(controller.commands.empty());
  EXPECT_GE(controller.commands.back().command.t_pc_us, before_us);
  EXPECT_LE(controller.commands.back().command.t_pc_us, after_us);
  // The pass starts at the system's time (the rig's), and ends at the loop clock's.
  EXPECT_EQ(rig.stats.stats().cycles, 1u);
  EXPECT_GE(rig.stats.stats().compute.max_ns(), AheadClock::kAheadNs);
}

// --- item 9: acknowledge ------------------------------------------------------------------------------

TEST(LinkLoop, ResetRearmsTheSameSessionOnlyOnceTheControllerIsBack) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  const std::int32_t session = controller.session_id();
  rig.idle_until(now_ns() + 30'000'000);
  ASSERT_EQ(rig.loop.link().fault(), LinkFault::comm_timeout);
  EXPECT_FALSE(rig.socket.connected());

  // Still silent: refused with the reason.
  rig.rearm_requests.fetch_add(1);
  (void)rig.loop.pass(now_ns());
  EXPECT_EQ(rig.link_status().rearm_answered, 1u);
  EXPECT_EQ(rig.link_status().rearm_outcome, orca::RearmOutcome::states_missing);
  EXPECT_EQ(rig.loop.link().state(), LinkState::fault);

  // The controller's states are back (same session): the fault stays until acknowledged ...
  const std::uint64_t accepted = rig.loop.link().counters().states_accepted;
  for (int i = 0; i < 10; ++i) rig.cycle(controller);
  EXPECT_EQ(rig.loop.link().state(), LinkState::fault);
  const orca::LinkCounters& c = rig.loop.link().counters();
  EXPECT_EQ(c.states_accepted - accepted, 10u) << c.stale << " stale, " << c.seq_jumps << " jumps, "
                                               << c.wrong_source << " wrong source, " << c.wrong_session;
  // ... and the acknowledgement re-arms it within the session.
  rig.rearm_requests.fetch_add(1);
  (void)rig.loop.pass(now_ns());
  EXPECT_EQ(rig.link_status().rearm_answered, 2u);
  EXPECT_EQ(rig.link_status().rearm_outcome, orca::RearmOutcome::rearmed);
  EXPECT_EQ(rig.loop.link().state(), LinkState::monitoring);
  EXPECT_TRUE(rig.socket.connected()) << "the re-armed session's peer is not filtered for again";
  EXPECT_EQ(rig.socket.peer(), controller.address());
  for (int i = 0; i < 200 && rig.loop.link().state() != LinkState::commanding; ++i) rig.cycle(controller);
  EXPECT_EQ(rig.loop.link().state(), LinkState::commanding);
  EXPECT_EQ(rig.loop.link().session_id(), session);
  rig.cycle(controller);
  handoff::Sample<RobotSample> state;
  ASSERT_TRUE(rig.robot.try_read(state));
  EXPECT_EQ(state.value.link_rearms, 1u) << "the control thread is not told (it notes resets in the log)";

  // Nothing latched: refused.
  rig.rearm_requests.fetch_add(1);
  (void)rig.loop.pass(now_ns());
  EXPECT_EQ(rig.link_status().rearm_outcome, orca::RearmOutcome::not_in_fault);
}

TEST(LinkLoop, ResetAfterLateAnswersWaitsForTheControlThread) {
  LinkRig rig;
  ScriptedController controller;
  rig.start_commanding(controller);
  rig.mode = ControlMode::stall;
  for (int i = 0; i < 5; ++i) rig.cycle(controller);
  ASSERT_EQ(rig.loop.link().fault(), LinkFault::answers_late);
  rig.rearm_requests.fetch_add(1);
  (void)rig.loop.pass(now_ns());
  EXPECT_EQ(rig.link_status().rearm_outcome, orca::RearmOutcome::answers_late);
  rig.mode = ControlMode::answer;
  rig.cycle(controller);
  rig.rearm_requests.fetch_add(1);
  (void)rig.loop.pass(now_ns());
  EXPECT_EQ(rig.link_status().rearm_outcome, orca::RearmOutcome::rearmed);
}

}  // namespace
}  // namespace cellguard::runtime
