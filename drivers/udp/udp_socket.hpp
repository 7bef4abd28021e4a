#pragma once

// A bound IPv4 UDP socket for the controller links. Only calls that Xenomai's POSIX skin wraps are used
// on the hot path (recvfrom, sendto, connect); no epoll or event loop. Opening and configuring throw
// UdpError and may allocate; receive(), send_to(), connect() and disconnect() never allocate or throw:
// they fill caller buffers and report the outcome in their result.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cellguard::udp {

// IPv4 address and port, both in host byte order (the same layout as orca::Endpoint).
struct Address {
  std::uint32_t ip = 0;
  std::uint16_t port = 0;
  friend constexpr bool operator==(const Address&, const Address&) = default;
};

inline constexpr std::uint32_t kLoopback = 0x7F000001;  // 127.0.0.1

// "a.b.c.d" (dotted quad, or "localhost"), port from 0 to 65535. Throws UdpError naming the text.
[[nodiscard]] Address parse_address(std::string_view host, std::string_view port);
// "HOST:PORT".
[[nodiscard]] Address parse_host_port(std::string_view text);
// "a.b.c.d:port".
[[nodiscard]] std::string to_string(Address address);

// Set-up failures: the message names the operation, the address and the errno text.
class UdpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class RecvStatus : std::uint8_t {
  datagram,   // `size` bytes in the buffer, from `from`
  truncated,  // the datagram was longer than the buffer: `size` is its full length, the bytes are cut
  no_data,    // nothing arrived (non-blocking, or the receive timeout expired)
  error,      // `error` holds errno
};

struct RecvResult {
  RecvStatus status = RecvStatus::no_data;
  std::size_t size = 0;
  Address from;
  int error = 0;
};

enum class SendStatus : std::uint8_t {
  sent,
  would_block,  // the socket buffer is full: the datagram was not sent
  error,        // `error` holds errno
};

struct SendResult {
  SendStatus status = SendStatus::sent;
  int error = 0;
};

class UdpSocket {
 public:
  // Binds a UDP socket to `local` (port 0: the kernel picks one, see local_address(); it is kept across
  // disconnect()). Throws UdpError, e.g. "cannot bind UDP 127.0.0.1:6510: Address already in use".
  explicit UdpSocket(Address local);
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  // The bound address, with the port the kernel picked.
  [[nodiscard]] Address local_address() const noexcept { return local_; }
  [[nodiscard]] int native_handle() const noexcept { return fd_; }

  // How long receive() waits (SO_RCVTIMEO); zero waits forever. Set-up only (a system call). Linux
  // rounds the timeout up to whole jiffies (4 ms at HZ=250), so it is a bound against hanging, not a
  // cycle deadline: loops with sub-period deadlines use try_receive() and clock_nanosleep instead.
  void set_receive_timeout(std::chrono::microseconds timeout);
  // Kernel receive buffer size (SO_RCVBUF); a small buffer bounds the backlog a stalled reader finds.
  void set_receive_buffer(int bytes);
  // The size the kernel applies (it doubles the request for its bookkeeping).
  [[nodiscard]] int receive_buffer() const;

  // Sleeps until a datagram is queued or the absolute CLOCK_MONOTONIC deadline passes (ppoll: no polling,
  // wrapped by Xenomai's POSIX skin). True when a datagram is queued. Never allocates or throws.
  bool wait_readable_until(std::int64_t deadline_ns) noexcept;

  // From now on the kernel queues only datagrams from `peer` and drops every other before it takes room
  // in the receive buffer. Datagrams queued before stay queued. send_to() still reaches any address. Linux
  // then reports an ICMP error (ECONNREFUSED: the peer's port is closed) once, on the next receive
  // (RecvStatus::error). Returns 0 or errno; on an error the socket keeps its earlier peer, if any.
  [[nodiscard]] int connect(Address peer) noexcept;
  // Datagrams from any source again; an ICMP error of the old peer still pending is discarded. Returns 0
  // or errno.
  [[nodiscard]] int disconnect() noexcept;
  [[nodiscard]] bool connected() const noexcept { return connected_; }
  // The address of the last successful connect(); meaningful while connected().
  [[nodiscard]] Address peer() const noexcept { return peer_; }

  // Waits for one datagram up to the receive timeout.
  RecvResult receive(std::span<std::uint8_t> buffer) noexcept;
  // Returns at once (MSG_DONTWAIT): no_data if nothing is queued.
  RecvResult try_receive(std::span<std::uint8_t> buffer) noexcept;
  // Sends one datagram without blocking (MSG_DONTWAIT). On a connected socket an ICMP error of an
  // earlier datagram fails the next send without sending it: that send is made once more.
  SendResult send_to(std::span<const std::uint8_t> datagram, Address to) noexcept;

 private:
  RecvResult receive_with(std::span<std::uint8_t> buffer, int flags) noexcept;
  void close() noexcept;
  void clear_error() noexcept;

  int fd_ = -1;
  Address local_;
  bool connected_ = false;
  Address peer_;
};

}  // namespace cellguard::udp
