// The UDP endpoint over loopback: send/receive with the source address, timeouts, truncation, errors.

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <string>

#include "drivers/udp/udp_socket.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/udp/loopback_daemon.hpp"

namespace cellguard::udp {
namespace {

Address any_loopback() { return {kLoopback, 0}; }

TEST(UdpSocket, BindsAnEphemeralLoopbackPort) {
  const UdpSocket s(any_loopback());
  EXPECT_EQ(s.local_address().ip, kLoopback);
  EXPECT_NE(s.local_address().port, 0);
}

TEST(UdpSocket, DeliversADatagramWithItsSource) {
  UdpSocket a(any_loopback());
  UdpSocket b(any_loopback());
  b.set_receive_timeout(std::chrono::milliseconds(500));
  const std::array<std::uint8_t, 5> out{1, 2, 3, 4, 5};
  std::array<std::uint8_t, 64> in{};
  ASSERT_EQ(a.send_to(out, b.local_address()).status, SendStatus::sent);
  const RecvResult r = b.receive(in);
  ASSERT_EQ(r.status, RecvStatus::datagram);
  EXPECT_EQ(r.size, out.size());
  EXPECT_EQ(r.from, a.local_address());
  EXPECT_TRUE(std::equal(out.begin(), out.end(), in.begin()));
}

TEST(UdpSocket, TryReceiveReturnsAtOnceWhenNothingIsQueued) {
  UdpSocket s(any_loopback());
  std::array<std::uint8_t, 64> in{};
  const std::int64_t t0 = test::monotonic_us();
  EXPECT_EQ(s.try_receive(in).status, RecvStatus::no_data);
  EXPECT_LT(test::monotonic_us() - t0, 10'000);
}

TEST(UdpSocket, ReceiveWaitsNoLongerThanItsTimeout) {
  UdpSocket s(any_loopback());
  s.set_receive_timeout(std::chrono::milliseconds(20));
  std::array<std::uint8_t, 64> in{};
  const std::int64_t t0 = test::monotonic_us();
  EXPECT_EQ(s.receive(in).status, RecvStatus::no_data);
  const std::int64_t waited = test::monotonic_us() - t0;
  EXPECT_GE(waited, 15'000);
  EXPECT_LT(waited, 200'000);
}

TEST(UdpSocket, ReportsADatagramLongerThanTheBuffer) {
  UdpSocket a(any_loopback());
  UdpSocket b(any_loopback());
  b.set_receive_timeout(std::chrono::milliseconds(500));
  const std::array<std::uint8_t, 100> out{};
  std::array<std::uint8_t, 10> in{};
  ASSERT_EQ(a.send_to(out, b.local_address()).status, SendStatus::sent);
  const RecvResult r = b.receive(in);
  EXPECT_EQ(r.status, RecvStatus::truncated);
  EXPECT_EQ(r.size, 100u);
}

TEST(UdpSocket, BindFailureNamesTheAddressAndTheReason) {
  const UdpSocket first(any_loopback());
  try {
    const UdpSocket second(first.local_address());
    FAIL() << "the second bind succeeded";
  } catch (const UdpError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(to_string(first.local_address())), std::string::npos) << message;
    EXPECT_NE(message.find("in use"), std::string::npos) << message;
  }
}

TEST(UdpSocket, SendAndReceiveDoNotAllocate) {
  UdpSocket a(any_loopback());
  UdpSocket b(any_loopback());
  b.set_receive_timeout(std::chrono::milliseconds(500));
  const std::array<std::uint8_t, 32> out{};
  std::array<std::uint8_t, 64> in{};
  const testing::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(a.send_to(out, b.local_address()).status, SendStatus::sent);
    ASSERT_EQ(b.receive(in).status, RecvStatus::datagram);
  }
  EXPECT_EQ(b.try_receive(in).status, RecvStatus::no_data);
  EXPECT_EQ(counter.count(), 0);
}

TEST(UdpSocket, MovedFromSocketIsClosedOnce) {
  UdpSocket a(any_loopback());
  const Address bound = a.local_address();
  UdpSocket b(std::move(a));
  EXPECT_EQ(b.local_address(), bound);
  EXPECT_EQ(a.native_handle(), -1);  // NOLINT(bugprone-use-after-move): checking the moved-from state
}

TEST(UdpAddress, ParsesAndPrintsHostPort) {
  EXPECT_EQ(parse_host_port("127.0.0.1:6510"), (Address{kLoopback, 6510}));
  EXPECT_EQ(parse_host_port("localhost:1"), (Address{kLoopback, 1}));
  EXPECT_EQ(to_string(Address{0x0A000002, 30000}), "10.0.0.2:30000");
}

TEST(UdpAddress, RejectsBadText) {
  EXPECT_THROW((void)parse_host_port("127.0.0.1"), UdpError);
  EXPECT_THROW((void)parse_host_port("127.0.0.1:70000"), UdpError);
  EXPECT_THROW((void)parse_host_port("127.0.0.1:"), UdpError);
  EXPECT_THROW((void)parse_host_port("127.0.0.1:12x"), UdpError);
  EXPECT_THROW((void)parse_host_port("robot.local:6510"), UdpError);
  EXPECT_THROW((void)parse_host_port("1.2.3:6510"), UdpError);
}

}  // namespace
}  // namespace cellguard::udp
