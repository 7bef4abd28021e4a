#include "tools/cli/simulate_command.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "daemon/config/cell_config.hpp"
#include "daemon/config/controller_config.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/config/daq_wiring.hpp"
#include "daemon/runtime/log_header.hpp"
#include "drivers/cyclelog/cycle_record_fill.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "drivers/simcell/scenario_yaml.hpp"
#include "drivers/simdaq/simulated_scan_source.hpp"
#include "tools/cli/arguments.hpp"
#include "tools/safety/iso15066_oracle.hpp"
#include "tools/simulation/closed_loop.hpp"
#include "tools/simulation/run_summary.hpp"

namespace cellguard::tools {
namespace {

constexpr int kExitFailure = 1;

const char* body_part_name(std::size_t part) noexcept {
  using simcell::PersonCapsule;
  switch (static_cast<PersonCapsule>(part)) {
    case PersonCapsule::kHead:
      return "head";
    case PersonCapsule::kTorsoCentre:
    case PersonCapsule::kTorsoLeft:
    case PersonCapsule::kTorsoRight:
      return "torso";
    case PersonCapsule::kLegLeft:
      return "left leg";
    case PersonCapsule::kLegRight:
      return "right leg";
    case PersonCapsule::kArmLeft:
      return "left arm";
    case PersonCapsule::kArmRight:
      return "right arm";
  }
  return part == simcell::ClosestApproach::kBoardPart ? "board" : "body";
}

// "0.048 m at 8.880 s: person-1's left arm and link_3, level low": where to look when a close approach
// went unseen (which link's spots, which side).
std::string describe_closest(const simcell::ClosestApproach& closest, double time_s,
                             control::DangerLevel level, const simcell::Scenario& scenario,
                             const control::RobotModel& robot) {
  const std::string& who = closest.person < scenario.people.size() ? scenario.people[closest.person].name
                                                                   : std::string("a person");
  const std::string& link = robot.frame_names[static_cast<std::size_t>(closest.robot_frame)];
  char head[64];
  std::snprintf(head, sizeof head, "%.3f m at %.3f s: ", closest.distance_m, time_s);
  return head + who + "'s " + body_part_name(closest.part) + " and " + link + ", level " +
         control::to_string(level);
}

struct SimulateOptions {
  std::string config_path;
  std::string scenario_path;
  double duration_s = 0.0;  // 0: the scenario's own duration
  std::string out_path;
  std::uint64_t seed = 1;
  bool quiet = false;
};

int run_simulate(const SimulateOptions& options) {
  const control::ControllerConfig config =
      config::load_controller_config(options.config_path, options.scenario_path);
  simcell::Scenario scenario = simcell::load_scenario(options.scenario_path);
  simcell::add_fixtures(scenario, config.cell.obstacles);
  const double duration = options.duration_s > 0.0 ? options.duration_s : scenario.duration_s;
  if (!(duration > 0.0)) throw UsageError("--duration: the scenario has no duration; give one (> 0 s)");

  // The simulated boards read the spots as daemon.daq wires them, with that wiring's noise.
  const config::DaqSettings daq = config::load_daemon_config(options.config_path).daq;
  config::check_spot_wiring(config.cell.spots, daq, options.config_path, false);
  sim::ClosedLoopOptions loop_options;
  loop_options.seed = options.seed;
  loop_options.sensor = simdaq::sensor_params(static_cast<daq::Aref>(daq.aref));
  sim::ClosedLoop loop(config, scenario, loop_options);

  runtime::LogHeaderSources sources;
  sources.source = cyclelog::LogSource::kSimulate;
  sources.config_path = options.config_path;
  sources.scenario_path = options.scenario_path;
  sources.seed = options.seed;
  sources.wall_clock = false;  // same inputs, same log, bit for bit
  const auto header = runtime::make_log_header(config, sources);

  std::vector<std::uint8_t> buffer(std::max<std::size_t>(cyclelog::LogWriter::min_buffer_bytes(), 1 << 20));
  cyclelog::LogWriter writer(buffer);
  if (writer.open(options.out_path, *header) != cyclelog::WriteStatus::kOk) {
    std::cerr << "cellguard simulate: " << options.out_path << ": cannot write the log header\n";
    return kExitFailure;
  }

  const double period = config.params.period_s;
  const auto cycles = static_cast<std::uint64_t>(std::llround(duration / period));
  sim::RunSummary summary;
  safety::Iso15066Oracle oracle(safety::oracle_params(config), period);
  simcell::ClosestApproach closest;  // over the run, with when and at which level
  double closest_time_s = 0.0;
  control::DangerLevel closest_level = control::DangerLevel::kLow;
  auto record = std::make_unique<cyclelog::CycleRecord>();
  const auto wall_start = std::chrono::steady_clock::now();
  int next_progress = 1;
  for (std::uint64_t i = 0; i < cycles; ++i) {
    const sim::CycleTrace& trace = loop.step();
    summary.add(sim::figures_of(trace, period));
    if (trace.closest.distance_m < closest.distance_m) {
      closest = trace.closest;
      closest_time_s = trace.time_s;
      closest_level = trace.output->level;
    }

    cyclelog::RawInputs raw;
    raw.cycle = static_cast<std::int64_t>(trace.cycle);
    raw.counts = {trace.cell->counts.data(), trace.cell->count};
    raw.robot_seq = static_cast<std::int64_t>(trace.cycle);
    raw.robot_time_s = trace.time_s;
    raw.min_separation_m = trace.min_separation_m;
    raw.truth = {trace.cell->truth.data(), trace.cell->count};
    raw.truth_separation_m = {trace.cell->truth_separation_m.data(), trace.cell->count};
    raw.sep_region = trace.cell->separation_by_region;
    raw.approach_speed_mps = trace.cell->approach_speed_mps;
    cyclelog::fill_record(raw, *trace.input, *trace.output, *trace.sensing, *record);
    oracle.add(*record);
    if (writer.write(*record) != cyclelog::WriteStatus::kOk) {
      std::cerr << "cellguard simulate: " << options.out_path
                << ": write failed: " << std::strerror(writer.stats().last_errno) << '\n';
      return kExitFailure;
    }
    if (!options.quiet && (i + 1) * 10 >= static_cast<std::uint64_t>(next_progress) * cycles) {
      std::fprintf(stderr, "simulate: %5.1f / %.1f s\n", trace.time_s + period, duration);
      ++next_progress;
    }
  }
  if (writer.close() != cyclelog::WriteStatus::kOk) {
    std::cerr << "cellguard simulate: " << options.out_path
              << ": write failed: " << std::strerror(writer.stats().last_errno) << '\n';
    return kExitFailure;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  std::cout << "scenario " << scenario.name << " (" << options.scenario_path << "), seed " << options.seed
            << '\n';
  summary.print(std::cout);
  if (closest.distance_m < simcell::kNoHit) {
    std::cout << "  closest approach: "
              << describe_closest(closest, closest_time_s, closest_level, scenario, config.cell.robot)
              << '\n';
  }
  safety::print_safety_case(std::cout, oracle.result());
  char line[160];
  std::snprintf(line, sizeof line, "%.1f s simulated in %.2f s: %.0fx real time\nlog: %s (%llu bytes)\n",
                duration, wall_s, wall_s > 0.0 ? duration / wall_s : 0.0, options.out_path.c_str(),
                static_cast<unsigned long long>(writer.stats().bytes_written));
  std::cout << line;
  return 0;
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  options->config_path = config::default_config_path();
  CLI::App* command = app.add_subcommand(
      "simulate",
      "Run the simulated cell in closed loop (scene, sensors, sensing, controller, servo model) as fast as "
      "it goes, write the log and print a summary");
  command->add_option("--config", options->config_path, "cell configuration file")->capture_default_str();
  command->add_option("--scenario", options->scenario_path, "scenario file (people, objects, faults, task)")
      ->required();
  command->add_option("--duration", options->duration_s, "simulated time in s (default: the scenario's)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--out", options->out_path, "log file to write (docs/log-format.md)")->required();
  command->add_option("--seed", options->seed, "seed of the sensor noise and the people")
      ->capture_default_str();
  command->add_flag("--quiet", options->quiet, "no progress on stderr");
  command->callback([options] {
    const int code = run_simulate(*options);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace cellguard::tools
