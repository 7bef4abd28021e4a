// The link's hot path (datagrams, commands, ticks, faults, new sessions) never touches the heap.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "drivers/labcomm/labcomm.hpp"
#include "drivers/orca/daemon_codec.hpp"
#include "link_harness.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::orca::test {
namespace {

using cellguard::testing::AllocationCounter;

TEST(OrcaNoAllocation, CounterSeesHeapAllocations) {
  const AllocationCounter counter;
  auto p = std::make_unique<JointCommand>();
  EXPECT_EQ(counter.count(), 1);
  p->seq = 1;
}

TEST(OrcaNoAllocation, ManyCyclesOfTheLink) {
  LinkHarness h;
  const AllocationCounter counter;
  h.hello();
  h.cycles(100);
  h.link.start_commanding();
  JointTarget t{h.measured, {}};
  for (int i = 0; i < 2000; ++i) {
    t.q[0] += 0.05;  // speed-limited every cycle
    h.cycle(t);
    if (i % 97 == 0) h.silent_cycle();
    if (i % 301 == 0) h.link.on_malformed(kStranger);
  }
  RobotState nan_state = h.next_state();
  nan_state.q[0] = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 3; ++i) h.link.on_robot_state(kController, nan_state, h.now_us);
  h.link.clear_fault(h.now_us);
  for (int i = 0; i < 6; ++i) h.silent_cycle();
  h.hello(kSession + 1);
  h.cycles(200);
  (void)h.link.quality();
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(h.link.counters().commands_limited, 1000U);
}

TEST(OrcaNoAllocation, DecodeAndEncodeThroughTheDaemonCodec) {
  LinkHarness h;
  DaemonCodec codec;
  labcomm::Encoder peer;
  const auto tx_state = peer.add<RobotState>();
  const auto tx_session = peer.add<Session>();
  std::array<std::uint8_t, DaemonCodec::kMaxDatagram> buffer{};
  Session reply;
  auto deliver = [&](labcomm::EncodeResult r) {
    return codec.receive(std::span(buffer).first(r.size), kController, h.now_us, h.link, reply);
  };

  const AllocationCounter counter;
  deliver(peer.write_version(buffer));
  deliver(peer.write_sample_def(tx_state, buffer));
  deliver(peer.write_sample_def(tx_session, buffer));
  EXPECT_EQ(deliver(peer.write(tx_session, make_hello(kSession), buffer)), RxVerdict::session_accepted);
  EXPECT_TRUE(codec.write(reply, buffer).ok());
  for (int i = 0; i < 500; ++i) {
    ASSERT_EQ(deliver(peer.write(tx_state, h.next_state(), buffer)), RxVerdict::state_accepted);
    h.seq = LinkHarness::seq_after(h.seq);
    ASSERT_NE(h.link.make_command({}, h.now_us, h.command), CommandOutcome::no_state);
    ASSERT_TRUE(codec.write(h.command, buffer).ok());
    h.link.tick(h.now_us);
    h.now_us += kPeriodUs;
  }
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace cellguard::orca::test
