#pragma once
// The cell's state for the plant over MQTT (libmosquitto): retained JSON topics under a prefix, published
// by the supervisor once a second, sent by libmosquitto's own network thread, never by a real-time thread.
//
//   <prefix>/state    {"state", "detail", "pid", "uptime_s", "version"}; "offline" as the broker's last will
//   <prefix>/danger   {"level", "cdf_n", "cdf_n_spot", "m", "f", "override_reason", "override_spot"}
//   <prefix>/stops    {"stopped", "reason", "link_fault", "daemon_fault"}: why the robot stands, if it does
//   <prefix>/link     {"protocol", "state", "fault", "quality", "success_rate", "rtt_mean_s", ...}
//   <prefix>/threads  [{"name", "cycles", "wakeup_latency", "compute", "overruns", ...}]
//
// The schema of each object is that of `cellguard status --json` (docs/plant.md). A broker that is down or
// goes away is reconnected to in the background; what is published meanwhile is dropped, not queued.

#include <cstdint>
#include <memory>
#include <string>

#include "daemon/plant/metrics_server.hpp"  // PlantError
#include "daemon/supervisor/daemon_status.hpp"

namespace cellguard::plant {

struct MqttSettings {
  std::string host = "127.0.0.1";
  std::uint16_t port = 1883;
  std::string topic_prefix = "cellguard";
  std::string client_id = "cellguardd";
  int keepalive_s = 30;
  int qos = 1;
};

class MqttPublisher {
 public:
  // Starts connecting (in the background) and returns. Throws PlantError for unusable settings.
  explicit MqttPublisher(const MqttSettings& settings);
  ~MqttPublisher();  // publishes state "offline", disconnects, stops the network thread
  MqttPublisher(const MqttPublisher&) = delete;
  MqttPublisher& operator=(const MqttPublisher&) = delete;

  // Every topic, retained. Does nothing while disconnected (counted).
  void publish(const supervisor::DaemonStatus& status);

  [[nodiscard]] bool connected() const noexcept;
  [[nodiscard]] std::uint64_t messages_published() const noexcept;
  [[nodiscard]] std::uint64_t updates_dropped() const noexcept;  // publish() calls while disconnected

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellguard::plant
