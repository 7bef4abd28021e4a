// The UDP endpoint over loopback: send/receive with the source address, timeouts, truncation, errors, and
// the kernel's source filter of a connected socket (ICMP errors, the port kept across disconnect).

#include <gtest/gtest.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <span>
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

// Waits up to 0.5 s for a datagram (or a pending error) on `s`, then reads it.
RecvResult receive_soon(UdpSocket& s, std::span<std::uint8_t> in) {
  (void)s.wait_readable_until(test::monotonic_us() * 1000 + 500'000'000);
  return s.try_receive(in);
}

// `from` sends `bytes` to the bound address of `to`, which reads them with `from` as their source.
void expect_delivered(UdpSocket& from, UdpSocket& to, std::span<const std::uint8_t> bytes) {
  std::array<std::uint8_t, 64> in{};
  ASSERT_EQ(from.send_to(bytes, to.local_address()).status, SendStatus::sent);
  const RecvResult r = receive_soon(to, in);
  ASSERT_EQ(r.status, RecvStatus::datagram);
  EXPECT_EQ(r.from, from.local_address());
  EXPECT_EQ(r.size, bytes.size());
}

TEST(UdpSocket, AConnectedSocketReadsOnlyItsPeerAndStillSendsAnywhere) {
  UdpSocket link(any_loopback());
  UdpSocket peer(any_loopback());
  UdpSocket stranger(any_loopback());
  ASSERT_EQ(link.connect(peer.local_address()), 0);
  EXPECT_TRUE(link.connected());
  EXPECT_EQ(link.peer(), peer.local_address());
  const std::array<std::uint8_t, 3> junk{9, 9, 9};
  const std::array<std::uint8_t, 2> state{1, 2};
  std::array<std::uint8_t, 64> in{};
  for (int i = 0; i < 10; ++i)
    ASSERT_EQ(stranger.send_to(junk, link.local_address()).status, SendStatus::sent);
  expect_delivered(peer, link, state);
  EXPECT_EQ(link.try_receive(in).status, RecvStatus::no_data) << "the stranger's datagrams were queued";
  // A reply to another address (an answer to a hello) is not bound to the peer.
  expect_delivered(link, stranger, state);
}

TEST(UdpSocket, DisconnectKeepsThePickedPortAndReadsAnyoneAgain) {
  UdpSocket link(any_loopback());  // local_address(): the port the kernel picked at bind
  UdpSocket peer(any_loopback());
  UdpSocket other(any_loopback());
  ASSERT_EQ(link.connect(peer.local_address()), 0);
  ASSERT_EQ(link.disconnect(), 0);
  EXPECT_FALSE(link.connected());
  const std::array<std::uint8_t, 2> hello{7, 7};
  expect_delivered(other, link, hello);
  // Connected to another peer in turn, and from it the replies still come from the same port.
  ASSERT_EQ(link.connect(other.local_address()), 0);
  expect_delivered(link, other, hello);
}

TEST(UdpSocket, AClosedPeerPortIsReportedOnceAndCostsNoLaterDatagram) {
  UdpSocket link(any_loopback());
  UdpSocket next(any_loopback());
  const std::array<std::uint8_t, 2> bytes{1, 2};
  std::array<std::uint8_t, 64> in{};
  Address gone;
  {
    const UdpSocket peer(any_loopback());
    gone = peer.local_address();
  }
  ASSERT_EQ(link.connect(gone), 0);
  // ICMP port unreachable: reported once on the next receive, then gone.
  ASSERT_EQ(link.send_to(bytes, gone).status, SendStatus::sent);
  const RecvResult error = receive_soon(link, in);
  EXPECT_EQ(error.status, RecvStatus::error);
  EXPECT_EQ(error.error, ECONNREFUSED);
  EXPECT_EQ(link.try_receive(in).status, RecvStatus::no_data);
  // Still pending when the next datagram goes out: it is sent all the same.
  ASSERT_EQ(link.send_to(bytes, gone).status, SendStatus::sent);
  ASSERT_TRUE(link.wait_readable_until(test::monotonic_us() * 1000 + 500'000'000));
  expect_delivered(link, next, bytes);
  // Still pending at disconnect: discarded, so the next controller's first datagram is the first read.
  ASSERT_EQ(link.send_to(bytes, gone).status, SendStatus::sent);
  ASSERT_TRUE(link.wait_readable_until(test::monotonic_us() * 1000 + 500'000'000));
  ASSERT_EQ(link.disconnect(), 0);
  expect_delivered(next, link, bytes);
}

TEST(UdpSocket, ARefusedConnectIsReportedAndKeepsTheEarlierPeer) {
  UdpSocket link(any_loopback());
  const UdpSocket peer(any_loopback());
  ASSERT_EQ(link.connect(peer.local_address()), 0);
  // A broadcast peer needs SO_BROADCAST (or there is no route to it at all).
  EXPECT_NE(link.connect(Address{0xFFFFFFFF, 6510}), 0);
  EXPECT_TRUE(link.connected());
  EXPECT_EQ(link.peer(), peer.local_address());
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
  ASSERT_EQ(b.connect(a.local_address()), 0);
  ASSERT_EQ(b.disconnect(), 0);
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
