#include "tools/cli/status_command.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "daemon/supervisor/control_protocol.hpp"
#include "daemon/supervisor/status_json.hpp"
#include "tools/cli/control_socket_options.hpp"
#include "tools/cli/daemon_status_request.hpp"
#include "tools/cli/each_second.hpp"

namespace cellguard::tools {
namespace {

struct StatusOptions {
  std::string socket = supervisor::kDefaultSocketPath;
  double timeout_s = 10.0;
  bool json = false;
  bool watch = false;
  int count = 0;  // --watch: this many updates, 0: until interrupted
};

void show_status(const StatusOptions& options, bool clear_screen) {
  const supervisor::DaemonStatus status = request_daemon_status(options.socket, options.timeout_s);
  if (options.json) {
    // One object per line while watching (JSON lines), indented otherwise.
    std::cout << supervisor::status_to_json(status).dump(options.watch ? -1 : 2) << std::endl;
  } else {
    if (clear_screen) std::cout << "\x1b[H\x1b[2J";  // home, erase: the update replaces the last one
    std::cout << supervisor::format_status(status) << std::flush;
  }
}

void run_status(const StatusOptions& options) {
  show_each_second(options.watch, options.count, options.json,
                   [&options](bool clear_screen) { show_status(options, clear_screen); });
}

}  // namespace

void add_status_command(CLI::App& app) {
  auto options = std::make_shared<StatusOptions>();
  CLI::App* command = app.add_subcommand("status", "Show the running daemon's state over its control socket");
  command->add_flag("--json", options->json, "Print the status as JSON (schema cellguard-status/1)");
  command->add_flag("--watch", options->watch,
                    "Update once a second until Ctrl-C (the screen is redrawn on a terminal; with --json one "
                    "object per line)");
  command->add_option("--count", options->count, "with --watch: stop after this many updates")
      ->check(CLI::NonNegativeNumber);
  add_control_socket_options(*command, options->socket, options->timeout_s);
  command->callback([options] { run_status(*options); });
}

}  // namespace cellguard::tools
