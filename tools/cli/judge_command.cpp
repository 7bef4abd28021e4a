#include "tools/cli/judge_command.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "control/safety_controller.hpp"
#include "daemon/config/cell_config.hpp"
#include "daemon/config/controller_config.hpp"
#include "drivers/cyclelog/log_codes.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "tools/cli/arguments.hpp"
#include "tools/safety/iso15066_oracle.hpp"

namespace cellguard::tools {
namespace {

constexpr int kExitBadInput = 2;

struct JudgeOptions {
  std::string log_path;
  std::string config_path;
  double moving_mass_kg = 98.0;
  double payload_kg = 6.0;
  bool json = false;
};

[[noreturn]] void refuse(const std::string& message) {
  std::cerr << "cellguard judge: " << message << '\n';
  throw CLI::RuntimeError(kExitBadInput);
}

// A number, or null when it is not finite (unknown, or no such event).
nlohmann::json number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
}

// The oracle's parameters: from --config, else from the log's own configuration file when it still holds
// the recorded text, else the built-in defaults. `source` says which.
safety::OracleParams choose_params(const JudgeOptions& options, const cyclelog::LogHeader& header,
                                   std::string& source) {
  std::string path = options.config_path;
  if (path.empty()) {
    const std::string recorded(header.config_path.view());
    if (!recorded.empty() && std::filesystem::is_regular_file(recorded) &&
        read_text_file(recorded) == header.config_text.view()) {
      path = recorded;
    }
  } else if (!std::filesystem::is_regular_file(path)) {
    refuse("--config: " + path + ": no such file");
  }
  safety::OracleParams params;
  if (path.empty()) {
    source = "built-in defaults (the log's configuration file is not there or has changed)";
  } else {
    control::ControllerConfig config;
    try {
      config.cell = config::load_cell_config(path).cell;
      config.params = config::load_controller_params(path);
    } catch (const std::exception& e) {
      refuse(e.what());
    }
    params = safety::oracle_params(config);
    source = path;
  }
  params.moving_mass_kg = options.moving_mass_kg;
  params.payload_kg = options.payload_kg;
  return params;
}

int run_judge(const JudgeOptions& options) {
  std::unique_ptr<cyclelog::LogReader> reader;
  try {
    reader = std::make_unique<cyclelog::LogReader>(options.log_path);
  } catch (const cyclelog::LogError& e) {
    refuse(e.what());
  }
  std::string source;
  const safety::OracleParams params = choose_params(options, reader->header(), source);
  safety::Iso15066Oracle oracle(params, reader->header().period_s);

  std::uint64_t records = 0;
  std::uint64_t before_robot = 0;
  bool robot_seen = false;
  std::string problem;
  try {
    for (cyclelog::LogReader::Item item; (item = reader->next()) != cyclelog::LogReader::Item::kEnd;) {
      if (item != cyclelog::LogReader::Item::kRecord) continue;
      const cyclelog::CycleRecord& r = reader->record();
      ++records;
      // Before the first robot state the daemon holds and waits for the controller: not part of the run.
      robot_seen = robot_seen || r.robot_fresh;
      if (!robot_seen) {
        ++before_robot;
        continue;
      }
      oracle.add(r);
    }
  } catch (const cyclelog::LogError& e) {
    problem = e.what();
  }
  if (reader->truncated()) problem = "the log ends inside a sample (judged up to its last whole record)";
  if (records == 0) refuse(problem.empty() ? options.log_path + ": no cycle records" : problem);

  const safety::SafetyCase figures = oracle.result();
  std::ostream& text = options.json ? std::cerr : std::cout;
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.2f", figures.duration_s);
  text << "judge of " << options.log_path << ": " << figures.cycles << " cycles, " << duration
       << " s; parameters: " << source << '\n';
  if (before_robot > 0) text << "  " << before_robot << " records before the first robot state left out\n";
  if (!problem.empty()) text << "  warning: " << problem << '\n';
  if (!options.json) safety::print_safety_case(text, figures);
  if (options.json) {
    nlohmann::json j = safety_case_json(figures);
    j["log"] = options.log_path;
    j["parameters"] = {{"source", source},
                       {"robot_mass_kg", 0.5 * params.moving_mass_kg + params.payload_kg},
                       {"moving_mass_kg", params.moving_mass_kg},
                       {"payload_kg", params.payload_kg},
                       {"human_speed_mps", params.human_speed_mps},
                       {"sensor_update_s", params.sensor_update_s},
                       {"robot_uncertainty_m", params.robot_uncertainty_m},
                       {"d_min_m", params.d_min_m},
                       {"stop_clear_s", params.stop_clear_s},
                       {"seen_records", params.seen_records}};
    std::cout << j.dump(2) << std::endl;
  }
  return 0;
}

}  // namespace

nlohmann::json safety_case_json(const safety::SafetyCase& f) {
  using nlohmann::json;
  json j;
  j["cycles"] = f.cycles;
  j["duration_s"] = f.duration_s;
  j["truth"] = f.truth;
  j["seen_where_beams_meet"] = f.seen_where_beams_meet;
  j["separation"] = f.separation;
  const safety::Coverage& c = f.coverage;
  const auto sep = [&](double v) { return f.separation ? json(v) : json(); };
  const auto seen = [&](double v) { return f.truth ? json(v) : json(); };
  j["coverage"] = {{"close_m", c.close_m},
                   {"near_m", c.near_m},
                   {"close_s", sep(c.close_s)},
                   {"close_medium_s", sep(c.close_medium_s)},
                   {"close_seen_s", seen(c.close_seen_s)},
                   {"close_seen_medium_s", seen(c.close_seen_medium_s)},
                   {"near_s", sep(c.near_s)},
                   {"near_high_s", sep(c.near_high_s)},
                   {"near_seen_s", seen(c.near_seen_s)},
                   {"near_seen_high_s", seen(c.near_seen_high_s)}};
  if (f.truth) {
    j["ssm"] = {{"below_s", f.ssm_below_s},
                {"worst_margin_m", number(f.ssm_worst_margin_m)},
                {"worst_at_s", number(f.ssm_worst_at_s)},
                {"moving_s", f.ssm_moving_s}};
    json contacts = json::array();
    for (const safety::Contact& k : f.contacts) {
      contacts.push_back({{"t_s", k.t_s},
                          {"end_s", k.end_s},
                          {"region", cyclelog::body_part_name(static_cast<std::uint8_t>(k.region))},
                          {"moving", k.moving},
                          {"approach_speed_mps", number(k.approach_speed_mps)},
                          {"limit_mps", k.limit_mps},
                          {"admissible", k.moving ? json(k.admissible) : json(nullptr)}});
    }
    j["contacts"] = contacts;
    j["contacts_moving"] = f.contacts_moving;
    j["contacts_inadmissible"] = f.contacts_inadmissible;
    j["head_contacts_moving"] = f.head_contacts_moving;
  } else {
    j["ssm"] = {
        {"below_s", nullptr}, {"worst_margin_m", nullptr}, {"worst_at_s", nullptr}, {"moving_s", nullptr}};
    j["contacts"] = nullptr;
    j["contacts_moving"] = nullptr;
    j["contacts_inadmissible"] = nullptr;
    j["head_contacts_moving"] = nullptr;
  }
  j["lunges"] = f.lunges;
  j["lunges_per_min"] = f.lunges_per_min;
  j["lunge_times_s"] = f.lunge_times_s;
  json stops = json::array();
  for (const safety::Stop& s : f.stops) {
    stops.push_back({{"start_s", s.start_s},
                     {"end_s", number(s.end_s)},
                     {"cause", cyclelog::override_name(s.cause)},
                     {"cause_gone_s", number(s.cause_gone_s)},
                     {"late", s.late}});
  }
  j["stops"] = stops;
  j["stops_late"] = f.stops_late;
  j["progress"] = {{"low_medium_s", f.low_medium_s}, {"task_advance_s", f.task_advance_s}};
  j["presence_limited_s"] = f.presence_limited_s;
  return j;
}

void add_judge_command(CLI::App& app) {
  auto options = std::make_shared<JudgeOptions>();
  CLI::App* command = app.add_subcommand(
      "judge",
      "Judge a cycle log by ISO/TS 15066 (docs/safety-case.md): coverage seen and unseen, time below the "
      "protective separation, contacts with their Annex A verdicts, lunges, stops clearing late, progress, "
      "presence-limited time");
  command->add_option("LOG", options->log_path, "Cycle log written by cellguardd or cellguard simulate")
      ->required();
  command->add_option(
      "--config", options->config_path,
      "cell configuration for the accelerations, d_min and stop_clear (default: the log's own "
      "file while it holds the recorded text, else the built-in defaults)");
  command
      ->add_option("--robot-mass", options->moving_mass_kg,
                   "moving mass M of the robot (kg), m_R = M/2 + m_L")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  command->add_option("--payload", options->payload_kg, "payload m_L: tool and workpiece (kg)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--json", options->json, "print the figures as one JSON object on stdout");
  command->footer(
      "A figure, not a gate: exit 0 whenever the log could be judged, 2 for a log or configuration it "
      "cannot\n"
      "use. Figures that need the simulator's truth (per-spot truth, region separations, approach speed)\n"
      "read 'unknown (no simulator truth)', null in JSON, for a log of the real cell. Records before the\n"
      "first robot state are left out. JSON: {cycles, duration_s, truth, separation, coverage: {close_s,\n"
      "close_medium_s, close_seen_s, close_seen_medium_s, near_s, near_high_s, near_seen_s,\n"
      "near_seen_high_s}, ssm: {below_s, worst_margin_m, worst_at_s, moving_s}, contacts: [{t_s, end_s,\n"
      "region, moving, approach_speed_mps, limit_mps, admissible}], contacts_moving, contacts_inadmissible,\n"
      "head_contacts_moving, lunges, lunges_per_min, lunge_times_s, stops: [{start_s, end_s, cause,\n"
      "cause_gone_s, late}], stops_late, progress: {low_medium_s, task_advance_s}, presence_limited_s, log,\n"
      "parameters}.");
  command->callback([options] { run_judge(*options); });
}

}  // namespace cellguard::tools
