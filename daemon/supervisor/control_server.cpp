#include "daemon/supervisor/control_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

namespace cellguard::supervisor {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string errno_text(int error) { return std::strerror(error); }

sockaddr_un address_of(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof address.sun_path) {
    throw ControlServerError("control socket path '" + path + "' must have 1 to " +
                             std::to_string(sizeof address.sun_path - 1) + " bytes");
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

// Whether some process accepts connections on the socket file at `path`.
bool someone_listens(const sockaddr_un& address, const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) throw ControlServerError("control socket: socket(): " + errno_text(errno));
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  const int error = errno;
  ::close(fd);
  if (rc == 0 || error == EAGAIN || error == EINPROGRESS) return true;  // EAGAIN: listening, backlog full
  if (error == ECONNREFUSED) return false;
  throw ControlServerError("cannot check the existing socket " + path + ": " + errno_text(error));
}

void prepare_folder(const std::string& path, mode_t folder_mode) {
  const fs::path folder = fs::path(path).parent_path();
  if (folder.empty()) return;
  std::error_code ec;
  if (fs::is_directory(folder, ec)) return;
  if (!fs::create_directories(folder, ec) && ec) {
    throw ControlServerError("cannot create the folder " + folder.string() +
                             " for the control socket: " + ec.message());
  }
  if (::chmod(folder.c_str(), folder_mode) != 0) {
    throw ControlServerError("cannot set the mode of " + folder.string() + ": " + errno_text(errno));
  }
}

void remove_stale_socket(const sockaddr_un& address, const std::string& path, spdlog::logger& log) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw ControlServerError("cannot inspect " + path + ": " + errno_text(errno));
  }
  if (!S_ISSOCK(st.st_mode)) {
    throw ControlServerError(path + " exists and is not a socket; refusing to replace it");
  }
  if (someone_listens(address, path)) {
    throw ControlServerError("another daemon is listening on " + path + " (is cellguardd already running?)");
  }
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    throw ControlServerError("cannot remove the stale socket " + path + ": " + errno_text(errno));
  }
  log.info("control socket: removed the stale socket file {}", path);
}

}  // namespace

ControlServer::ControlServer(ControlServerOptions options, ControlHandlers handlers)
    : options_(std::move(options)),
      handlers_(std::move(handlers)),
      log_(options_.logger != nullptr ? options_.logger : spdlog::default_logger()) {
  const sockaddr_un address = address_of(options_.path);
  prepare_folder(options_.path, options_.folder_mode);
  remove_stale_socket(address, options_.path, *log_);

  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw ControlServerError("control socket: socket(): " + errno_text(errno));
  const auto fail = [&](const std::string& what, int error) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw ControlServerError("control socket " + options_.path + ": " + what + ": " + errno_text(error));
  };
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0)
    fail("bind", errno);
  struct stat st {};
  if (::chmod(options_.path.c_str(), options_.mode) != 0 || ::stat(options_.path.c_str(), &st) != 0) {
    const int error = errno;
    ::unlink(options_.path.c_str());
    fail("chmod", error);
  }
  socket_device_ = st.st_dev;
  socket_inode_ = st.st_ino;
  if (::listen(listen_fd_, 16) != 0) {
    const int error = errno;
    ::unlink(options_.path.c_str());
    fail("listen", error);
  }
}

ControlServer::~ControlServer() {
  for (Client& c : clients_) ::close(c.fd);
  if (listen_fd_ >= 0) ::close(listen_fd_);
  struct stat st {};
  // Only our own file: a second daemon may have replaced it after we stopped listening.
  if (::stat(options_.path.c_str(), &st) == 0 && st.st_dev == socket_device_ && st.st_ino == socket_inode_) {
    ::unlink(options_.path.c_str());
  }
}

bool ControlServer::poll_once(std::chrono::milliseconds timeout, int wake_fd) {
  std::vector<pollfd> fds;
  fds.reserve(clients_.size() + 2);
  fds.push_back({listen_fd_, POLLIN, 0});
  fds.push_back({wake_fd, POLLIN, 0});  // a negative fd is ignored by poll()
  for (const Client& c : clients_) {
    fds.push_back({c.fd, static_cast<short>((c.closing ? 0 : POLLIN) | (c.out.empty() ? 0 : POLLOUT)), 0});
  }
  const int ready =
      ::poll(fds.data(), fds.size(), static_cast<int>(std::max<std::int64_t>(0, timeout.count())));
  if (ready < 0) {
    if (errno != EINTR) log_->warn("control socket: poll: {}", errno_text(errno));
    return false;
  }

  const auto now = Clock::now();
  // Clients first: the indices of fds match clients_ only until accept_clients() adds more.
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    Client& c = clients_[i];
    const short events = fds[i + 2].revents;
    if (events & (POLLIN | POLLHUP | POLLERR)) {
      c.last_activity = now;
      if (!c.closing) read_from(c);
      if (events & (POLLHUP | POLLERR) && !c.closing) c.closing = true;
    }
    if (!c.out.empty() && (events & POLLOUT)) {
      c.last_activity = now;
      write_to(c);
    }
    if (now - c.last_activity > options_.client_idle_timeout) {
      c.closing = true;
      c.out.clear();  // a client that does not read its reply loses it
    }
  }
  for (std::size_t i = clients_.size(); i-- > 0;) {
    if (clients_[i].closing && clients_[i].out.empty()) drop(i);
  }
  if (fds[0].revents & POLLIN) accept_clients();
  return wake_fd >= 0 && (fds[1].revents & (POLLIN | POLLHUP | POLLERR));
}

void ControlServer::accept_clients() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
        log_->warn("control socket: accept: {}", errno_text(errno));
      return;
    }
    Client c;
    c.fd = fd;
    c.last_activity = Clock::now();
    if (clients_.size() >= options_.max_clients) {
      ++refused_;
      c.out = error_reply("too many clients") + "\n";
      c.closing = true;
      write_to(c);
      if (!c.out.empty()) {
        // Its socket buffer is empty, so this does not happen; never wait for it.
        c.out.clear();
      }
      ::close(fd);
      continue;
    }
    clients_.push_back(std::move(c));
  }
}

void ControlServer::read_from(Client& c) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::recv(c.fd, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n > 0) {
      c.in.append(buffer, static_cast<std::size_t>(n));
      answer_lines(c);
      if (c.closing) return;
      continue;
    }
    if (n == 0) {
      // End of the client's requests: a last line without its newline still counts.
      if (!c.in.empty()) {
        c.in.push_back('\n');
        answer_lines(c);
      }
      c.closing = true;
      return;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      c.closing = true;
      c.out.clear();
    }
    return;
  }
}

void ControlServer::answer_lines(Client& c) {
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = c.in.find('\n', start);
    if (end == std::string::npos) break;
    std::string_view line(c.in.data() + start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    start = end + 1;
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    if (line.size() > options_.max_request_bytes) {
      ++refused_;
      c.out +=
          error_reply("request longer than " + std::to_string(options_.max_request_bytes) + " bytes") + "\n";
      c.closing = true;
      c.in.clear();
      write_to(c);
      return;
    }
    bool refused = false;
    std::string reply = answer_request(line, handlers_, &refused);
    if (refused) ++refused_;
    ++requests_;
    c.out += reply;
    c.out += '\n';
  }
  c.in.erase(0, start);
  if (c.in.size() > options_.max_request_bytes) {
    // No newline in sight: refuse before buffering more.
    ++refused_;
    c.out +=
        error_reply("request longer than " + std::to_string(options_.max_request_bytes) + " bytes") + "\n";
    c.closing = true;
    c.in.clear();
  }
  write_to(c);
}

void ControlServer::write_to(Client& c) {
  while (!c.out.empty()) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      c.out.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    c.out.clear();  // the peer is gone
    c.closing = true;
    return;
  }
}

void ControlServer::drop(std::size_t index) {
  // Unread bytes at close would reset the connection, and the client could lose the reply it has not yet
  // read: discard what is waiting (bounded) first.
  char sink[4096];
  for (int i = 0; i < 16 && ::recv(clients_[index].fd, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
  }
  ::close(clients_[index].fd);
  clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(index));
}

}  // namespace cellguard::supervisor
