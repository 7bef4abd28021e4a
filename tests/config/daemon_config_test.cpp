#include "daemon/config/daemon_config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include "daemon/config/cell_config.hpp"
#include "daemon/config/yaml_reader.hpp"

namespace cellguard::config {
namespace {

namespace fs = std::filesystem;

const std::string kConfigDir = std::string(CELLGUARD_SOURCE_DIR) + "/config";

// Sets an environment variable for one test and restores it afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// Writes small configuration files into a temporary folder.
class DaemonConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellguard-daemon-config-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text, const std::string& name = "daemon.yaml") {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  // The message of loading `text`, "" when it loads.
  std::string error_of(const std::string& text) {
    const std::string path = write(text);
    try {
      load_daemon_config(path);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  // Expects the load to fail with "<file>:<line>: <key>: ..." and the message to contain `why`.
  void expect_error(const std::string& text, int line, const std::string& key, const std::string& why) {
    const std::string message = error_of(text);
    const std::string where =
        (dir_ / "daemon.yaml").string() + ":" + std::to_string(line) + ": " + key + ": ";
    EXPECT_EQ(message.rfind(where, 0), 0u) << "message: " << message << "\nexpected start: " << where;
    EXPECT_NE(message.find(why), std::string::npos) << "message: " << message << "\nexpected: " << why;
  }

  fs::path dir_;
};

TEST_F(DaemonConfigFile, DefaultsWithoutADaemonSection) {
  const ScopedEnv logs("LOGS_DIRECTORY", nullptr);
  const DaemonConfig config = load_daemon_config(write("robot: {}\n"));

  EXPECT_EQ(config.threads.link.priority, 80);
  EXPECT_EQ(config.threads.control.priority, 75);
  EXPECT_EQ(config.threads.sensor.priority, 70);
  EXPECT_EQ(config.threads.recorder.priority, 0);
  EXPECT_EQ(config.threads.control.cpu, -1);
  EXPECT_EQ(config.threads.control.stack_size, 256u * 1024u);
  EXPECT_TRUE(config.allow_degraded);  // simulated source
  EXPECT_TRUE(config.lock_memory);

  EXPECT_EQ(config.link.protocol, LinkProtocol::orca);
  EXPECT_EQ(config.link.bind_address, "127.0.0.1");
  EXPECT_EQ(config.link.bind_port, 6510);
  EXPECT_EQ(config.link.peer_address, "127.0.0.1");
  EXPECT_EQ(config.link.peer_port, 0);
  EXPECT_DOUBLE_EQ(config.link.comm_timeout, 0.020);
  EXPECT_EQ(config.link.timeout_periods(), 5);
  EXPECT_EQ(config.link.max_bad_in_a_row, 3);
  EXPECT_EQ(config.link.max_late_answers, 3);

  EXPECT_EQ(config.daq.source, DaqSource::simulated);
  EXPECT_EQ(config.daq.device, "/dev/comedi0");
  ASSERT_EQ(config.daq.channels.size(), 20u);
  for (unsigned i = 0; i < 20; ++i) EXPECT_EQ(config.daq.channels[i], i);
  EXPECT_DOUBLE_EQ(config.daq.sample_period, 0.004);
  EXPECT_DOUBLE_EQ(config.daq.lost_after, 0.5);
  EXPECT_EQ(config.daq.range_index, -1);
  EXPECT_TRUE(config.daq.scenario.empty());

  EXPECT_EQ(config.control_socket.path, "/run/cellguard/cellguard.sock");
  EXPECT_EQ(config.control_socket.mode, 0660u);
  EXPECT_EQ(config.recorder.folder, (fs::current_path() / "cellguard-logs").string());
  EXPECT_TRUE(config.watchdog.enabled);
}

TEST_F(DaemonConfigFile, LogFolderDefaultsToSystemdsLogsDirectory) {
  const ScopedEnv logs("LOGS_DIRECTORY", "/var/log/cellguard");
  EXPECT_EQ(load_daemon_config(write("daemon: {}\n")).recorder.folder, "/var/log/cellguard");
  // A folder in the file wins, relative to the file.
  const DaemonConfig config = load_daemon_config(write("daemon:\n  recorder:\n    folder: logs\n"));
  EXPECT_EQ(config.recorder.folder, (dir_ / "logs").string());
}

TEST_F(DaemonConfigFile, ProtocolAndSourceChangeTheirDependentDefaults) {
  const DaemonConfig egm = load_daemon_config(write("daemon:\n  link: {protocol: egm}\n"));
  EXPECT_EQ(egm.link.protocol, LinkProtocol::egm);
  EXPECT_EQ(egm.link.bind_port, 6511);
  const DaemonConfig port = load_daemon_config(write("daemon:\n  link: {protocol: egm, bind_port: 7000}\n"));
  EXPECT_EQ(port.link.bind_port, 7000);
  EXPECT_DOUBLE_EQ(egm.link.speed_filter, 0.008);
  EXPECT_TRUE(egm.link.send_speed_ref);
  const DaemonConfig tuned = load_daemon_config(
      write("daemon:\n  link: {protocol: egm, speed_filter: 0.02, send_speed_ref: false}\n"));
  EXPECT_DOUBLE_EQ(tuned.link.speed_filter, 0.02);
  EXPECT_FALSE(tuned.link.send_speed_ref);

  // The plant interfaces are off unless enabled.
  EXPECT_FALSE(egm.metrics.enabled);
  EXPECT_FALSE(egm.mqtt.enabled);
  const DaemonConfig plant =
      load_daemon_config(write("daemon:\n  metrics: {enabled: true, port: 9100}\n  mqtt: {enabled: true, "
                               "host: broker.plant, qos: 0}\n"));
  EXPECT_TRUE(plant.metrics.enabled);
  EXPECT_EQ(plant.metrics.port, 9100);
  EXPECT_EQ(plant.mqtt.host, "broker.plant");
  EXPECT_EQ(plant.mqtt.qos, 0);
  EXPECT_EQ(plant.mqtt.topic_prefix, "cellguard");

  // The real board refuses to run without real-time privileges unless told otherwise.
  EXPECT_FALSE(load_daemon_config(write("daemon:\n  daq: {source: comedi}\n")).allow_degraded);
  EXPECT_TRUE(
      load_daemon_config(write("daemon:\n  allow_degraded: true\n  daq: {source: comedi}\n")).allow_degraded);
}

TEST_F(DaemonConfigFile, ReadsSizesModesRangesAndFiles) {
  write("{}\n", "scan.log");
  write("{}\n", "people.yaml");
  const DaemonConfig config = load_daemon_config(
      write("daemon:\n"
            "  threads:\n"
            "    control: {priority: 90, cpu: 3, stack_size: 1MiB}\n"
            "    recorder: {cpu: 0, stack_size: 131072}\n"
            "  link: {comm_timeout: 0.05, max_late_answers: 5}\n"
            "  daq: {source: simulated, range: 10, aref: diff, channels: [5, 3], scenario: people.yaml}\n"
            "  control_socket: {path: sock/cg.sock, mode: 0o640}\n"
            "  recorder: {max_file_size: 2GiB, ring_capacity: 1024, files_kept: 3}\n"
            "  watchdog: {enabled: false}\n"));
  EXPECT_EQ(config.threads.control.priority, 90);
  EXPECT_EQ(config.threads.control.cpu, 3);
  EXPECT_EQ(config.threads.control.stack_size, 1024u * 1024u);
  EXPECT_EQ(config.threads.recorder.stack_size, 131072u);
  EXPECT_EQ(config.link.timeout_periods(), 13);  // 12.5 periods, rounded up
  EXPECT_EQ(config.link.max_late_answers, 5);
  EXPECT_EQ(config.daq.range_index, 10);
  EXPECT_EQ(config.daq.aref, DaqAref::diff);
  EXPECT_EQ(config.daq.channels, (std::vector<unsigned>{5, 3}));
  EXPECT_EQ(config.daq.scenario, (dir_ / "people.yaml").string());
  EXPECT_EQ(config.control_socket.path, (dir_ / "sock/cg.sock").string());
  EXPECT_EQ(config.control_socket.mode, 0640u);
  EXPECT_EQ(config.recorder.max_file_size, 2ULL * 1024 * 1024 * 1024);
  EXPECT_EQ(config.recorder.ring_capacity, 1024u);
  EXPECT_EQ(config.recorder.files_kept, 3);
  EXPECT_EQ(config.recorder.compression_level, 3);  // zstd unless told otherwise
  EXPECT_FALSE(config.watchdog.enabled);
  EXPECT_EQ(
      load_daemon_config(write("daemon:\n  recorder: {compression: none}\n")).recorder.compression_level, 0);
  EXPECT_EQ(load_daemon_config(write("daemon:\n  recorder: {compression: zstd, compression_level: 9}\n"))
                .recorder.compression_level,
            9);

  const DaemonConfig replay =
      load_daemon_config(write("daemon:\n  daq: {source: replay, replay_file: scan.log}\n"));
  EXPECT_EQ(replay.daq.source, DaqSource::replay);
  EXPECT_EQ(replay.daq.replay_file, (dir_ / "scan.log").string());
}

TEST_F(DaemonConfigFile, ErrorsNameFileLineAndKey) {
  expect_error("daemon:\n  threads:\n    control: {priority: 0}\n", 3, "daemon.threads.control.priority",
               "out of range [1, 99]");
  expect_error("daemon:\n  threads:\n    sensor:\n      cpu: -2\n", 4, "daemon.threads.sensor.cpu",
               "out of range [-1, 1023]");
  expect_error("daemon:\n  threads:\n    recorder: {priority: 10}\n", 3, "daemon.threads.recorder.priority",
               "unknown key");
  expect_error("daemon:\n  threads:\n    link: {stack_size: 4KiB}\n", 3, "daemon.threads.link.stack_size",
               "out of range");
  expect_error("daemon:\n  threads:\n    link: {stack_size: 1.5MB}\n", 3, "daemon.threads.link.stack_size",
               "is not a size");
  expect_error("daemon:\n  realtime: true\n", 2, "daemon.realtime", "unknown key");
  expect_error("daemon:\n  allow_degraded: maybe\n", 2, "daemon.allow_degraded", "true or false");
  expect_error("daemon:\n  link:\n    protocol: rsi\n", 3, "daemon.link.protocol", "not a protocol");
  expect_error("daemon:\n  mqtt:\n    topic_prefix: plant/#\n", 3, "daemon.mqtt.topic_prefix", "wildcards");
  expect_error("daemon:\n  metrics:\n    address: localhost\n", 3, "daemon.metrics.address", "not an IPv4");
  expect_error("daemon:\n  link:\n    speed_filter: 0.01\n", 3, "daemon.link.speed_filter",
               "only the egm protocol uses speed_filter");
  expect_error("daemon:\n  link:\n    protocol: egm\n    speed_filter: 2\n", 4, "daemon.link.speed_filter",
               "out of range");
  expect_error("daemon:\n  link:\n    peer_address: irc5.local\n", 3, "daemon.link.peer_address",
               "not an IPv4 address");
  expect_error("daemon:\n  link:\n    bind_port: 0\n", 3, "daemon.link.bind_port", "out of range [1, 65535]");
  expect_error("daemon:\n  link:\n    comm_timeout: 0.004\n", 3, "daemon.link.comm_timeout",
               "at least 2 periods");
  // A key that never had an effect is refused with the reason, not as a typo.
  expect_error("daemon:\n  link:\n    comm_timeout: 0.012\n    hold_periods: 2\n", 4,
               "daemon.link.hold_periods", "hold_periods was removed");
  expect_error("daemon:\n  link:\n    max_bad_in_a_row: 0\n", 3, "daemon.link.max_bad_in_a_row",
               "out of range");
  expect_error("daemon:\n  link:\n    max_late_answers: 0\n", 3, "daemon.link.max_late_answers",
               "out of range");
  expect_error("daemon:\n  daq:\n    source: nidaq\n", 3, "daemon.daq.source", "not a DAQ source");
  expect_error("daemon:\n  daq:\n    source: replay\n", 3, "daemon.daq.source", "needs replay_file");
  expect_error("daemon:\n  daq:\n    device: comedi0\n", 3, "daemon.daq.device", "absolute path");
  expect_error("daemon:\n  daq:\n    channels: [0, 1, 1]\n", 3, "daemon.daq.channels[2]", "listed twice");
  expect_error("daemon:\n  daq:\n    channels: [64]\n", 3, "daemon.daq.channels[0]", "out of range [0, 63]");
  expect_error("daemon:\n  daq:\n    range: [3, 0]\n", 3, "daemon.daq.range", "min < max");
  expect_error("daemon:\n  daq:\n    sample_period: 0\n", 3, "daemon.daq.sample_period", "out of range");
  expect_error("daemon:\n  daq:\n    lost_after: 0.001\n", 3, "daemon.daq.lost_after", "out of range");
  expect_error("daemon:\n  daq:\n    scenario: none.yaml\n", 3, "daemon.daq.scenario", "not found");
  expect_error("daemon:\n  daq:\n    source: comedi\n    scenario: none.yaml\n", 4, "daemon.daq.scenario",
               "only the simulated source");
  expect_error("daemon:\n  control_socket:\n    mode: \"0666\"\n", 3, "daemon.control_socket.mode",
               "others must not write");
  expect_error("daemon:\n  control_socket:\n    mode: \"0440\"\n", 3, "daemon.control_socket.mode",
               "owner (the daemon) needs read and write");
  expect_error("daemon:\n  control_socket:\n    mode: rw\n", 3, "daemon.control_socket.mode", "not an octal");
  expect_error("daemon:\n  control_socket:\n    path: /" + std::string(120, 's') + "\n", 3,
               "daemon.control_socket.path", "longer than a socket path");
  expect_error("daemon:\n  recorder:\n    ring_capacity: 1000\n", 3, "daemon.recorder.ring_capacity",
               "power of two");
  expect_error("daemon:\n  recorder:\n    max_file_size: 1KiB\n", 3, "daemon.recorder.max_file_size",
               "out of range");
  expect_error("daemon:\n  recorder:\n    compression: gzip\n", 3, "daemon.recorder.compression",
               "not one of zstd, none");
  expect_error("daemon:\n  recorder:\n    compression: none\n    compression_level: 5\n", 4,
               "daemon.recorder.compression_level", "compression is none");
  expect_error("daemon:\n  recorder:\n    compression_level: 30\n", 3, "daemon.recorder.compression_level",
               "out of range");
  expect_error("daemon:\n  watchdog:\n    interval: 1\n", 3, "daemon.watchdog.interval", "unknown key");
}

// daemon.view (docs/view.md): off by default, on loopback; listen is ADDRESS:PORT.
TEST_F(DaemonConfigFile, ViewSection) {
  const DaemonConfig defaults = load_daemon_config(write("robot: {}\n"));
  EXPECT_FALSE(defaults.view.enabled);
  EXPECT_EQ(defaults.view.address, "127.0.0.1");
  EXPECT_EQ(defaults.view.port, 8765);
  EXPECT_EQ(defaults.view.rate_hz, 25.0);
  EXPECT_EQ(defaults.view.max_clients, 4);
  const DaemonConfig config = load_daemon_config(
      write("daemon:\n  view: {enabled: true, listen: 192.168.125.10:9000, rate_hz: 10, max_clients: 2}\n"));
  EXPECT_TRUE(config.view.enabled);
  EXPECT_EQ(config.view.address, "192.168.125.10");
  EXPECT_EQ(config.view.port, 9000);
  EXPECT_EQ(config.view.rate_hz, 10.0);
  EXPECT_EQ(config.view.max_clients, 2);
  for (const char* listen :
       {"8765", "localhost:8765", "127.0.0.1:", "127.0.0.1:0", "127.0.0.1:70000", "1.2.3:80"}) {
    expect_error(std::string("daemon:\n  view:\n    listen: \"") + listen + "\"\n", 3, "daemon.view.listen",
                 "is not ADDRESS:PORT");
  }
  expect_error("daemon:\n  view:\n    rate_hz: 0\n", 3, "daemon.view.rate_hz", "out of range");
  expect_error("daemon:\n  view:\n    max_clients: 0\n", 3, "daemon.view.max_clients", "out of range");
  expect_error("daemon:\n  view:\n    port: 8765\n", 3, "daemon.view.port", "");
}

TEST(DaemonConfigShipped, SimulatedCellLoads) {
  const std::string path = kConfigDir + "/cellguard.yaml";
  EXPECT_NO_THROW(load_cell_config(path));  // the cell configuration accepts the daemon section
  const DaemonConfig config = load_daemon_config(path);
  EXPECT_EQ(config.daq.source, DaqSource::simulated);
  EXPECT_EQ(config.daq.scenario,
            fs::path(kConfigDir + "/scenarios/pick-and-place.yaml").lexically_normal().string());
  EXPECT_EQ(config.link.peer_address, "127.0.0.1");
  EXPECT_TRUE(config.allow_degraded);
}

// The real cell PC's example loads without the board: the DAQ device is only opened by the daemon.
TEST(DaemonConfigShipped, CellPcExampleLoads) {
  const std::string path = kConfigDir + "/cell-pc.yaml";
  const CellConfig cell = load_cell_config(path);
  const CellConfig simulated = load_cell_config(kConfigDir + "/cellguard.yaml");
  EXPECT_EQ(cell.urdf_path, simulated.urdf_path);  // the same robot; the 20 spots as wired
  EXPECT_EQ(cell.spots_path, fs::path(kConfigDir + "/spots/irb140-20.yaml").lexically_normal().string());
  EXPECT_EQ(cell.cell.spots.spots.size(), 20u);
  EXPECT_EQ(simulated.cell.spots.spots.size(), 22u);

  const DaemonConfig config = load_daemon_config(path);
  EXPECT_EQ(config.daq.source, DaqSource::comedi);
  EXPECT_EQ(config.daq.device, "/dev/comedi0");
  // The real cell's task comes from its own configuration, not from the simulator's scenario.
  EXPECT_EQ(config.task, fs::path(kConfigDir + "/scenarios/pick-and-place.yaml").lexically_normal().string());
  EXPECT_TRUE(config.daq.scenario.empty());
  EXPECT_EQ(config.daq.subdevice, 0);
  ASSERT_EQ(config.daq.channels.size(), 20u);
  EXPECT_EQ(config.daq.channels.back(), 19u);
  EXPECT_EQ(config.link.protocol, LinkProtocol::orca);
  EXPECT_EQ(config.link.peer_address, "192.168.125.1");
  EXPECT_EQ(config.link.bind_address, "0.0.0.0");
  EXPECT_FALSE(config.allow_degraded);
  EXPECT_EQ(config.recorder.folder, "/var/log/cellguard");
  for (const ThreadSettings* thread :
       {&config.threads.sensor, &config.threads.link, &config.threads.control}) {
    EXPECT_GE(thread->priority, 1);
    EXPECT_EQ(thread->cpu, 1);
  }
  // Every spot's channel is scanned.
  for (const auto& spot : cell.cell.spots.spots) {
    bool scanned = false;
    for (unsigned channel : config.daq.channels)
      scanned = scanned || channel == static_cast<unsigned>(spot.channel);
    EXPECT_TRUE(scanned) << "spot " << spot.id << " on channel " << spot.channel;
  }
}

}  // namespace
}  // namespace cellguard::config
