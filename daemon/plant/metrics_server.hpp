#pragma once
// Prometheus text metrics on a local HTTP port: GET /metrics answers the latest text the supervisor
// published (once a second), from a thread of its own, never touching the real-time threads. Every
// connection is answered once and closed; a client that sends nothing for 5 s is dropped.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace cellguard::plant {

class PlantError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MetricsServer {
 public:
  // Binds address:port (port 0: any free one, see port()) and starts serving. Throws PlantError.
  MetricsServer(const std::string& address, std::uint16_t port);
  ~MetricsServer();  // stops serving and joins its thread
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

  [[nodiscard]] std::uint16_t port() const noexcept;
  // The body of the next answers.
  void publish(std::string metrics_text);
  [[nodiscard]] std::uint64_t requests_served() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellguard::plant
