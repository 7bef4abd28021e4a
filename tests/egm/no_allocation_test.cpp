// After set-up, decoding, encoding and the session never touch the heap.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "session_harness.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::egm::test {
namespace {

using cellguard::testing::AllocationCounter;

TEST(EgmNoAllocation, CounterSeesHeapAllocations) {
  const AllocationCounter counter;
  auto p = std::make_unique<EgmFeedback>();
  EXPECT_EQ(counter.count(), 1);
  p->seqno = 1;
}

TEST(EgmNoAllocation, DecodeAndEncode) {
  EgmCodec codec;
  // Prepared before counting: a full message, one with undeclared top-level fields, and bad ones.
  abb::egm::EgmRobot full = make_robot({});
  for (int i = 0; i < 6; ++i) full.mutable_planned()->mutable_joints()->add_joints(i);
  full.mutable_feedback()->mutable_cartesian()->mutable_pos()->set_x(1.0);
  full.mutable_feedback()->mutable_cartesian()->mutable_orient()->set_u0(1.0);
  full.mutable_feedback()->mutable_time()->set_sec(3);
  full.set_utilizationrate(5.0);
  const std::vector<std::uint8_t> full_bytes = to_bytes(full);
  std::vector<std::uint8_t> with_unknown = full_bytes;
  with_unknown.insert(with_unknown.end(), {0x3A, 0x03, 0x0A, 0x01, 0x00, 0x4A, 0x02, 0x08, 0x01});
  const std::vector<std::uint8_t> garbage{0x0A, 0x7F, 0x08};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::uint8_t> nan_bytes = robot_bytes({.joints_deg = {0, nan, 0, 0, 0, 0}});
  std::array<std::uint8_t, 512> out{};
  orca::JointCommand command;

  const AllocationCounter counter;
  int decoded = 0;
  for (int i = 0; i < 1000; ++i) {
    EgmFeedback f;
    decoded += codec.decode_robot(full_bytes, f) == DecodeError::none;
    decoded += codec.decode_robot(with_unknown, f) == DecodeError::none;
    (void)codec.decode_robot(garbage, f);
    (void)codec.decode_robot(nan_bytes, f);
    command.seq = i;
    command.q_ref[0] = f.robot.q[0];
    (void)codec.encode_sensor(command, true, out);
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(decoded, 2000);
}

TEST(EgmNoAllocation, ManyCyclesOfTheSession) {
  SessionHarness h;
  // Every datagram is encoded before counting; the session's first use happens inside the count.
  constexpr int kCycles = 2000;
  std::vector<std::vector<std::uint8_t>> datagrams;
  for (int i = 0; i < kCycles; ++i) {
    // The controller restarts at cycle 1000: its seqno starts again from 0.
    RobotSpec spec{.seqno = static_cast<std::uint32_t>(i < 1000 ? i : i - 1000)};
    if (i % 300 == 150) spec.motor = abb::egm::EgmMotorState::MOTORS_OFF;
    datagrams.push_back(robot_bytes(spec));
  }
  const std::vector<std::uint8_t> garbage{0xFF, 0xFF};

  const AllocationCounter counter;
  h.session.request_commanding(true);
  orca::JointTarget target;
  for (int i = 0; i < kCycles; ++i) {
    target.q[0] += 0.05;  // speed-limited every cycle
    if (i % 97 == 0) {
      (void)h.session.on_datagram(kRobot, garbage, h.now_us);
      (void)h.session.on_datagram(kStranger, datagrams[static_cast<std::size_t>(i)], h.now_us);
    }
    if (i % 500 == 499) {
      for (int k = 0; k < 6; ++k) h.silent_cycle();  // timeout, then a new session
    }
    (void)h.session.on_datagram(kRobot, datagrams[static_cast<std::size_t>(i)], h.now_us);
    (void)h.session.make_reply(target, h.now_us + 200, h.buffer);
    (void)h.session.tick(h.now_us + 300);
    h.now_us += kPeriodUs;
  }
  EXPECT_EQ(counter.count(), 0);
  // Commanding in cycles 100-499 and 1100-1499: each timeout latches a fault, which the restart at 1000
  // leaves and nothing leaves at the end.
  EXPECT_GT(h.session.counters().commands_limited, 700U);
  EXPECT_EQ(h.session.counters().timeouts, 2U);
  EXPECT_EQ(h.session.counters().sessions, 2U);
}

}  // namespace
}  // namespace cellguard::egm::test
