#pragma once
// The running daemon's status over its control socket, for the commands that show or use it. An
// unreachable or silent daemon is reported on stderr and ends the command with exit code 1.

#include <CLI/CLI.hpp>

#include <chrono>
#include <iostream>
#include <string>

#include "daemon/supervisor/control_client.hpp"
#include "daemon/supervisor/daemon_status.hpp"

namespace cellguard::tools {

inline constexpr int kExitDaemonUnreachable = 1;

inline supervisor::DaemonStatus request_daemon_status(const std::string& socket, double timeout_s) {
  try {
    return supervisor::request_status(socket,
                                      std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000.0)));
  } catch (const supervisor::ControlClientError& e) {
    std::cerr << "cellguard: " << e.what() << '\n';
    throw CLI::RuntimeError(kExitDaemonUnreachable);
  }
}

}  // namespace cellguard::tools
