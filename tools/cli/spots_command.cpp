#include "tools/cli/spots_command.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "daemon/supervisor/control_protocol.hpp"
#include "daemon/supervisor/daemon_status.hpp"
#include "daemon/supervisor/status_json.hpp"
#include "tools/cli/control_socket_options.hpp"
#include "tools/cli/daemon_status_request.hpp"
#include "tools/cli/each_second.hpp"

namespace cellguard::tools {
namespace {

struct SpotsOptions {
  std::string socket = supervisor::kDefaultSocketPath;
  double timeout_s = 10.0;
  bool json = false;
  bool watch = false;
  int count = 0;
};

nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

// Three decimals, or "-" for an unknown value.
std::string fixed3(double value) {
  if (!std::isfinite(value)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", value);
  return text;
}

// The expected range in the table: three decimals, "none" when nothing is within range, "-" without a model.
std::string expected_text(double expected_m) {
  return expected_m == std::numeric_limits<double>::infinity() ? "none" : fixed3(expected_m);
}

// One object {"spots": [...]}: id, link, channel, volts (V), distance (m), fate, expected (m, "none" when
// the model expects nothing within range, null without a model: detection.mode paper); a value that is not
// known (a fault) is null.
nlohmann::json spots_json(const supervisor::DaemonStatus& status) {
  nlohmann::json spots = nlohmann::json::array();
  for (const supervisor::SpotHealth& s : status.spots) {
    spots.push_back(
        {{"id", s.id},
         {"link", s.link},
         {"channel", s.channel},
         {"volts", number_or_null(s.volts)},
         {"distance", s.status == "fault" ? nlohmann::json(nullptr) : number_or_null(s.distance_m)},
         {"fate", s.fate},
         {"expected", supervisor::expected_range_to_json(s.expected_m)}});
  }
  return {{"spots", spots}};
}

void print_spots(const supervisor::DaemonStatus& status) {
  std::printf("level %s  CDF_n %.2f  link %s\n", status.danger_level.c_str(), status.cdf_n,
              status.link.state.c_str());
  std::printf("%4s  %-8s %7s %7s %10s  %-6s %10s  %s\n", "spot", "link", "channel", "volts", "distance_m",
              "fate", "expected_m", "status");
  for (const supervisor::SpotHealth& s : status.spots) {
    const std::string status_text =
        s.reason.empty() || s.reason == "none" ? s.status : s.status + " (" + s.reason + ")";
    std::printf("%4d  %-8s %7d %7s %10s  %-6s %10s  %s\n", s.id, s.link.c_str(), s.channel,
                fixed3(s.volts).c_str(), fixed3(s.status == "fault" ? NAN : s.distance_m).c_str(),
                s.fate.c_str(), expected_text(s.expected_m).c_str(), status_text.c_str());
  }
  if (status.spots.empty()) std::printf("(no spot readings yet)\n");
  std::fflush(stdout);
}

void show_spots(const SpotsOptions& options, bool clear_screen) {
  const supervisor::DaemonStatus status = request_daemon_status(options.socket, options.timeout_s);
  if (options.json) {
    std::cout << spots_json(status).dump(options.watch ? -1 : 2) << std::endl;
    return;
  }
  if (clear_screen) std::cout << "\x1b[H\x1b[2J" << std::flush;
  print_spots(status);
}

}  // namespace

void add_spots_command(CLI::App& app) {
  auto options = std::make_shared<SpotsOptions>();
  CLI::App* command = app.add_subcommand("spots",
                                         "Show what each spot of the running daemon sees: link, channel, "
                                         "volts, distance, its fate (person, cell, "
                                         "self, none, fault) and the range the cell model expects");
  command->add_flag("--json", options->json, R"(Print one object {"spots": [...]})");
  command->add_flag("--watch", options->watch, "Update once a second until Ctrl-C");
  command->add_option("--count", options->count, "with --watch: stop after this many updates")
      ->check(CLI::NonNegativeNumber);
  add_control_socket_options(*command, options->socket, options->timeout_s);
  command->callback([options] {
    show_each_second(options->watch, options->count, options->json,
                     [&](bool clear_screen) { show_spots(*options, clear_screen); });
  });
}

}  // namespace cellguard::tools
