#pragma once

// The link thread's loop (runtime::LinkLoop) on a loopback socket, with the hand-offs and a stand-in for the
// control thread that answers each state with a reference moving joint 1 at kCommandedSpeed (or stalls, or
// says hold). The controller side is the test's own: LinkRig drives any controller type that sends a
// state with state(address) and reads what came back with read_until(); an ORCA controller also opens
// the session with hello(address, session_id).
#include <gtest/gtest.h>
#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <ctime>
#include <span>
#include <thread>
#include <vector>

#include "daemon/rt/monotonic_clock.hpp"
#include "daemon/runtime/link_loop.hpp"

namespace cellguard::runtime::test {

constexpr std::int64_t kPeriodNs = 4'000'000;
constexpr double kPeriodS = 0.004;
constexpr double kCommandedSpeed = 0.3;  // rad/s on joint 1, what the control stand-in asks for
constexpr orca::JointVector kMaxAcceleration{10.0, 10.0, 10.0, 20.0, 20.0, 20.0};  // rad/s^2
constexpr std::int32_t kReady = orca::status_mask(orca::StatusBit::motors_on) |
                                orca::status_mask(orca::StatusBit::external_control_active);

inline std::int64_t now_ns() { return rt::system_monotonic_clock().now_ns(); }

inline void sleep_until(std::int64_t t_ns) {
  const timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

inline LinkLoopConfig loop_config() {
  LinkLoopConfig c;
  c.link.controller_address = udp::kLoopback;
  c.link.max_joint_speed = {2.5, 2.5, 2.5, 6.0, 6.0, 7.0};
  c.max_acceleration = kMaxAcceleration;
  c.max_late_answers = 3;
  // These tests are about what the link does once commanding, not about the host's round trip: a loaded
  // host must not keep the grade below good.
  c.link.quality.good_rtt_max_us = 1'000'000;
  return c;
}

// Hands each datagram that arrives on `socket` until `deadline_ns` (0: only what is queued now) to `handle`.
template <class Handle>
void read_datagrams(udp::UdpSocket& socket, std::span<std::uint8_t> rx, std::int64_t deadline_ns,
                    Handle&& handle) {
  for (;;) {
    const udp::RecvResult r = socket.try_receive(rx);
    if (r.status == udp::RecvStatus::datagram) {
      handle(std::span<const std::uint8_t>(rx).first(r.size));
      continue;
    }
    if (deadline_ns == 0 || !socket.wait_readable_until(deadline_ns)) return;
  }
}

struct ReceivedCommand {
  orca::JointCommand command;
  std::int64_t t_ns = 0;
};

enum class ControlMode { answer, stall, hold };

// The link thread's surroundings: the hand-offs and a stand-in for the control thread, which answers each
// state with a reference moving joint 1 at kCommandedSpeed (or stalls, or says hold).
class LinkRig {
 public:
  // `clock` is the loop's (the daemon's one real-time clock); the rig itself and the controller side
  // always read the system's.
  explicit LinkRig(const LinkLoopConfig& config = loop_config(),
                   rt::MonotonicClock& clock = rt::system_monotonic_clock())
      : loop(config, socket,
             LinkLoopIo{
                 .robot = robot,
                 .state_ready = state_ready,
                 .command = command,
                 .command_ready = command_ready,
                 .status = status,
                 .stats = stats,
                 .rearm_requests = rearm_requests,
             },
             clock),
        control_([this] { control_stand_in(); }) {
    // As the daemon's control thread: answers within the link's deadline on a loaded host.
    set_control_priority(20);
  }
  ~LinkRig() {
    control_done_ = true;
    state_ready.post();
    control_.join();
  }
  LinkRig(const LinkRig&) = delete;
  LinkRig& operator=(const LinkRig&) = delete;

  udp::Address address() const { return socket.local_address(); }
  void set_control_priority(int priority) {
    sched_param p{};
    p.sched_priority = priority;
    (void)pthread_setschedparam(control_.native_handle(), SCHED_FIFO, &p);
  }
  LinkStatusSample link_status() const {
    handoff::Sample<LinkStatusSample> s;
    (void)status.try_read(s);
    return s.value;
  }
  // One controller period: a state, one pass of the link, the answer read back.
  template <class Controller>
  void cycle(Controller& controller) {
    const std::int64_t start = now_ns();
    controller.state(address());
    pass_when_readable(start + kPeriodNs);
    controller.read_until();
    idle_until(start + kPeriodNs);
  }
  // Runs the link's passes at its own deadlines until `t_ns`.
  void idle_until(std::int64_t t_ns) {
    for (;;) {
      const std::int64_t wake = std::min(t_ns, loop.next_deadline_ns(now_ns()));
      if (wake >= t_ns) {
        sleep_until(t_ns);
        return;
      }
      sleep_until(wake);
      (void)loop.pass(now_ns());
    }
  }
  void pass_when_readable(std::int64_t limit_ns) {
    if (socket.wait_readable_until(limit_ns)) (void)loop.pass(now_ns());
  }
  // Hello and accept (ORCA), then states until the link commands (the quality window needs 100 cycles).
  template <class Controller>
  void start_commanding(Controller& controller, std::int32_t session_id = 0x5eed) {
    if constexpr (requires { controller.hello(address(), session_id); }) {
      controller.hello(address(), session_id);
      pass_when_readable(now_ns() + 100'000'000);
      controller.read_until(now_ns() + 2'000'000);
    }
    for (int i = 0; i < 200 && loop.link().state() != orca::LinkState::commanding; ++i) cycle(controller);
    const orca::QualityReport q = loop.link().quality();
    ASSERT_EQ(loop.link().state(), orca::LinkState::commanding)
        << "quality " << orca::to_text(q.grade) << ": " << q.successes << "/" << q.cycles
        << " fresh, rtt max " << q.rtt_max_us << " us over " << q.rtt_samples;
  }

  udp::UdpSocket socket{udp::Address{udp::kLoopback, 0}};
  handoff::LatestValue<RobotSample> robot;
  rt::WakeSignal state_ready;
  handoff::LatestValue<CommandSample> command;
  rt::WakeSignal command_ready;
  handoff::LatestValue<LinkStatusSample> status;
  handoff::LatestValue<rt::ThreadStats> stats_value;
  rt::ThreadStatsRecorder stats{stats_value, 250};
  std::atomic<std::uint32_t> rearm_requests{0};
  std::atomic<ControlMode> mode{ControlMode::answer};
  std::atomic<std::int64_t> step_ns{0};  // how long the stand-in's "step" takes before it answers
  LinkLoop loop;

 private:
  void control_stand_in() {
    while (!control_done_.load()) {
      if (state_ready.wait_until(now_ns() + 20'000'000) != rt::WakeSignal::Wait::kSignalled) continue;
      const std::int64_t woke_ns = now_ns();
      handoff::Sample<RobotSample> state;
      if (!robot.try_read(state) || mode.load() == ControlMode::stall) continue;
      CommandSample answer;
      answer.q_ref = state.value.state.q;
      answer.q_ref[0] += kCommandedSpeed * kPeriodS;
      answer.qd_ref = {};
      answer.qd_ref[0] = kCommandedSpeed;
      answer.hold = mode.load() == ControlMode::hold;
      answer.answers_seq = state.value.state.seq;
      answer.session_id = state.value.session_id;
      answer.woke_ns = woke_ns;
      if (const std::int64_t step = step_ns.load(); step > 0) sleep_until(woke_ns + step);
      command.publish(answer, now_ns());
      command_ready.post();
    }
  }

  std::atomic<bool> control_done_{false};
  std::thread control_;
};

inline bool commanding_mode(const orca::JointCommand& c) {
  return c.mode == static_cast<std::int32_t>(orca::CommandMode::position_velocity);
}

// Every step between consecutive commands within the acceleration limits, and the position following the
// mean speed of the step (no jump).
inline void expect_smooth(const std::vector<ReceivedCommand>& commands, std::size_t from) {
  for (std::size_t k = from + 1; k < commands.size(); ++k) {
    const orca::JointCommand& a = commands[k - 1].command;
    const orca::JointCommand& b = commands[k].command;
    for (std::size_t i = 0; i < orca::kJoints; ++i) {
      EXPECT_LE(std::abs(b.qd_ref[i] - a.qd_ref[i]), kMaxAcceleration[i] * kPeriodS + 1e-9)
          << "command " << k << " joint " << i;
      EXPECT_NEAR(b.q_ref[i] - a.q_ref[i], 0.5 * (a.qd_ref[i] + b.qd_ref[i]) * kPeriodS, 1e-9)
          << "command " << k << " joint " << i;
    }
  }
}

}  // namespace cellguard::runtime::test
