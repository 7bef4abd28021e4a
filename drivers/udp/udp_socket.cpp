#include "drivers/udp/udp_socket.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <ctime>
#include <system_error>

namespace cellguard::udp {
namespace {

std::string errno_text(int error) { return std::generic_category().message(error); }

sockaddr_in to_sockaddr(Address address) noexcept {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_addr.s_addr = htonl(address.ip);
  s.sin_port = htons(address.port);
  return s;
}

Address from_sockaddr(const sockaddr_in& s) noexcept { return {ntohl(s.sin_addr.s_addr), ntohs(s.sin_port)}; }

}  // namespace

Address parse_address(std::string_view host, std::string_view port) {
  Address a;
  const std::string host_text = host == "localhost" ? std::string("127.0.0.1") : std::string(host);
  in_addr ip{};
  if (inet_pton(AF_INET, host_text.c_str(), &ip) != 1) {
    throw UdpError("invalid IPv4 address '" + std::string(host) + "' (expected a.b.c.d)");
  }
  a.ip = ntohl(ip.s_addr);
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc{} || end != port.data() + port.size() || value > 65535) {
    throw UdpError("invalid UDP port '" + std::string(port) + "' (expected 0..65535)");
  }
  a.port = static_cast<std::uint16_t>(value);
  return a;
}

Address parse_host_port(std::string_view text) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos) {
    throw UdpError("invalid address '" + std::string(text) + "' (expected HOST:PORT)");
  }
  return parse_address(text.substr(0, colon), text.substr(colon + 1));
}

std::string to_string(Address address) {
  return std::to_string(address.ip >> 24) + '.' + std::to_string((address.ip >> 16) & 0xFF) + '.' +
         std::to_string((address.ip >> 8) & 0xFF) + '.' + std::to_string(address.ip & 0xFF) + ':' +
         std::to_string(address.port);
}

UdpSocket::UdpSocket(Address local) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw UdpError("cannot create a UDP socket: " + errno_text(errno));
  const auto fail = [this, local](const char* what) {
    const int error = errno;
    close();
    throw UdpError(std::string(what) + " UDP " + to_string(local) + ": " + errno_text(error));
  };
  sockaddr_in s = to_sockaddr(local);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&s), sizeof s) != 0) fail("cannot bind");
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &length) != 0) {
    fail("cannot read the address of");
  }
  if (local.port == 0) {
    // Linux releases a port it picked itself when the socket is disconnected (AF_UNSPEC): bound again to
    // that port by name, the socket keeps it across disconnect().
    const sockaddr unspec{AF_UNSPEC, {}};
    s.sin_port = bound.sin_port;
    if (::connect(fd_, &unspec, sizeof unspec) != 0) fail("cannot release the picked port of");
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&s), sizeof s) != 0) fail("cannot bind again");
  }
  local_ = from_sockaddr(bound);
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(other.fd_), local_(other.local_), connected_(other.connected_), peer_(other.peer_) {
  other.fd_ = -1;
  other.connected_ = false;
}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.fd_;
    local_ = other.local_;
    connected_ = other.connected_;
    peer_ = other.peer_;
    other.fd_ = -1;
    other.connected_ = false;
  }
  return *this;
}

UdpSocket::~UdpSocket() { close(); }

void UdpSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  connected_ = false;
}

// Reading SO_ERROR discards a pending ICMP error.
void UdpSocket::clear_error() noexcept {
  int error = 0;
  socklen_t size = sizeof error;
  (void)::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &size);
}

int UdpSocket::connect(Address peer) noexcept {
  const sockaddr_in s = to_sockaddr(peer);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&s), sizeof s) != 0) return errno;
  clear_error();  // an earlier peer's
  connected_ = true;
  peer_ = peer;
  return 0;
}

int UdpSocket::disconnect() noexcept {
  const sockaddr unspec{AF_UNSPEC, {}};
  if (::connect(fd_, &unspec, sizeof unspec) != 0) return errno;
  clear_error();
  connected_ = false;
  return 0;
}

void UdpSocket::set_receive_timeout(std::chrono::microseconds timeout) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000);
  tv.tv_usec = static_cast<suseconds_t>(timeout.count() % 1'000'000);
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) {
    throw UdpError("cannot set the receive timeout of UDP " + to_string(local_) + ": " + errno_text(errno));
  }
}

void UdpSocket::set_receive_buffer(int bytes) {
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes) != 0) {
    throw UdpError("cannot set the receive buffer of UDP " + to_string(local_) + ": " + errno_text(errno));
  }
}

int UdpSocket::receive_buffer() const {
  int bytes = 0;
  socklen_t size = sizeof bytes;
  if (::getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, &size) != 0) {
    throw UdpError("cannot read the receive buffer of UDP " + to_string(local_) + ": " + errno_text(errno));
  }
  return bytes;
}

bool UdpSocket::wait_readable_until(std::int64_t deadline_ns) noexcept {
  pollfd p{fd_, POLLIN, 0};
  for (;;) {
    timespec now{};
    ::clock_gettime(CLOCK_MONOTONIC, &now);
    const std::int64_t left_ns =
        std::max<std::int64_t>(0, deadline_ns - (std::int64_t{now.tv_sec} * 1'000'000'000 + now.tv_nsec));
    const timespec timeout{static_cast<time_t>(left_ns / 1'000'000'000),
                           static_cast<long>(left_ns % 1'000'000'000)};
    const int ready = ::ppoll(&p, 1, &timeout, nullptr);
    if (ready > 0) return true;
    if (ready == 0 || errno != EINTR) return false;
  }
}

RecvResult UdpSocket::receive(std::span<std::uint8_t> buffer) noexcept { return receive_with(buffer, 0); }

RecvResult UdpSocket::try_receive(std::span<std::uint8_t> buffer) noexcept {
  return receive_with(buffer, MSG_DONTWAIT);
}

RecvResult UdpSocket::receive_with(std::span<std::uint8_t> buffer, int flags) noexcept {
  RecvResult r;
  sockaddr_in from{};
  socklen_t length = sizeof from;
  // MSG_TRUNC: Linux returns the datagram's real length, so an oversized datagram is reported, not
  // silently cut into something that might still decode.
  const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), flags | MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&from), &length);
  if (n < 0) {
    const int error = errno;
    if (error == EAGAIN || error == EWOULDBLOCK || error == EINTR) return r;  // no_data
    r.status = RecvStatus::error;
    r.error = error;
    return r;
  }
  r.size = static_cast<std::size_t>(n);
  r.from = from_sockaddr(from);
  r.status = r.size > buffer.size() ? RecvStatus::truncated : RecvStatus::datagram;
  return r;
}

SendResult UdpSocket::send_to(std::span<const std::uint8_t> datagram, Address to) noexcept {
  const sockaddr_in s = to_sockaddr(to);
  const auto send = [&] {
    return ::sendto(fd_, datagram.data(), datagram.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                    reinterpret_cast<const sockaddr*>(&s), sizeof s);
  };
  ssize_t n = send();
  // The pending error was an earlier datagram's, reported and cleared by this failed send.
  if (n < 0 && errno == ECONNREFUSED && connected_) n = send();
  if (n >= 0) return {};
  const int error = errno;
  if (error == EAGAIN || error == EWOULDBLOCK) return {SendStatus::would_block, error};
  return {SendStatus::error, error};
}

}  // namespace cellguard::udp
