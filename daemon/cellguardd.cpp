// cellguardd: the safety-control daemon of the robot cell (daemon/README.md). Everything happens in
// runtime::Daemon; this file only turns the command line and the failures into messages and exit codes.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "control/build_info.hpp"
#include "control/robot_model.hpp"
#include "daemon/config/cell_config.hpp"
#include "daemon/config/yaml_reader.hpp"
#include "daemon/runtime/daemon.hpp"
#include "daemon/runtime/daemon_logger.hpp"
#include "daemon/supervisor/control_server.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/udp/udp_socket.hpp"

namespace {

// Exit codes (also in the README): 0 clean stop, 1 other failure, 2 bad command line or configuration,
// 3 real-time set-up refused, 4 device or socket unavailable.
constexpr int kExitFailure = 1;
constexpr int kExitConfig = 2;
constexpr int kExitDevice = 4;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellguardd: safety control of a robot cell with a distributed distance sensor"};
  std::string config_path = cellguard::config::default_config_path();
  app.add_option("--config", config_path, "configuration file")->capture_default_str();
  cellguard::runtime::DaemonOptions options;
  app.add_option("--socket", options.socket_path, "control socket (default: daemon.control_socket.path)");
  app.add_option("--log", options.log_path, "log file (default: a new file in daemon.recorder.folder)");
  app.add_option(
      "--scenario", options.scenario_path,
      "file with the robot's task: section (default: daemon.task, else daemon.daq.scenario); with the "
      "simulated source also the cell's people and objects");
  int port = -1;
  app.add_option("--port", port,
                 "UDP port of the controller link (0: any free port, named in the log; default: "
                 "daemon.link.bind_port)")
      ->check(CLI::Range(0, 65535));
  app.set_version_flag("--version", [] {
    const auto& b = cellguard::build_info();
    return std::string("cellguardd ") + b.version + " (commit " + b.git_commit + ")";
  });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    options.config_path = config_path;
    options.logger = cellguard::runtime::make_daemon_logger();
    if (port == 0) options.bind_any_port = true;
    if (port > 0) options.bind_port = static_cast<std::uint16_t>(port);
    cellguard::runtime::Daemon daemon(options);
    return daemon.run();
  } catch (const cellguard::config::ConfigError& e) {
    std::cerr << "cellguardd: configuration: " << e.what() << '\n';
    return kExitConfig;
  } catch (const cellguard::control::ModelError& e) {
    std::cerr << "cellguardd: robot model: " << e.what() << '\n';
    return kExitConfig;
  } catch (const cellguard::runtime::DeviceError& e) {
    std::cerr << "cellguardd: " << e.what() << '\n';
    return kExitDevice;
  } catch (const cellguard::udp::UdpError& e) {
    std::cerr << "cellguardd: link: " << e.what() << '\n';
    return kExitDevice;
  } catch (const cellguard::supervisor::ControlServerError& e) {
    std::cerr << "cellguardd: control socket: " << e.what() << '\n';
    return kExitDevice;
  } catch (const cellguard::cyclelog::LogError& e) {
    std::cerr << "cellguardd: log: " << e.what() << '\n';
    return kExitDevice;
  } catch (const std::exception& e) {
    std::cerr << "cellguardd: " << e.what() << '\n';
    return kExitFailure;
  }
}
