#include "tools/cli/replay_command.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "control/build_info.hpp"
#include "daemon/config/controller_config.hpp"
#include "drivers/cyclelog/log_codes.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "tools/cli/arguments.hpp"
#include "tools/cli/export_command.hpp"
#include "tools/cli/judge_command.hpp"
#include "tools/replay/log_replay.hpp"
#include "tools/replay/recorded_config.hpp"
#include "tools/safety/iso15066_oracle.hpp"

namespace cellguard::tools {
namespace {

constexpr int kExitDiverged = 1;
constexpr int kExitBadInput = 2;

struct ReplayOptions {
  std::string log_path;
  std::string config_path;
  std::string scenario_path;
  std::string out_path;
  std::string report_path;
  bool json = false;
  bool quiet = false;
  bool exact = false;  // bit for bit also for a log of another build
};

[[noreturn]] void refuse(const std::string& message) {
  std::cerr << "cellguard replay: " << message << '\n';
  throw CLI::RuntimeError(kExitBadInput);
}

// The texts the log's reloads recorded (config_snapshot), per file: a file that a reload changed holds one
// of them now.
struct ReloadedTexts {
  std::vector<std::string> config;
  std::vector<std::string> scenario;
};

ReloadedTexts reloaded_texts(const std::string& log_path) {
  ReloadedTexts texts;
  cyclelog::LogReader reader(log_path);
  while (reader.next() != cyclelog::LogReader::Item::kEnd) {
  }
  for (const std::int64_t version : reader.config_snapshot_versions()) {
    const cyclelog::ConfigSnapshot& s = *reader.config_snapshot(version);
    texts.config.emplace_back(s.config_text.view());
    texts.scenario.emplace_back(s.scenario_text.view());
  }
  return texts;
}

// The file a replay runs with: the one given on the command line (a what-if when its text differs from
// the recorded one), else the recorded file, which must still hold the recorded text or a text that a
// reload recorded in the log gave it (then the recorded text is replayed, `from_log`).
struct ChosenFile {
  std::string path;
  bool what_if = false;
  bool from_log = false;
};

ChosenFile choose_file(const char* what, const std::string& given, std::string_view recorded_path,
                       std::string_view recorded_text, const char* option,
                       const std::function<const std::vector<std::string>&()>& reloaded) {
  if (!given.empty()) {
    if (!std::filesystem::is_regular_file(given))
      refuse(std::string(option) + ": " + given + ": no such file");
    return {given, read_text_file(given) != recorded_text, false};
  }
  const std::string path(recorded_path);
  if (path.empty()) return {};
  if (!std::filesystem::is_regular_file(path)) {
    refuse("the recorded " + std::string(what) + " " + path + " is not there any more; give " + option +
           " FILE to replay through another one (a what-if)");
  }
  const std::string now = read_text_file(path);
  if (now == recorded_text) return {path, false, false};
  const std::vector<std::string>& texts = reloaded();
  if (std::find(texts.begin(), texts.end(), now) != texts.end()) return {path, false, true};
  refuse("the recorded " + std::string(what) + " " + path + " has changed since the log was written; give " +
         option +
         " FILE to replay through it as a what-if, or restore the recorded text (cellguard export shows "
         "nothing of it; the log's header holds it verbatim)");
}

bool same_build(const cyclelog::LogHeader& header) {
  const BuildInfo& b = build_info();
  return header.build_commit.view() == b.git_commit && header.build_compiler.view() == b.compiler &&
         header.build_type.view() == b.build_type && header.build_flags.view() == b.cxx_flags &&
         header.build_version.view() == b.version;
}

std::string level_name(std::size_t level) { return cyclelog::level_name(static_cast<std::uint8_t>(level)); }

void print_summary(std::ostream& out, const replay::ReplaySummary& s, bool what_if) {
  out << s.records << " records, " << s.checked << " checked, " << s.divergent_cycles << " divergent\n";
  if (s.reloads_followed > 0) {
    out << s.reloads_followed << " reload" << (s.reloads_followed > 1 ? "s" : "")
        << " replayed through the configuration the log recorded\n";
  }
  if (s.first) {
    const auto print = [&](const char* which, const replay::Divergence& d) {
      out << which << " divergence: cycle " << d.cycle << ", t = " << format_double(d.t_s) << " s, "
          << d.difference.field << ": recorded " << format_double(d.difference.recorded) << ", replayed "
          << format_double(d.difference.replayed) << '\n';
    };
    print("first", *s.first);
    if (what_if) print("last", *s.last);
    out << "divergent cycles by field:";
    for (const auto& [field, cycles] : s.cycles_by_field) out << ' ' << field << ' ' << cycles;
    out << '\n';
  }
  if (what_if || s.first) {
    out << "time per level (s), recorded -> replayed:";
    for (std::size_t l = 0; l < s.recorded_levels.size(); ++l) {
      char line[96];
      std::snprintf(line, sizeof line, " %s %.3f -> %.3f", level_name(l).c_str(), s.recorded_levels[l],
                    s.replayed_levels[l]);
      out << line;
    }
    out << '\n';
    char line[200];
    std::snprintf(line, sizeof line, "largest change: q_ref %.3g rad, m %.3g, f %.3g, CDF_n %.3g\n",
                  s.max_q_ref_change, s.max_m_change, s.max_f_change, s.max_cdf_n_change);
    out << line;
  }
  for (const std::string& why : s.unchecked) out << "not checked: " << why << '\n';
  for (const std::string& what : s.lacks) out << "older log: " << what << '\n';
}

nlohmann::json to_json(const replay::ReplaySummary& s, bool what_if, bool exact, bool truncated) {
  nlohmann::json j;
  j["records"] = s.records;
  j["checked"] = s.checked;
  j["divergent_cycles"] = s.divergent_cycles;
  j["reloads_followed"] = s.reloads_followed;
  j["what_if"] = what_if;
  j["match"] = exact ? "exact" : "tolerant";
  j["truncated"] = truncated;
  const auto divergence = [](const std::optional<replay::Divergence>& d) {
    if (!d) return nlohmann::json();
    return nlohmann::json{{"cycle", d->cycle},
                          {"t_s", d->t_s},
                          {"field", d->difference.field},
                          {"recorded", d->difference.recorded},
                          {"replayed", d->difference.replayed}};
  };
  j["first_divergence"] = divergence(s.first);
  j["last_divergence"] = divergence(s.last);
  j["divergent_cycles_by_field"] = s.cycles_by_field;
  nlohmann::json levels;
  for (std::size_t l = 0; l < s.recorded_levels.size(); ++l) {
    levels[level_name(l)] = {{"recorded_s", s.recorded_levels[l]}, {"replayed_s", s.replayed_levels[l]}};
  }
  j["levels"] = levels;
  j["largest_change"] = {{"q_ref_rad", s.max_q_ref_change},
                         {"m", s.max_m_change},
                         {"f", s.max_f_change},
                         {"cdf_n", s.max_cdf_n_change}};
  j["not_checked"] = s.unchecked;
  j["older_log"] = s.lacks;
  return j;
}

void write_report_header(std::ostream& out) {
  out << "cycle,t,level_recorded,level_replayed,cdf_n_recorded,cdf_n_replayed,m_recorded,m_replayed,"
         "f_recorded,f_replayed,q_ref_change,differing_fields\n";
}

void write_report_row(std::ostream& out, const cyclelog::CycleRecord& recorded,
                      const cyclelog::CycleRecord& replayed, double dq,
                      const std::vector<replay::FieldDifference>& diff) {
  out << recorded.cycle << ',' << format_double(recorded.t_s) << ',' << cyclelog::level_name(recorded.level)
      << ',' << cyclelog::level_name(replayed.level) << ',' << format_double(recorded.cdf_n) << ','
      << format_double(replayed.cdf_n) << ',' << format_double(recorded.m) << ',' << format_double(replayed.m)
      << ',' << format_double(recorded.f) << ',' << format_double(replayed.f) << ',' << format_double(dq)
      << ',';
  for (std::size_t i = 0; i < diff.size(); ++i) out << (i ? ";" : "") << diff[i].field;
  out << '\n';
}

int run_replay(const ReplayOptions& options) {
  std::unique_ptr<cyclelog::LogReader> reader;
  try {
    reader = std::make_unique<cyclelog::LogReader>(options.log_path);
  } catch (const cyclelog::LogError& e) {
    refuse(e.what());
  }
  const cyclelog::LogHeader& header = reader->header();
  std::optional<ReloadedTexts> reloaded;  // read on demand: only a changed file needs them
  const auto reloaded_of = [&](bool config_file) -> const std::vector<std::string>& {
    try {
      if (!reloaded) reloaded = reloaded_texts(options.log_path);
    } catch (const cyclelog::LogError& e) {
      refuse(e.what());
    }
    return config_file ? reloaded->config : reloaded->scenario;
  };
  const ChosenFile config_file =
      choose_file("configuration", options.config_path, header.config_path.view(), header.config_text.view(),
                  "--config", [&]() -> const std::vector<std::string>& { return reloaded_of(true); });
  if (config_file.path.empty()) refuse("the log names no configuration file; give --config FILE");
  const ChosenFile scenario_file =
      choose_file("scenario", options.scenario_path, header.scenario_path.view(), header.scenario_text.view(),
                  "--scenario", [&]() -> const std::vector<std::string>& { return reloaded_of(false); });
  const bool what_if = config_file.what_if || scenario_file.what_if;
  const bool other_build = !same_build(header);
  const bool exact = options.exact || !other_build;

  std::unique_ptr<control::ControllerConfig> config;
  try {
    // A file that a reload in the log changed since: the header's text, as the run started with it.
    config = config_file.from_log || scenario_file.from_log
                 ? replay::load_recorded_config(config_file.path, header.config_text.view(),
                                                scenario_file.path, header.scenario_text.view())
                 : std::make_unique<control::ControllerConfig>(
                       config::load_controller_config(config_file.path, scenario_file.path));
  } catch (const std::exception& e) {
    refuse(e.what());
  }
  if (static_cast<std::size_t>(header.spot_count) != config->cell.spots.spots.size() && !what_if) {
    refuse("the log has " + std::to_string(header.spot_count) + " spots, its configuration now " +
           std::to_string(config->cell.spots.spots.size()) + ": a file it names has changed");
  }

  std::ostream& text = options.json ? std::cerr : std::cout;
  text << "replay of " << options.log_path << " through " << config_file.path
       << (scenario_file.path.empty() ? "" : " and " + scenario_file.path)
       << (what_if ? " (what-if: not the recorded configuration)" : "") << '\n';
  if (other_build) {
    text << "the log was written by another build (" << header.build_version.view() << ", commit "
         << header.build_commit.view() << ", " << header.build_compiler.view() << ", "
         << header.build_type.view() << "): "
         << (exact ? "--exact: every output must still match bit for bit\n"
                   : "doubles are compared within the tolerances of docs/replay.md\n");
  }

  replay::LogReplay replay(*config, exact ? replay::Match::kExact : replay::Match::kTolerant,
                           header.period_s);
  replay.set_format_version(header.format_version);
  // A reload: on through the configuration the log recorded for it (not in a what-if, which replays
  // through one configuration).
  std::vector<std::unique_ptr<control::ControllerConfig>> reloaded_configs;
  replay.set_config_source([&](std::int64_t version, std::string& why) -> const control::ControllerConfig* {
    const cyclelog::ConfigSnapshot* snapshot = reader->config_snapshot(version);
    if (what_if) {
      why = "a what-if replays through one configuration";
      return nullptr;
    }
    if (snapshot == nullptr) {
      why = "the log does not hold configuration version " + std::to_string(version);
      return nullptr;
    }
    try {
      reloaded_configs.push_back(
          replay::load_recorded_config(snapshot->config_path.view(), snapshot->config_text.view(),
                                       snapshot->scenario_path.view(), snapshot->scenario_text.view()));
    } catch (const std::exception& e) {
      why = std::string("its configuration cannot be loaded: ") + e.what();
      return nullptr;
    }
    return reloaded_configs.back().get();
  });
  if (header.file_index > 0) {
    replay.stop_checking(
        "the log is file " + std::to_string(header.file_index) +
        " of a rotated recording: the controller's state at its start is in the file before it");
  }

  std::vector<std::uint8_t> buffer;
  std::unique_ptr<cyclelog::LogWriter> writer;
  if (!options.out_path.empty()) {
    buffer.resize(std::max<std::size_t>(cyclelog::LogWriter::min_buffer_bytes(), 1 << 20));
    writer = std::make_unique<cyclelog::LogWriter>(buffer);
    try {
      if (writer->open(options.out_path, header) != cyclelog::WriteStatus::kOk) {
        refuse(options.out_path + ": cannot write the log header");
      }
    } catch (const cyclelog::LogError& e) {
      refuse(e.what());
    }
  }
  std::ofstream report;
  if (!options.report_path.empty()) {
    report.open(options.report_path);
    if (!report) refuse(options.report_path + ": cannot be written");
    write_report_header(report);
  }

  // The safety case of the recorded outputs and of the replayed ones, both with the log's truth: the robot
  // moved as recorded, so a what-if's figures are those of its levels over the recorded motion (open loop).
  const safety::OracleParams oracle_params = safety::oracle_params(*config);
  safety::Iso15066Oracle recorded_case(oracle_params, header.period_s);
  safety::Iso15066Oracle replayed_case(oracle_params, header.period_s);
  bool robot_seen = false;  // as cellguard judge: from the first robot state on

  std::int64_t written_config_version = 1;  // the header's
  int next_progress = 1;
  const std::uint64_t file_bytes = std::max<std::uint64_t>(reader->file_bytes(), 1);
  try {
    for (cyclelog::LogReader::Item item; (item = reader->next()) != cyclelog::LogReader::Item::kEnd;) {
      if (item == cyclelog::LogReader::Item::kEvent) {
        replay.event(reader->event());
        if (writer) writer->write(reader->event());
        continue;
      }
      const cyclelog::CycleRecord& replayed = replay.replay(reader->record());
      // LOG2 holds the reloads' configurations too, before their first records, as the daemon's log does.
      if (const cyclelog::ConfigSnapshot* snapshot = reader->config_snapshot(replayed.config_version);
          writer && snapshot != nullptr && replayed.config_version > written_config_version) {
        written_config_version = replayed.config_version;
        if (writer->write(*snapshot) != cyclelog::WriteStatus::kOk)
          refuse(options.out_path + ": write failed");
      }
      if (writer && writer->write(replayed) != cyclelog::WriteStatus::kOk) {
        refuse(options.out_path + ": write failed");
      }
      robot_seen = robot_seen || reader->record().robot_fresh;
      if (robot_seen) {
        recorded_case.add(reader->record());
        replayed_case.add(replayed);
      }
      if (report.is_open())
        write_report_row(report, reader->record(), replayed, replay.last_q_ref_change(),
                         replay.last_differences());
      if (!options.quiet &&
          reader->valid_bytes() * 10 >= static_cast<std::uint64_t>(next_progress) * file_bytes) {
        std::fprintf(stderr, "replay: %3d %% (%llu records)\n", next_progress * 10,
                     static_cast<unsigned long long>(replay.summary().records));
        ++next_progress;
      }
    }
  } catch (const cyclelog::LogError& e) {
    replay.stop_checking(std::string("the log could not be read on: ") + e.what());
  }
  if (reader->truncated()) {
    replay.stop_checking("the log ends inside a sample (truncated: " + std::to_string(reader->valid_bytes()) +
                         " of " + std::to_string(reader->file_bytes()) +
                         " bytes whole); replayed up to its last whole record");
  }
  if (reader->skipped_samples() > 0) {
    replay.stop_checking(std::to_string(reader->skipped_samples()) +
                         " samples of types this build does not know were skipped");
  }
  if (writer && writer->close() != cyclelog::WriteStatus::kOk) refuse(options.out_path + ": write failed");
  if (report.is_open() && !report.flush()) refuse(options.report_path + ": write failed");

  const replay::ReplaySummary& summary = replay.summary();
  print_summary(text, summary, what_if);
  const safety::SafetyCase recorded_figures = recorded_case.result();
  const safety::SafetyCase replayed_figures = replayed_case.result();
  if (what_if) {
    text << "recorded outputs:\n";
    safety::print_safety_case(text, recorded_figures);
    text << "replayed outputs (the log's truth and motion with the replayed levels):\n";
    safety::print_safety_case(text, replayed_figures);
  }
  int code = 0;
  if (summary.checked == 0) {
    std::cerr << "cellguard replay: no cycle could be checked\n";
    code = kExitBadInput;
  } else if (summary.divergent_cycles > 0) {
    text << (what_if ? "the what-if changed the outputs\n" : "DIVERGED\n");
    code = kExitDiverged;
  } else {
    text << (what_if ? "the what-if changed nothing\n"
                     : (exact ? "every checked cycle matched bit for bit\n"
                              : "every checked cycle matched within the tolerances\n"));
  }
  if (options.json) {
    nlohmann::json j = to_json(summary, what_if, exact, reader->truncated());
    j["safety_case"] = {{"recorded", safety_case_json(recorded_figures)},
                        {"replayed", safety_case_json(replayed_figures)}};
    std::cout << j.dump(2) << std::endl;
  }
  return code;
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto options = std::make_shared<ReplayOptions>();
  CLI::App* command = app.add_subcommand(
      "replay",
      "Run the safety controller again over a cycle log's recorded inputs and compare every cycle's outputs "
      "with the recorded ones, bit for bit (a log of another build: within tolerances, unless --exact) (exit "
      "0: all matched, 1: a divergence, 2: unusable log or configuration)");
  command->add_option("log", options->log_path, "cycle log of cellguardd or cellguard simulate")->required();
  command->add_option("--config", options->config_path,
                      "cell configuration to replay through (default: the recorded one, which must be "
                      "unchanged); another one makes a what-if");
  command->add_option("--scenario", options->scenario_path,
                      "scenario (task) to replay with (default: the recorded one, if any)");
  command->add_option("--out", options->out_path, "write a log with the replayed outputs (for plot/export)");
  command->add_option("--report", options->report_path,
                      "CSV, one row per record: recorded and replayed level, CDF_n, m, f, the largest q_ref "
                      "change and the differing fields");
  command->add_flag("--exact", options->exact,
                    "every output bit for bit equal also when another build wrote the log (the proof that a "
                    "change keeps behaviour); default: within the tolerances of docs/replay.md then");
  command->add_flag("--json", options->json, "print the summary as one JSON object on stdout");
  command->add_flag("--quiet", options->quiet, "no progress on stderr");
  command->callback([options] {
    const int code = run_replay(*options);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace cellguard::tools
