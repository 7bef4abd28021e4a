#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/supervisor/control_protocol.hpp"

namespace spdlog {
class logger;
}

// The daemon's control socket: a Unix stream socket served from the supervisor thread with poll(), one
// JSON request per line (control_protocol.hpp). A misbehaving client (malformed or oversized request,
// a client that never reads) costs it its connection, never the daemon.
namespace cellguard::supervisor {

struct ControlServerOptions {
  std::string path = kDefaultSocketPath;
  mode_t mode = 0660;
  mode_t folder_mode = 0750;  // for a parent folder the server has to create
  std::size_t max_request_bytes = kMaxRequestBytes;
  std::size_t max_clients = 16;
  std::chrono::milliseconds client_idle_timeout{10000};
  // Where a replaced stale socket and a failed poll or accept are logged (the daemon's logger); null:
  // spdlog's default logger.
  std::shared_ptr<spdlog::logger> logger;
};

// Set-up failures, with the path and the reason ("another cellguardd is listening on ...").
class ControlServerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ControlServer {
 public:
  // Creates the parent folder if missing, replaces a stale socket file (no one listening), refuses to
  // replace a live socket or a file that is not a socket, binds, sets the mode and listens.
  // Throws ControlServerError.
  ControlServer(ControlServerOptions options, ControlHandlers handlers);
  // Closes every connection and removes the socket file if it is still the one this server created.
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Waits up to `timeout` for connections, requests or room to write replies, and serves what is ready
  // (handlers run here, in the calling thread). Also returns early when `wake_fd` (e.g. a signalfd)
  // becomes readable; returns whether it is. Interrupted waits return false.
  bool poll_once(std::chrono::milliseconds timeout, int wake_fd = -1);

  const std::string& path() const { return options_.path; }
  std::size_t client_count() const { return clients_.size(); }
  std::uint64_t requests_answered() const { return requests_; }
  std::uint64_t requests_refused() const { return refused_; }  // malformed, oversized, unknown, failed

 private:
  struct Client {
    int fd = -1;
    std::string in;
    std::string out;
    std::chrono::steady_clock::time_point last_activity;
    bool closing = false;  // close once `out` is written
  };

  void accept_clients();
  void read_from(Client& client);
  void answer_lines(Client& client);
  void write_to(Client& client);
  void drop(std::size_t index);

  ControlServerOptions options_;
  ControlHandlers handlers_;
  std::shared_ptr<spdlog::logger> log_;
  int listen_fd_ = -1;
  dev_t socket_device_ = 0;
  ino_t socket_inode_ = 0;
  std::vector<Client> clients_;
  std::uint64_t requests_ = 0;
  std::uint64_t refused_ = 0;
};

}  // namespace cellguard::supervisor
