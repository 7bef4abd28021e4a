#pragma once
// Shared by the supervisor tests: a temporary folder, a control server on its own thread, raw socket I/O.

#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "daemon/supervisor/control_server.hpp"

namespace cellguard::supervisor::testing {

// A fresh folder under /tmp (short paths: a socket path has at most 107 bytes), removed at the end.
class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/cg-sup-XXXXXX";
    const char* made = ::mkdtemp(pattern);
    path_ = made ? made : "";
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Serves a ControlServer from a thread until destroyed.
class ServerThread {
 public:
  ServerThread(ControlServerOptions options, ControlHandlers handlers)
      : server_(std::make_unique<ControlServer>(std::move(options), std::move(handlers))), thread_([this] {
          while (!stop_.load()) server_->poll_once(std::chrono::milliseconds(20));
        }) {}
  ~ServerThread() {
    stop_.store(true);
    thread_.join();
  }
  ControlServer& server() { return *server_; }

 private:
  std::unique_ptr<ControlServer> server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Connects to a Unix stream socket; -1 on failure.
inline int connect_to(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Sends `bytes` (errors ignored: the server may close early) and reads until a newline or the end.
inline std::string send_and_read(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string reply;
  char c = 0;
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 10000) <= 0) break;  // a guard against hanging, not a timing assertion
    if (::recv(fd, &c, 1, 0) != 1 || c == '\n') break;
    reply.push_back(c);
  }
  return reply;
}

// Whether the server closed the connection (reads the end of the stream).
inline bool closed_by_peer(int fd) {
  char c = 0;
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, 10000) <= 0) return false;
  return ::recv(fd, &c, 1, 0) <= 0;
}

}  // namespace cellguard::supervisor::testing
