#include "daemon/config/daemon_config.hpp"

#include <arpa/inet.h>
#include <sys/un.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "daemon/config/yaml_reader.hpp"

namespace cellguard::config {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxBoardChannels = 64;  // daq::kBoardChannels: a board's single-ended inputs
constexpr std::uint64_t kKiB = 1024;

fs::path relative_to_file(const std::string& value, const std::string& file) {
  fs::path p(value);
  if (p.is_relative()) p = fs::absolute(fs::path(file).parent_path() / p);
  return p.lexically_normal();
}

std::string existing_file(const YamlNode& node, const std::string& file) {
  const std::string value = node.as_string();
  if (value.empty()) node.fail("must not be empty");
  const fs::path p = relative_to_file(value, file);
  if (!fs::is_regular_file(p)) node.fail("file '" + p.string() + "' not found");
  return p.string();
}

// A size in bytes: an integer, or a number with the suffix KiB, MiB or GiB ("64MiB").
std::uint64_t read_size(const YamlNode& node, std::uint64_t lo, std::uint64_t hi) {
  const std::string text = node.as_string();
  std::size_t used = 0;
  double number = 0.0;
  try {
    number = std::stod(text, &used);
  } catch (const std::exception&) {
    node.fail("'" + text + "' is not a size (bytes, or a number with KiB, MiB or GiB)");
  }
  std::string suffix = text.substr(used);
  while (!suffix.empty() && suffix.front() == ' ') suffix.erase(0, 1);
  double scale = 1.0;
  if (suffix == "KiB") {
    scale = static_cast<double>(kKiB);
  } else if (suffix == "MiB") {
    scale = static_cast<double>(kKiB * kKiB);
  } else if (suffix == "GiB") {
    scale = static_cast<double>(kKiB * kKiB * kKiB);
  } else if (!suffix.empty()) {
    node.fail("'" + text + "' is not a size (bytes, or a number with KiB, MiB or GiB)");
  }
  const double bytes = number * scale;
  if (!std::isfinite(bytes) || bytes != std::floor(bytes))
    node.fail("'" + text + "' is not a whole number of bytes");
  if (bytes < static_cast<double>(lo) || bytes > static_cast<double>(hi)) {
    node.fail(text + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "] bytes");
  }
  return static_cast<std::uint64_t>(bytes);
}

std::string ipv4_address(const YamlNode& node) {
  const std::string text = node.as_string();
  in_addr parsed{};
  if (inet_pton(AF_INET, text.c_str(), &parsed) != 1) node.fail("'" + text + "' is not an IPv4 address");
  return text;
}

// File modes are octal: 0660, "0660" or 0o660.
unsigned file_mode(const YamlNode& node) {
  std::string text = node.as_string();
  if (text.rfind("0o", 0) == 0) text.erase(0, 2);
  if (text.empty() || text.size() > 4 || text.find_first_not_of("01234567") != std::string::npos) {
    node.fail("'" + node.as_string() + "' is not an octal file mode (like 0660)");
  }
  const unsigned mode = static_cast<unsigned>(std::stoul(text, nullptr, 8));
  if (mode > 0777) node.fail("'" + node.as_string() + "': only permission bits (at most 0777)");
  if ((mode & 0600) != 0600)
    node.fail("'" + node.as_string() + "': the owner (the daemon) needs read and write");
  if ((mode & 0002) != 0) {
    node.fail("'" + node.as_string() + "': others must not write (anyone could reload the configuration)");
  }
  return mode;
}

void read_thread(const YamlNode& node, ThreadSettings& thread, bool real_time) {
  if (real_time) {
    node.expect_keys({"priority", "cpu", "stack_size"});
    if (node.has("priority")) thread.priority = node["priority"].as_int_in(1, 99);
  } else {
    // The recorder writes files: it must never compete with the real-time threads.
    node.expect_keys({"cpu", "stack_size"});
  }
  if (node.has("cpu")) thread.cpu = node["cpu"].as_int_in(-1, 1023);
  if (node.has("stack_size")) {
    thread.stack_size = static_cast<std::size_t>(read_size(node["stack_size"], 64 * kKiB, 64 * kKiB * kKiB));
  }
}

void read_threads(const YamlNode& node, ThreadsSettings& threads) {
  node.expect_keys({"sensor", "link", "control", "recorder"});
  if (node.has("sensor")) read_thread(node["sensor"], threads.sensor, true);
  if (node.has("link")) read_thread(node["link"], threads.link, true);
  if (node.has("control")) read_thread(node["control"], threads.control, true);
  if (node.has("recorder")) read_thread(node["recorder"], threads.recorder, false);
}

void read_link(const YamlNode& node, LinkSettings& link) {
  // An earlier key that never had an effect: each answer is made for a state the controller sent, so there
  // is no state to hold a reference over. Named here so that an old file gets the reason, not "unknown key".
  if (node.has("hold_periods")) {
    node["hold_periods"].fail(
        "hold_periods was removed: the daemon answers each state the controller sends, so a missing state "
        "has nothing to hold; comm_timeout bounds the silence (delete the line)");
  }
  node.expect_keys({"protocol", "bind_address", "bind_port", "peer_address", "peer_port", "period",
                    "comm_timeout", "max_bad_in_a_row", "max_late_answers", "speed_filter",
                    "send_speed_ref"});
  if (node.has("protocol")) {
    const std::string protocol = node["protocol"].as_string();
    if (protocol == "orca") {
      link.protocol = LinkProtocol::orca;
    } else if (protocol == "egm") {
      link.protocol = LinkProtocol::egm;
      link.bind_port = 6511;  // the usual EGM port (docs/protocol.md)
    } else {
      node["protocol"].fail("'" + protocol + "' is not a protocol (orca, egm)");
    }
  }
  if (node.has("bind_address")) link.bind_address = ipv4_address(node["bind_address"]);
  if (node.has("bind_port"))
    link.bind_port = static_cast<std::uint16_t>(node["bind_port"].as_int_in(1, 65535));
  if (node.has("peer_address")) link.peer_address = ipv4_address(node["peer_address"]);
  if (node.has("peer_port"))
    link.peer_port = static_cast<std::uint16_t>(node["peer_port"].as_int_in(0, 65535));
  if (node.has("period")) link.period = node["period"].as_double_in(0.001, 0.1);
  if (node.has("comm_timeout")) {
    link.comm_timeout = node["comm_timeout"].as_double_in(0.0, 1.0);
    if (link.timeout_periods() < 2) node["comm_timeout"].fail("must be at least 2 periods");
  } else if (link.timeout_periods() < 2) {
    node["period"].fail("comm_timeout (" + std::to_string(link.comm_timeout) + " s) is under 2 periods");
  }
  if (node.has("max_bad_in_a_row")) link.max_bad_in_a_row = node["max_bad_in_a_row"].as_int_in(1, 1000);
  if (node.has("max_late_answers")) link.max_late_answers = node["max_late_answers"].as_int_in(1, 1000);
  for (const char* key : {"speed_filter", "send_speed_ref"}) {
    if (node.has(key) && link.protocol != LinkProtocol::egm) {
      node[key].fail(std::string("only the egm protocol uses ") + key + " (set protocol: egm)");
    }
  }
  if (node.has("speed_filter")) link.speed_filter = node["speed_filter"].as_double_in(0.0, 1.0);
  if (node.has("send_speed_ref")) link.send_speed_ref = node["send_speed_ref"].as_bool();
}

std::vector<unsigned> read_channels(const YamlNode& list) {
  if (list.size() == 0 || list.size() > static_cast<std::size_t>(kMaxBoardChannels)) {
    list.fail("must list 1 to " + std::to_string(kMaxBoardChannels) + " channels");
  }
  std::vector<unsigned> channels;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto channel = static_cast<unsigned>(list.at(i).as_int_in(0, kMaxBoardChannels - 1));
    for (unsigned other : channels) {
      if (other == channel) list.at(i).fail("channel " + std::to_string(channel) + " is listed twice");
    }
    channels.push_back(channel);
  }
  return channels;
}

std::string read_device_file(const YamlNode& node) {
  std::string device = node.as_string();
  if (!fs::path(device).is_absolute()) node.fail("must be an absolute path like /dev/comedi0");
  return device;
}

// A board's scan: its channels one after another at the board's rate at most, within the sensor period.
void check_scan_time(const YamlNode& node, double scan_time, std::size_t channels, double period) {
  const double needed = static_cast<double>(channels) * kBoardConvertTime;
  if (scan_time < needed) {
    node.fail(std::to_string(scan_time * 1e6) + " us is too short: " + std::to_string(channels) +
              " channels need at least " + std::to_string(needed * 1e6) + " us at 1.25 MS/s");
  }
  if (scan_time > period) {
    node.fail(std::to_string(scan_time * 1e6) + " us does not fit in the sample period (" +
              std::to_string(period * 1e6) + " us)");
  }
}

DaqAref read_reference(const YamlNode& node, bool old_names) {
  const std::string value = node.as_string();
  if (old_names) {
    if (value == "ground") return DaqAref::ground;
    if (value == "common") return DaqAref::common;
    if (value == "diff") return DaqAref::diff;
    node.fail("'" + value + "' is not a reference (ground, common, diff; or daq.reference: rse, nrse, diff)");
  }
  if (value == "rse") return DaqAref::ground;
  if (value == "nrse") return DaqAref::common;
  if (value == "diff") return DaqAref::diff;
  node.fail("'" + value + "' is not a reference (diff, rse, nrse)");
}

void read_daq(const YamlNode& node, const std::string& file, DaqSettings& daq) {
  node.expect_keys({"source", "device", "subdevice", "channels", "reference", "aref", "range", "scan_time",
                    "devices", "sample_period", "lost_after", "scenario", "replay_file"});
  if (node.has("source")) {
    const std::string source = node["source"].as_string();
    if (source == "comedi") {
      daq.source = DaqSource::comedi;
    } else if (source == "simulated") {
      daq.source = DaqSource::simulated;
    } else if (source == "replay") {
      daq.source = DaqSource::replay;
    } else {
      node["source"].fail("'" + source + "' is not a DAQ source (comedi, simulated, replay)");
    }
  }
  if (node.has("device")) daq.device = read_device_file(node["device"]);
  if (node.has("subdevice")) daq.subdevice = node["subdevice"].as_int_in(-1, 255);
  if (node.has("channels")) daq.channels = read_channels(node["channels"]);
  if (node.has("reference") && node.has("aref")) node["aref"].fail("give reference or aref, not both");
  if (node.has("reference")) daq.aref = read_reference(node["reference"], false);
  if (node.has("aref")) daq.aref = read_reference(node["aref"], true);
  if (node.has("range")) {
    const YamlNode range = node["range"];
    if (range.is_sequence()) {
      const std::vector<double> span = range.as_doubles(2);
      if (span[0] < -10.0 || span[1] > 10.0 || span[0] >= span[1]) {
        range.fail("must be [min, max] volts with -10 <= min < max <= 10");
      }
      daq.range_min = span[0];
      daq.range_max = span[1];
    } else {
      daq.range_index = range.as_int_in(0, 255);
    }
  }
  if (node.has("sample_period")) daq.sample_period = node["sample_period"].as_double_in(0.001, 0.1);
  if (node.has("lost_after")) daq.lost_after = node["lost_after"].as_double_in(0.02, 60.0);
  const unsigned inputs = board_inputs(daq.aref);
  const auto check_board = [&](const YamlNode& where, const std::vector<unsigned>& channels) {
    if (channels.size() > inputs) {
      where.fail(std::to_string(channels.size()) + " channels, but a board wired " +
                 (daq.aref == DaqAref::diff ? "differentially" : "single-ended") + " has " +
                 std::to_string(inputs) + " (daemon.daq.reference)");
    }
    for (std::size_t i = 0; i < channels.size(); ++i) {
      if (channels[i] >= inputs) {
        where.at(i).fail("channel " + std::to_string(channels[i]) + " is not an input of a board wired " +
                         (daq.aref == DaqAref::diff ? "differentially (0.." : "single-ended (0..") +
                         std::to_string(inputs - 1) + ", daemon.daq.reference)");
      }
    }
  };
  if (node.has("channels")) check_board(node["channels"], daq.channels);
  if (node.has("scan_time")) {
    daq.scan_time = node["scan_time"].as_double_in(0.0, 0.1);
    check_scan_time(node["scan_time"], daq.scan_time, daq.channels.size(), daq.sample_period);
  }
  if (node.has("devices")) {
    for (const char* key : {"device", "channels", "scan_time"}) {
      if (node.has(key)) node[key].fail(std::string("give the boards in devices, or ") + key + " without it");
    }
    const YamlNode list = node["devices"];
    if (list.size() == 0) list.fail("must list at least one board");
    daq.devices.clear();
    for (std::size_t b = 0; b < list.size(); ++b) {
      const YamlNode entry = list.at(b);
      entry.expect_keys({"device", "channels", "scan_time"});
      DaqDevice board;
      board.device = read_device_file(entry["device"]);
      for (const DaqDevice& other : daq.devices) {
        if (other.device == board.device) entry["device"].fail(board.device + " is listed twice");
      }
      board.channels = read_channels(entry["channels"]);
      check_board(entry["channels"], board.channels);
      if (entry.has("scan_time")) {
        board.scan_time = entry["scan_time"].as_double_in(0.0, 0.1);
        check_scan_time(entry["scan_time"], board.scan_time, board.channels.size(), daq.sample_period);
      }
      daq.devices.push_back(std::move(board));
    }
  }
  if (node.has("scenario")) {
    if (daq.source != DaqSource::simulated)
      node["scenario"].fail("only the simulated source uses a scenario");
    daq.scenario = existing_file(node["scenario"], file);
  }
  if (node.has("replay_file")) {
    if (daq.source != DaqSource::replay) node["replay_file"].fail("only the replay source reads a file");
    daq.replay_file = existing_file(node["replay_file"], file);
  } else if (daq.source == DaqSource::replay) {
    node["source"].fail("the replay source needs replay_file");
  }
}

void read_control_socket(const YamlNode& node, const std::string& file, ControlSocketSettings& socket) {
  node.expect_keys({"path", "mode"});
  if (node.has("path")) {
    const std::string value = node["path"].as_string();
    if (value.empty()) node["path"].fail("must not be empty");
    socket.path = relative_to_file(value, file).string();
    if (socket.path.size() >= sizeof(sockaddr_un{}.sun_path)) {
      node["path"].fail("'" + socket.path + "' is longer than a socket path may be (" +
                        std::to_string(sizeof(sockaddr_un{}.sun_path) - 1) + " bytes)");
    }
  }
  if (node.has("mode")) socket.mode = file_mode(node["mode"]);
}

void read_recorder(const YamlNode& node, const std::string& file, RecorderSettings& recorder) {
  node.expect_keys(
      {"folder", "max_file_size", "files_kept", "ring_capacity", "compression", "compression_level"});
  if (node.has("folder")) {
    const std::string value = node["folder"].as_string();
    if (value.empty()) node["folder"].fail("must not be empty");
    recorder.folder = relative_to_file(value, file).string();
  }
  if (node.has("max_file_size")) {
    recorder.max_file_size = read_size(node["max_file_size"], kKiB * kKiB, 64 * kKiB * kKiB * kKiB);
  }
  if (node.has("files_kept")) recorder.files_kept = node["files_kept"].as_int_in(1, 100000);
  if (node.has("ring_capacity")) {
    const int capacity = node["ring_capacity"].as_int_in(64, 1 << 20);
    if ((capacity & (capacity - 1)) != 0) node["ring_capacity"].fail("must be a power of two");
    recorder.ring_capacity = static_cast<std::size_t>(capacity);
  }
  const int level = node.has("compression_level") ? node["compression_level"].as_int_in(1, 19) : 3;
  recorder.compression_level = level;
  if (node.has("compression")) {
    const std::string value = node["compression"].as_string();
    if (value == "none") {
      if (node.has("compression_level")) node["compression_level"].fail("is set but compression is none");
      recorder.compression_level = 0;
    } else if (value != "zstd") {
      node["compression"].fail("'" + value + "' is not one of zstd, none");
    }
  }
}

std::string default_log_folder() {
  if (const char* logs = std::getenv("LOGS_DIRECTORY"); logs && *logs) {
    // systemd may list several folders separated by ':'; the unit names one.
    const std::string all(logs);
    return all.substr(0, all.find(':'));
  }
  return (fs::current_path() / "cellguard-logs").string();
}

}  // namespace

int LinkSettings::timeout_periods() const {
  // A tolerance keeps 0.020 / 0.004 at 5 despite rounding.
  return static_cast<int>(std::ceil(comm_timeout / period - 1e-9));
}

namespace {

void read_metrics(const YamlNode& node, MetricsSettings& metrics) {
  node.expect_keys({"enabled", "address", "port"});
  metrics.enabled = node.get_bool("enabled", metrics.enabled);
  if (node.has("address")) metrics.address = ipv4_address(node["address"]);
  if (node.has("port")) metrics.port = static_cast<std::uint16_t>(node["port"].as_int_in(1, 65535));
}

void read_mqtt(const YamlNode& node, MqttSettings& mqtt) {
  node.expect_keys({"enabled", "host", "port", "topic_prefix", "client_id", "qos"});
  mqtt.enabled = node.get_bool("enabled", mqtt.enabled);
  if (node.has("host")) mqtt.host = node["host"].as_string();
  if (node.has("port")) mqtt.port = static_cast<std::uint16_t>(node["port"].as_int_in(1, 65535));
  if (node.has("topic_prefix")) {
    mqtt.topic_prefix = node["topic_prefix"].as_string();
    if (mqtt.topic_prefix.empty() || mqtt.topic_prefix.find_first_of("+#") != std::string::npos ||
        mqtt.topic_prefix.back() == '/') {
      node["topic_prefix"].fail("must be a topic without wildcards (+, #) or a trailing /");
    }
  }
  if (node.has("client_id")) mqtt.client_id = node["client_id"].as_string();
  if (node.has("qos")) mqtt.qos = node["qos"].as_int_in(0, 2);
}

void read_view(const YamlNode& node, ViewSettings& view) {
  node.expect_keys({"enabled", "listen", "rate_hz", "max_clients"});
  view.enabled = node.get_bool("enabled", view.enabled);
  if (node.has("listen") && !parse_listen(node["listen"].as_string(), false, view.address, view.port)) {
    node["listen"].fail("'" + node["listen"].as_string() +
                        "' is not ADDRESS:PORT with an IPv4 address and a port in [1, 65535] (like "
                        "127.0.0.1:8765)");
  }
  if (node.has("rate_hz")) view.rate_hz = node["rate_hz"].as_double_in(0.1, 100.0);
  if (node.has("max_clients")) view.max_clients = node["max_clients"].as_int_in(1, 64);
}

}  // namespace

bool parse_listen(const std::string& text, bool port_zero, std::string& address, std::uint16_t& port) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos) return false;
  const std::string ip = text.substr(0, colon);
  const std::string port_text = text.substr(colon + 1);
  in_addr parsed{};
  if (inet_pton(AF_INET, ip.c_str(), &parsed) != 1) return false;
  if (port_text.empty() || port_text.find_first_not_of("0123456789") != std::string::npos ||
      port_text.size() > 5) {
    return false;
  }
  const long value = std::stol(port_text);
  if (value > 65535 || (value == 0 && !port_zero)) return false;
  address = ip;
  port = static_cast<std::uint16_t>(value);
  return true;
}

unsigned board_inputs(DaqAref aref) noexcept { return aref == DaqAref::diff ? 32u : 64u; }

std::vector<DaqDevice> DaqSettings::boards() const {
  if (!devices.empty()) return devices;
  return {DaqDevice{device, channels, scan_time}};
}

DaemonConfig load_daemon_config(const std::string& path) {
  DaemonConfig config;

  const YamlNode root = YamlNode::load_file(path);
  if (root.is_map() && root.has("daemon")) {
    const YamlNode section = root["daemon"];
    section.expect_keys({"threads", "allow_degraded", "lock_memory", "task", "link", "daq", "control_socket",
                         "recorder", "watchdog", "metrics", "mqtt", "view"});
    // The robot's task: a file with a `task:` section (the scenarios' format; only that section is read).
    if (section.has("task")) config.task = existing_file(section["task"], path);
    // The DAQ first: the source decides the default of allow_degraded.
    if (section.has("daq")) read_daq(section["daq"], path, config.daq);
    config.allow_degraded = config.daq.source != DaqSource::comedi;
    if (section.has("allow_degraded")) config.allow_degraded = section["allow_degraded"].as_bool();
    if (section.has("lock_memory")) config.lock_memory = section["lock_memory"].as_bool();
    if (section.has("threads")) read_threads(section["threads"], config.threads);
    if (section.has("link")) read_link(section["link"], config.link);
    if (section.has("control_socket"))
      read_control_socket(section["control_socket"], path, config.control_socket);
    if (section.has("recorder")) read_recorder(section["recorder"], path, config.recorder);
    if (section.has("watchdog")) {
      const YamlNode watchdog = section["watchdog"];
      watchdog.expect_keys({"enabled"});
      config.watchdog.enabled = watchdog.get_bool("enabled", config.watchdog.enabled);
    }
    if (section.has("metrics")) read_metrics(section["metrics"], config.metrics);
    if (section.has("mqtt")) read_mqtt(section["mqtt"], config.mqtt);
    if (section.has("view")) read_view(section["view"], config.view);
  }
  if (config.recorder.folder.empty()) config.recorder.folder = default_log_folder();
  return config;
}

const char* to_string(LinkProtocol protocol) {
  switch (protocol) {
    case LinkProtocol::orca:
      return "orca";
    case LinkProtocol::egm:
      return "egm";
  }
  return "?";
}

const char* to_string(DaqSource source) {
  switch (source) {
    case DaqSource::comedi:
      return "comedi";
    case DaqSource::simulated:
      return "simulated";
    case DaqSource::replay:
      return "replay";
  }
  return "?";
}

}  // namespace cellguard::config
