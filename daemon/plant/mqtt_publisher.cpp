#include "daemon/plant/mqtt_publisher.hpp"

#include <mosquitto.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "daemon/supervisor/status_json.hpp"

namespace cellguard::plant {
namespace {

// libmosquitto wants mosquitto_lib_init() once per process before any client.
void init_library_once() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });
}

}  // namespace

struct MqttPublisher::Impl {
  MqttSettings settings;
  mosquitto* client = nullptr;
  std::thread network;
  std::atomic<bool> stop{false};
  std::atomic<bool> connected{false};
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> dropped{0};

  static constexpr int kMaxRetryDelayS = 30;

  std::string topic(const char* name) const { return settings.topic_prefix + "/" + name; }

  void send(const char* name, const nlohmann::json& value) {
    const std::string payload = value.dump();
    const std::string t = topic(name);
    if (mosquitto_publish(client, nullptr, t.c_str(), static_cast<int>(payload.size()), payload.data(),
                          settings.qos, true) == MOSQ_ERR_SUCCESS) {
      ++published;
    }
  }

  // The network thread: connects (again) with a back-off of 1 s doubling to 30 s, and runs the client.
  // Every call here returns within about 0.1 s, so the destructor's stop is seen promptly.
  void run() {
    using Clock = std::chrono::steady_clock;
    auto next_attempt = Clock::now();
    int delay_s = 1;
    bool need_connect = true;
    while (!stop.load()) {
      if (need_connect) {
        if (Clock::now() < next_attempt) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          continue;
        }
        if (mosquitto_connect_async(client, settings.host.c_str(), settings.port, settings.keepalive_s) !=
            MOSQ_ERR_SUCCESS) {
          next_attempt = Clock::now() + std::chrono::seconds(delay_s);
          delay_s = std::min(2 * delay_s, kMaxRetryDelayS);
          continue;
        }
        need_connect = false;
      }
      if (mosquitto_loop(client, 100, 1) != MOSQ_ERR_SUCCESS) {
        connected = false;
        need_connect = true;
        next_attempt = Clock::now() + std::chrono::seconds(delay_s);
        delay_s = std::min(2 * delay_s, kMaxRetryDelayS);
      } else if (connected) {
        delay_s = 1;
      }
    }
  }
};

MqttPublisher::MqttPublisher(const MqttSettings& settings) : impl_(std::make_unique<Impl>()) {
  if (settings.topic_prefix.empty() || settings.topic_prefix.find_first_of("+#") != std::string::npos) {
    throw PlantError("mqtt: topic_prefix must be a topic without wildcards");
  }
  if (settings.qos < 0 || settings.qos > 2) throw PlantError("mqtt: qos must be 0, 1 or 2");
  if (settings.host.empty()) throw PlantError("mqtt: host must be set");
  impl_->settings = settings;
  init_library_once();
  impl_->client = mosquitto_new(settings.client_id.c_str(), true, impl_.get());
  if (impl_->client == nullptr) throw PlantError("mqtt: cannot create the client");
  // publish() runs on the supervisor thread while the network thread runs the client.
  mosquitto_threaded_set(impl_->client, true);
  mosquitto_connect_callback_set(
      impl_->client, [](mosquitto*, void* self, int rc) { static_cast<Impl*>(self)->connected = rc == 0; });
  mosquitto_disconnect_callback_set(
      impl_->client, [](mosquitto*, void* self, int) { static_cast<Impl*>(self)->connected = false; });
  // The broker tells subscribers when the daemon is gone without saying so.
  const std::string will = R"({"state":"offline"})";
  const std::string state_topic = impl_->topic("state");
  mosquitto_will_set(impl_->client, state_topic.c_str(), static_cast<int>(will.size()), will.data(),
                     settings.qos, true);
  impl_->network = std::thread([this] { impl_->run(); });
}

MqttPublisher::~MqttPublisher() {
  if (impl_->connected) {
    impl_->send("state", {{"state", "offline"}});
    // Give the network thread a moment to hand it over before the goodbye.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  impl_->stop = true;
  impl_->network.join();
  mosquitto_disconnect(impl_->client);
  (void)mosquitto_loop(impl_->client, 100, 1);
  mosquitto_destroy(impl_->client);
}

void MqttPublisher::publish(const supervisor::DaemonStatus& status) {
  if (!impl_->connected) {
    ++impl_->dropped;
    return;
  }
  const nlohmann::json j = supervisor::status_to_json(status);
  impl_->send("state", {{"state", j["state"]},
                        {"detail", j["state_detail"]},
                        {"pid", j["pid"]},
                        {"uptime_s", j["uptime_s"]},
                        {"version", j["version"]}});
  impl_->send("danger", j["danger"]);
  const bool stopped = status.danger_level == "stop";
  impl_->send("stops",
              {{"stopped", stopped},
               {"reason", stopped ? status.override_reason : std::string("none")},
               {"link_fault", status.link.fault},
               {"daemon_fault", status.state == supervisor::DaemonState::fault ? status.state_detail : ""}});
  impl_->send("link", j["link"]);
  impl_->send("threads", j["threads"]);
}

bool MqttPublisher::connected() const noexcept { return impl_->connected; }
std::uint64_t MqttPublisher::messages_published() const noexcept { return impl_->published; }
std::uint64_t MqttPublisher::updates_dropped() const noexcept { return impl_->dropped; }

}  // namespace cellguard::plant
