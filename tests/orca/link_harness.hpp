#pragma once

// Drives an SessionRules the way the link and control threads will: a simulated controller clock, one state
// per period, one command answering it, one tick per cycle.

#include <cstdint>

#include "drivers/orca/session_rules.hpp"

namespace cellguard::orca::test {

inline constexpr Endpoint kController{0x0A000002, 30000};  // 10.0.0.2
inline constexpr Endpoint kStranger{0x0A000063, 30000};    // 10.0.0.99
inline constexpr std::int64_t kPeriodUs = 4000;
inline constexpr std::int64_t kComputeUs = 200;  // state in -> command out
inline constexpr std::int32_t kSession = 0x1234;

inline constexpr std::int32_t kReadyStatus =
    status_mask(StatusBit::motors_on) | status_mask(StatusBit::external_control_active);

inline LinkConfig test_config() {
  LinkConfig c;
  c.controller_address = kController.address;
  c.max_joint_speed = {3.0, 3.0, 4.0, 6.0, 6.0, 7.0};  // rad/s
  return c;
}

inline Session make_hello(std::int32_t session_id) {
  Session s;
  s.kind = static_cast<std::int32_t>(SessionKind::hello);
  s.session_id = session_id;
  s.protocol_version = kProtocolVersion;
  s.period_us = kDefaultPeriodUs;
  s.n_joints = static_cast<std::int32_t>(kJoints);
  return s;
}

class LinkHarness {
 public:
  explicit LinkHarness(const LinkConfig& config = test_config()) : link(config) {
    measured = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  }

  RxVerdict hello(std::int32_t session_id = kSession) {
    session = session_id;
    return link.on_session(kController, make_hello(session_id), now_us, reply);
  }

  RobotState next_state() {
    RobotState s;
    s.session_id = session;
    s.seq = seq;
    s.t_ctrl_us = now_us;
    s.ack_cmd_seq = command.seq;
    s.status = status;
    s.late_count = late_count;
    s.q = measured;
    return s;
  }

  // The controller sends state `seq`; the daemon answers it and ticks; the clock moves one period.
  CommandOutcome cycle(const JointTarget& target) {
    const RxVerdict v = link.on_robot_state(kController, next_state(), now_us);
    seq = seq_after(seq);
    CommandOutcome outcome = CommandOutcome::no_state;
    if (v == RxVerdict::state_accepted) outcome = link.make_command(target, now_us + kComputeUs, command);
    last_tick = link.tick(now_us + kComputeUs);
    now_us += kPeriodUs;
    return outcome;
  }
  CommandOutcome cycle() { return cycle(JointTarget{measured, {}}); }

  void cycles(int n) {
    for (int i = 0; i < n; ++i) cycle();
  }

  // A period in which the controller's state is lost.
  TickResult silent_cycle() {
    seq = seq_after(seq);
    last_tick = link.tick(now_us + kComputeUs);
    now_us += kPeriodUs;
    return last_tick;
  }

  // Session up and commanding (full, clean quality window first).
  void start_commanding() {
    hello();
    cycles(100);
    link.start_commanding();
  }

  static std::int32_t seq_after(std::int32_t s) {
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(s) + 1U);
  }

  SessionRules link;
  std::int64_t now_us = 1'000'000;
  std::int32_t session = kSession;
  std::int32_t seq = 100;
  std::int32_t status = kReadyStatus;
  std::int32_t late_count = 0;
  JointVector measured{};
  JointCommand command;
  Session reply;
  TickResult last_tick;
};

}  // namespace cellguard::orca::test
