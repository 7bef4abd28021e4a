#pragma once

// Drives an EgmSession like the link thread will: one EgmRobot per period from the robot, one reply, one
// tick per cycle.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "drivers/egm/session.hpp"
#include "egm_fixtures.hpp"

namespace cellguard::egm::test {

inline constexpr std::int64_t kPeriodUs = 4000;

inline EgmConfig test_config() {
  EgmConfig c;
  c.robot_address = kRobot.address;
  c.max_joint_speed = {3.0, 3.0, 4.0, 6.0, 6.0, 7.0};  // rad/s
  return c;
}

class SessionHarness {
 public:
  explicit SessionHarness(const EgmConfig& config = test_config()) : session(config) {}

  // Sends the next EgmRobot (spec.seqno is overwritten unless `keep_seqno`).
  EgmRxVerdict receive(RobotSpec spec, bool keep_seqno = false) {
    if (!keep_seqno) spec.seqno = next_seqno++;
    bytes = robot_bytes(spec);
    return session.on_datagram(kRobot, bytes, now_us);
  }

  // One full cycle: receive, reply, tick, advance the clock.
  EgmReply cycle(const RobotSpec& spec, const orca::JointTarget& target = {}) {
    receive(spec);
    const EgmReply r = session.make_reply(target, now_us + 200, buffer);
    last_tick = session.tick(now_us + 300);
    now_us += kPeriodUs;
    return r;
  }

  // Cycles with commanding requested until a reply commands (the link grade needs a full window of
  // fresh states first); returns that first commanding reply. At most 2 windows.
  EgmReply start_commanding(const RobotSpec& spec = {}, const orca::JointTarget& target = {}) {
    session.request_commanding(true);
    EgmReply r;
    for (int i = 0; i < 2 * orca::QualityWindow::kCycles; ++i) {
      r = cycle(spec, target);
      if (r.outcome != orca::CommandOutcome::hold) break;
    }
    return r;
  }

  orca::TickResult silent_cycle() {
    last_tick = session.tick(now_us + 300);
    now_us += kPeriodUs;
    return last_tick;
  }

  // The last reply as the controller sees it.
  abb::egm::EgmSensor sent(const EgmReply& r) const {
    abb::egm::EgmSensor s;
    s.ParseFromArray(buffer.data(), static_cast<int>(r.size));
    return s;
  }

  EgmSession session;
  std::int64_t now_us = 1'000'000;
  std::uint32_t next_seqno = 0;
  std::vector<std::uint8_t> bytes;
  std::array<std::uint8_t, 512> buffer{};
  orca::TickResult last_tick;
};

}  // namespace cellguard::egm::test
