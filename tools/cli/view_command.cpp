#include "tools/cli/view_command.hpp"

#include <pthread.h>
#include <signal.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <memory>

#include "daemon/config/cell_config.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/view/view_frames.hpp"
#include "daemon/view/view_people.hpp"
#include "daemon/view/view_server.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/simcell/scenario_yaml.hpp"
#include "tools/cli/arguments.hpp"

namespace cellguard::tools {
namespace {

using Clock = std::chrono::steady_clock;

struct ViewOptions {
  std::string log_path;
  std::string listen = "127.0.0.1:8765";
  double speed = 1.0;
  double start_s = std::nan("");
  bool paused = false;
  std::string config_path;
};

// The log's cycles on the log's clock: the cycle shown is the last one at or before the playback time.
class Player {
 public:
  // people: the simulated cell's (a log of the simulated cell), null for the real cell; scan_period_s
  // turns a scan number into the simulator's time.
  Player(std::vector<cyclelog::CycleRecord> records, const control::CellModel& cell, double speed,
         std::unique_ptr<view::SimulatedPeople> people, double scan_period_s)
      : records_(std::move(records)),
        cell_(cell),
        speed_(speed),
        position_s_(records_.front().t_s),
        people_(std::move(people)),
        scan_period_s_(scan_period_s) {}

  void play(bool playing) {
    position_s_ = now_s();
    playing_ = playing;
    since_ = Clock::now();
  }
  void seek(double time_s) {
    position_s_ = std::clamp(time_s, start_s(), end_s());
    since_ = Clock::now();
  }
  [[nodiscard]] double start_s() const { return records_.front().t_s; }
  [[nodiscard]] double end_s() const { return records_.back().t_s; }

  view::ViewFrame frame() {
    const double t = now_s();
    if (t >= end_s() && playing_) {  // the end: held there, paused
      position_s_ = end_s();
      playing_ = false;
    }
    const auto after = std::upper_bound(records_.begin(), records_.end(), t,
                                        [](double v, const cyclelog::CycleRecord& r) { return v < r.t_s; });
    const cyclelog::CycleRecord& shown = after == records_.begin() ? records_.front() : *(after - 1);
    view::ViewFrame f = view::frame_from_record(shown, cell_);
    f.replay = {true, playing_, start_s(), end_s(), speed_};
    if (people_) f.people = people_->at(static_cast<double>(shown.scan_number) * scan_period_s_);
    return f;
  }

 private:
  [[nodiscard]] double now_s() const {
    if (!playing_) return position_s_;
    return std::min(end_s(),
                    position_s_ + std::chrono::duration<double>(Clock::now() - since_).count() * speed_);
  }

  std::vector<cyclelog::CycleRecord> records_;
  const control::CellModel& cell_;
  double speed_;
  double position_s_;
  bool playing_ = true;
  Clock::time_point since_ = Clock::now();
  std::unique_ptr<view::SimulatedPeople> people_;
  double scan_period_s_;
};

int run_view(const ViewOptions& options) {
  std::string address;
  std::uint16_t port = 0;
  if (!config::parse_listen(options.listen, true, address, port)) {
    throw UsageError("view: --listen " + options.listen + ": not ADDRESS:PORT with an IPv4 address");
  }
  if (!(options.speed > 0.0 && options.speed <= 1000.0))
    throw UsageError("view: --speed must be in (0, 1000]");
  const std::string config_path =
      options.config_path.empty() ? config::default_config_path() : options.config_path;
  const config::CellConfig cell = config::load_cell_config(config_path);

  std::vector<cyclelog::CycleRecord> records;
  std::unique_ptr<view::SimulatedPeople> people;
  double scan_period_s = 0.004;
  try {
    cyclelog::LogReader reader(options.log_path);
    const cyclelog::LogHeader& header = reader.header();
    scan_period_s = header.period_s;
    // A log of the simulated cell holds its scenario: the people are drawn as the simulator had them.
    if (header.source == static_cast<std::uint8_t>(cyclelog::LogSource::kSimulate) &&
        !header.scenario_text.view().empty()) {
      try {
        people = std::make_unique<view::SimulatedPeople>(
            simcell::parse_scenario(header.scenario_text.view(), std::string(header.scenario_path.view())));
      } catch (const std::exception& e) {
        std::cerr << "cellguard view: the log's scenario: " << e.what() << " (people not drawn)\n";
      }
    }
    for (cyclelog::LogReader::Item item; (item = reader.next()) != cyclelog::LogReader::Item::kEnd;) {
      if (item == cyclelog::LogReader::Item::kRecord) records.push_back(reader.record());
    }
  } catch (const cyclelog::LogError& e) {
    if (records.empty()) throw UsageError(std::string("view: ") + e.what());
    std::cerr << "cellguard view: " << e.what() << " (shown up to there)\n";
  }
  if (records.empty()) throw UsageError("view: " + options.log_path + ": no cycle records");
  if (records.front().distance_m.size() != cell.cell.spots.spots.size()) {
    throw UsageError("view: " + options.log_path + " has " +
                     std::to_string(records.front().distance_m.size()) + " spots, the spot table of " +
                     config_path + " " + std::to_string(cell.cell.spots.spots.size()) +
                     ": give the log's --config");
  }

  // SIGINT and SIGTERM are taken here, not by the server's thread (started below, inheriting the mask).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  Player player(std::move(records), cell.cell, options.speed, std::move(people), scan_period_s);
  if (std::isfinite(options.start_s)) player.seek(options.start_s);
  if (options.paused) player.play(false);
  view::ViewServerSettings settings;
  settings.address = address;
  settings.port = port;
  std::unique_ptr<view::ViewServer> server;
  try {
    server = std::make_unique<view::ViewServer>(
        settings, cell.cell, [&player] { return std::optional<view::ViewFrame>(player.frame()); },
        view::Playback{[&player](bool playing) { player.play(playing); },
                       [&player](double t) { player.seek(t); }});
  } catch (const view::ViewError& e) {
    std::cerr << "cellguard view: " << e.what() << '\n';
    return 4;
  }
  const std::string url = server->url();
  std::cout << "cellguard view: " << url << " in a browser; Foxglove or Lichtblick: ws://"
            << url.substr(7, url.size() - 8) << "; " << options.log_path << " from " << player.start_s()
            << " s to " << player.end_s() << " s at " << options.speed << "x (Ctrl-C stops)" << std::endl;
  for (;;) {
    const timespec wait{1, 0};
    const int signal = ::sigtimedwait(&stop_signals, nullptr, &wait);
    if (signal > 0) break;
  }
  const view::ViewCounters c = server->counters();
  std::cerr << "cellguard view: stopped; " << c.accepted << " clients served, " << c.refused << " refused, "
            << c.dropped << " dropped\n";
  return 0;
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto options = std::make_shared<ViewOptions>();
  CLI::App* command = app.add_subcommand(
      "view",
      "Serve a recorded cycle log as the live view (docs/view.md): the cell in 3-D in a browser at "
      "http://ADDR:PORT/, and for Foxglove or Lichtblick at ws://ADDR:PORT (Foxglove WebSocket protocol)");
  command->add_option("LOG", options->log_path, "cycle log written by cellguardd, cellguard demo or simulate")
      ->required();
  command->add_option("--listen", options->listen, "address and port to serve on (port 0: any free one)")
      ->capture_default_str();
  command->add_option("--speed", options->speed, "playback speed (1: real time)")->capture_default_str();
  command->add_option("--start", options->start_s, "log time to start at (s; default: its first cycle)");
  command->add_flag("--paused", options->paused, "start paused (play from the page)");
  command->add_option(
      "--config", options->config_path,
      "cell configuration for the robot and the spot table (default: the default configuration)");
  command->callback([options] {
    const int code = run_view(*options);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace cellguard::tools
