// The MQTT publisher against a real broker (mosquitto, started by the test on a free port) and a real
// client (mosquitto_sub): retained JSON topics, the last will, a broker that comes up late.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "daemon/plant/mqtt_publisher.hpp"
#include "tests/supervisor/sample_status.hpp"
#include "tests/support/run_command.hpp"

namespace cellguard::plant {
namespace {

using cellguard::testing::run_shell;

std::uint16_t free_tcp_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(s);
  return ntohs(a.sin_port);
}

bool accepts_connections(std::uint16_t port) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(s);
  return ok;
}

template <class Condition>
bool wait_for(Condition condition, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// A mosquitto broker on 127.0.0.1:port, ended with the test (and with this process, should it die).
class Broker {
 public:
  explicit Broker(std::uint16_t port) : port_(port) {
    char folder[] = "/tmp/cg-mqtt-XXXXXX";
    folder_ = ::mkdtemp(folder);
    const std::string config = folder_ + "/mosquitto.conf";
    std::ofstream(config) << "listener " << port << " 127.0.0.1\nallow_anonymous true\npersistence false\n";
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      ::execl("/usr/sbin/mosquitto", "mosquitto", "-c", config.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~Broker() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
    std::system(("rm -rf " + folder_).c_str());
  }
  Broker(const Broker&) = delete;
  Broker& operator=(const Broker&) = delete;
  bool up() const {
    return wait_for([this] { return accepts_connections(port_); }, std::chrono::seconds(5));
  }

 private:
  std::uint16_t port_;
  std::string folder_;
  pid_t pid_ = -1;
};

// The retained messages under `prefix`, topic -> JSON, as a subscriber that connects now receives them.
std::map<std::string, nlohmann::json> retained(std::uint16_t port, const std::string& prefix, int count) {
  const cellguard::testing::CommandResult r =
      run_shell("mosquitto_sub -h 127.0.0.1 -p " + std::to_string(port) + " -t '" + prefix +
                "/#' -v -W 5 -C " + std::to_string(count) + " 2>&1");
  std::map<std::string, nlohmann::json> topics;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t space = line.find(' ');
    if (space == std::string::npos) continue;
    topics[line.substr(0, space)] = nlohmann::json::parse(line.substr(space + 1), nullptr, false);
  }
  return topics;
}

MqttSettings settings_for(std::uint16_t port) {
  MqttSettings s;
  s.port = port;
  s.topic_prefix = "cg-test/cell-1";
  s.client_id = "cellguardd-test-" + std::to_string(::getpid());
  return s;
}

TEST(MqttPublisher, PublishesRetainedTopicsAndLeavesOfflineWhenItEnds) {
  const std::uint16_t port = free_tcp_port();
  Broker broker(port);
  ASSERT_TRUE(broker.up()) << "mosquitto did not come up on port " << port;
  {
    MqttPublisher publisher(settings_for(port));
    ASSERT_TRUE(wait_for([&] { return publisher.connected(); }, std::chrono::seconds(5)));
    publisher.publish(supervisor::testing::sample_status());
    ASSERT_TRUE(wait_for([&] { return publisher.messages_published() >= 5; }, std::chrono::seconds(2)));
    // Retained: a subscriber that comes afterwards still gets every topic at once.
    const auto topics = retained(port, "cg-test/cell-1", 5);
    ASSERT_EQ(topics.size(), 5u);
    EXPECT_EQ(topics.at("cg-test/cell-1/state").at("state"), "running");
    EXPECT_EQ(topics.at("cg-test/cell-1/danger").at("level"), "medium");
    EXPECT_DOUBLE_EQ(topics.at("cg-test/cell-1/danger").at("cdf_n").get<double>(), 9.25);
    EXPECT_EQ(topics.at("cg-test/cell-1/stops").at("stopped"), false);
    EXPECT_EQ(topics.at("cg-test/cell-1/link").at("state"), "commanding");
    EXPECT_EQ(topics.at("cg-test/cell-1/threads").size(), 2u);
  }
  const auto after = retained(port, "cg-test/cell-1/state", 1);
  ASSERT_EQ(after.count("cg-test/cell-1/state"), 1u);
  EXPECT_EQ(after.at("cg-test/cell-1/state").at("state"), "offline");
}

TEST(MqttPublisher, ABrokerThatComesUpLaterIsConnectedToAndNothingIsQueuedMeanwhile) {
  const std::uint16_t port = free_tcp_port();
  MqttPublisher publisher(settings_for(port));
  publisher.publish(supervisor::testing::sample_status());
  EXPECT_FALSE(publisher.connected());
  EXPECT_EQ(publisher.updates_dropped(), 1u);
  Broker broker(port);
  ASSERT_TRUE(broker.up());
  ASSERT_TRUE(wait_for([&] { return publisher.connected(); }, std::chrono::seconds(8)))
      << "no reconnect within the back-off";
  publisher.publish(supervisor::testing::sample_status());
  EXPECT_EQ(retained(port, "cg-test/cell-1/danger", 1).at("cg-test/cell-1/danger").at("level"), "medium");
}

TEST(MqttPublisher, RefusesAWildcardPrefix) {
  MqttSettings s = settings_for(1883);
  s.topic_prefix = "plant/#";
  EXPECT_THROW(MqttPublisher{s}, PlantError);
}

}  // namespace
}  // namespace cellguard::plant
