// Proves that the hot path (encode and decode of a sample after set-up) never touches the heap: every
// allocation is counted (tests/support/allocation_counter).

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

#include "drivers/labcomm/labcomm.hpp"
#include "test_samples.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::labcomm::test {
namespace {

using cellguard::testing::AllocationCounter;

// The counter must see allocations, or the zero below would prove nothing.
TEST(LabcommNoAllocation, CounterSeesHeapAllocations) {
  const AllocationCounter counter;
  auto p = std::make_unique<std::array<double, 6>>();
  auto v = std::make_unique<std::uint8_t[]>(100);
  EXPECT_EQ(counter.count(), 2);
  p->fill(1.0);
  v[0] = 1;
}

TEST(LabcommNoAllocation, EncodeAndDecodeOfFixedSizeSamplesAfterSetUp) {
  // Set-up: allowed to allocate.
  Encoder controller;
  const auto tx_state = controller.add<RobotState>();
  Encoder daemon;
  const auto tx_command = daemon.add<JointCommand>();
  Decoder daemon_rx;
  const auto rx_state = daemon_rx.add<RobotState>();
  Decoder controller_rx;
  const auto rx_command = controller_rx.add<JointCommand>();
  std::array<std::uint8_t, 512> buffer{};
  Received rx;
  for (Decoder* d : {&daemon_rx, &controller_rx}) {
    ASSERT_EQ(d->read_datagram(std::span(buffer).first(controller.write_version(buffer).size), rx),
              Error::ok);
  }
  ASSERT_EQ(daemon_rx.read_datagram(
                std::span(buffer).first(controller.write_sample_def(tx_state, buffer).size), rx),
            Error::ok);
  ASSERT_EQ(controller_rx.read_datagram(
                std::span(buffer).first(daemon.write_sample_def(tx_command, buffer).size), rx),
            Error::ok);

  RobotState state;
  state.seq = 1;
  state.q[5] = 1.25;
  JointCommand command;
  command.q_ref[0] = -0.5;
  RobotState state_out;
  JointCommand command_out;

  const AllocationCounter counter;
  for (int cycle = 0; cycle < 100; ++cycle) {
    state.seq = cycle;
    const EncodeResult s = controller.write(tx_state, state, buffer);
    ASSERT_TRUE(s.ok());
    ASSERT_EQ(daemon_rx.read_datagram(std::span(buffer).first(s.size), rx), Error::ok);
    ASSERT_EQ(daemon_rx.decode(rx, rx_state, state_out), Error::ok);

    command.echo_state_seq = state_out.seq;
    const EncodeResult c = daemon.write(tx_command, command, buffer);
    ASSERT_TRUE(c.ok());
    ASSERT_EQ(controller_rx.read_datagram(std::span(buffer).first(c.size), rx), Error::ok);
    ASSERT_EQ(controller_rx.decode(rx, rx_command, command_out), Error::ok);
  }
  // Periodic re-definitions and rejected datagrams take the same allocation-free path.
  ASSERT_TRUE(controller.write_sample_def(tx_state, buffer).ok());
  ASSERT_EQ(daemon_rx.read_datagram(
                std::span(buffer).first(controller.write_sample_def(tx_state, buffer).size), rx),
            Error::ok);
  EXPECT_EQ(daemon_rx.read_datagram(std::span(buffer).first(3), rx), Error::truncated);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(state_out, state);
  EXPECT_EQ(command_out, command);
}

TEST(LabcommNoAllocation, BoundedStringsAndVariableArraysToo) {
  Encoder encoder;
  const auto tx = encoder.add<Nested>();
  const auto tx_session = encoder.add<Session>();
  Decoder decoder;
  const auto rx_nested = decoder.add<Nested>();
  const auto rx_session = decoder.add<Session>();
  std::array<std::uint8_t, max_packet_size<Nested>()> buffer{};
  Received rx;
  const auto feed = [&](const EncodeResult& r) {
    return r.ok() ? decoder.read_datagram(std::span(buffer).first(r.size), rx) : r.error;
  };
  ASSERT_EQ(feed(encoder.write_version(buffer)), Error::ok);
  ASSERT_EQ(feed(encoder.write_sample_def(tx, buffer)), Error::ok);
  ASSERT_EQ(feed(encoder.write_sample_def(tx_session, buffer)), Error::ok);

  Nested value;
  ASSERT_TRUE(value.samples.resize({4, 3}));
  ASSERT_TRUE(value.path.push_back(Point{1, 2}));
  Session session;
  ASSERT_TRUE(session.text.assign("a reason long enough not to fit any small-string buffer"));
  Nested value_out;
  Session session_out;

  const AllocationCounter counter;
  ASSERT_EQ(feed(encoder.write(tx, value, buffer)), Error::ok);
  ASSERT_EQ(decoder.decode(rx, rx_nested, value_out), Error::ok);
  ASSERT_EQ(feed(encoder.write(tx_session, session, buffer)), Error::ok);
  ASSERT_EQ(decoder.decode(rx, rx_session, session_out), Error::ok);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(value_out, value);
  EXPECT_EQ(session_out, session);
}

}  // namespace
}  // namespace cellguard::labcomm::test
