#include "tools/cli/export_command.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "control/cycle.hpp"
#include "drivers/cyclelog/log_codes.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/sensing/reading.hpp"

namespace cellguard::tools {
namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

struct ExportOptions {
  std::string log_path;
  std::string csv_path;
  bool relative_time = false;
};

[[noreturn]] void refuse(const std::string& message, int code) {
  std::cerr << "cellguard export: " << message << '\n';
  throw CLI::RuntimeError(code);
}

// Spot columns are named by spot id (d<id>, fate<id>), like override_spot and cdf_n_spot.
void write_header_row(std::ostream& out, const cyclelog::LogHeader& header, int spots) {
  out << "t,level,cdf_n,m,f,e_pos,e_ori";
  for (int j = 1; j <= 6; ++j) out << ",q" << j;
  for (int j = 1; j <= 6; ++j) out << ",qd" << j;
  for (int i = 0; i < spots; ++i) out << ",d" << spot_label(header, i);
  out << ",min_sep,override,override_spot,cdf_n_spot,phase,task_time,hold,limited";
  // The fates and then the measured state go last so that the columns of earlier versions keep their
  // positions up to `phase`.
  for (int i = 0; i < spots; ++i) out << ",fate" << spot_label(header, i);
  for (int j = 1; j <= 6; ++j) out << ",q_measured" << j;
  for (int j = 1; j <= 6; ++j) out << ",qd_measured" << j;
  // Log format 3: the simulator's truth (empty without it).
  for (int i = 0; i < spots; ++i) out << ",truth" << spot_label(header, i);
  for (std::size_t k = 0; k < cyclelog::kBodyParts; ++k) {
    out << ",sep_" << cyclelog::body_part_name(static_cast<std::uint8_t>(k));
  }
  out << ",approach_speed";
  // Log format 6: where each beam meets a person, that point's distance from the robot.
  for (int i = 0; i < spots; ++i) out << ",truth_sep" << spot_label(header, i);
  out << '\n';
}

void write_row(std::ostream& out, const cyclelog::LogHeader& header, const cyclelog::CycleRecord& r,
               int spots, bool simulated, double t0) {
  out << format_double(r.t_s - t0) << ',' << cyclelog::level_name(r.level) << ',' << format_double(r.cdf_n)
      << ',' << format_double(r.m) << ',' << format_double(r.f) << ','
      << format_double(position_error_norm(r)) << ',' << format_double(orientation_error_norm(r));
  for (const double q : r.q_ref) out << ',' << format_double(q);
  for (const double qd : r.qd_ref) out << ',' << format_double(qd);
  for (int i = 0; i < spots; ++i) {
    out << ',';
    double d = 0.0;
    if (spot_distance(r, static_cast<std::size_t>(i), d)) out << format_double(d);
  }
  out << ',';
  if (simulated && !std::isnan(r.min_separation_m)) out << format_double(r.min_separation_m);
  out << ',' << cyclelog::override_name(r.override_reason) << ',';
  if (r.override_spot >= 0) out << spot_label(header, r.override_spot);
  out << ',';
  if (r.cdf_n_spot >= 0) out << spot_label(header, r.cdf_n_spot);
  out << ',' << cyclelog::phase_name(r.phase) << ',' << format_double(r.task_time_s) << ','
      << (r.hold ? 1 : 0) << ',';
  // Why the reference was slowed (joints, presence), empty when it was not. Several reasons are joined by
  // commas: quoted, as CSV quotes a field that holds its separator.
  char reasons[32];
  control::limit_reasons_text(r.limit_reasons, reasons, sizeof reasons);
  const bool several = std::strchr(reasons, ',') != nullptr;
  out << (several ? "\"" : "") << reasons << (several ? "\"" : "");
  for (int i = 0; i < spots; ++i) {
    out << ',';
    // Empty when the record has no fate for the spot (fewer entries than the header's spots).
    if (static_cast<std::size_t>(i) < r.fate.size())
      out << cyclelog::fate_name(r.fate[static_cast<std::size_t>(i)]);
  }
  for (const double q : r.q) out << ',' << format_double(q);
  for (const double qd : r.qd) out << ',' << format_double(qd);
  for (int i = 0; i < spots; ++i) {
    out << ',';
    if (static_cast<std::size_t>(i) < r.truth.size())
      out << cyclelog::truth_name(r.truth[static_cast<std::size_t>(i)]);
  }
  // NaN: no truth (a real log, a log of format 1 or 2); +inf: nobody in the cell.
  for (const double sep : r.sep_region) {
    out << ',';
    if (!std::isnan(sep)) out << format_double(sep);
  }
  out << ',';
  if (!std::isnan(r.approach_speed_mps)) out << format_double(r.approach_speed_mps);
  // Empty where the beam meets no person, and for logs before format 6.
  for (int i = 0; i < spots; ++i) {
    out << ',';
    const auto at = static_cast<std::size_t>(i);
    if (at < r.truth_separation_m.size() && !std::isnan(r.truth_separation_m[at]))
      out << format_double(r.truth_separation_m[at]);
  }
  out << '\n';
}

void run_export(const ExportOptions& options) {
  std::unique_ptr<cyclelog::LogReader> reader;
  try {
    reader = std::make_unique<cyclelog::LogReader>(options.log_path);
  } catch (const cyclelog::LogError& e) {
    refuse(e.what(), kExitBadInput);
  }
  const cyclelog::LogHeader& header = reader->header();
  const int spots = std::clamp(header.spot_count, 0, static_cast<int>(cyclelog::kMaxSpots));
  const bool simulated = header.source == static_cast<std::uint8_t>(cyclelog::LogSource::kSimulate);

  const bool to_stdout = options.csv_path == "-";
  const std::string temporary = options.csv_path + ".tmp";
  std::ofstream file;
  if (!to_stdout) {
    file.open(temporary, std::ios::trunc);
    if (!file) refuse(options.csv_path + ": cannot be written", kExitFailure);
  }
  std::ostream& out = to_stdout ? std::cout : file;
  write_header_row(out, header, spots);

  std::uint64_t rows = 0;
  bool first = true;
  double t0 = 0.0;
  try {
    for (cyclelog::LogReader::Item item; (item = reader->next()) != cyclelog::LogReader::Item::kEnd;) {
      if (item != cyclelog::LogReader::Item::kRecord) continue;
      if (first && options.relative_time) t0 = reader->record().t_s;
      first = false;
      write_row(out, header, reader->record(), spots, simulated, t0);
      ++rows;
    }
  } catch (const cyclelog::LogError& e) {
    // Keep what was read: a damaged log still exports up to the damage.
    std::cerr << "cellguard export: warning: " << e.what() << "; exported the " << rows
              << " records before it\n";
  }
  out.flush();
  if (!to_stdout) {
    file.close();
    std::error_code error;
    if (!file) {
      std::filesystem::remove(temporary, error);
      refuse(options.csv_path + ": cannot be written", kExitFailure);
    }
    std::filesystem::rename(temporary, options.csv_path, error);
    if (error) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      refuse(options.csv_path + ": cannot be written (" + error.message() + ")", kExitFailure);
    }
  } else if (!out) {
    refuse("standard output cannot be written", kExitFailure);
  }
  if (reader->truncated()) {
    std::cerr << "cellguard export: warning: " << options.log_path << " is truncated ("
              << reader->file_bytes() - reader->valid_bytes()
              << " bytes of a partial sample at the end were ignored); exported " << rows << " records\n";
  }
  if (!to_stdout) std::cerr << "cellguard export: wrote " << rows << " rows to " << options.csv_path << '\n';
}

}  // namespace

std::string spot_label(const cyclelog::LogHeader& header, int index) {
  if (index >= 0 && static_cast<std::size_t>(index) < header.spot_ids.size())
    return std::to_string(header.spot_ids[static_cast<std::size_t>(index)]);
  return std::to_string(index + 1);
}

std::string format_double(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

bool spot_distance(const cyclelog::CycleRecord& record, std::size_t spot, double& distance_m) {
  if (spot >= record.distance_m.size() || spot >= record.spot_status.size()) return false;
  const auto status = static_cast<sensing::SpotStatus>(record.spot_status[spot]);
  if (status != sensing::SpotStatus::kValid && status != sensing::SpotStatus::kMinRange) return false;
  distance_m = record.distance_m[spot];
  return std::isfinite(distance_m);
}

double position_error_norm(const cyclelog::CycleRecord& record) {
  return std::hypot(record.e_pos[0], record.e_pos[1], record.e_pos[2]);
}

double orientation_error_norm(const cyclelog::CycleRecord& record) {
  return std::hypot(record.e_ori[0], record.e_ori[1], record.e_ori[2]);
}

void add_export_command(CLI::App& app) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* command = app.add_subcommand("export", "Export a cycle log as CSV, one row per control cycle");
  command->add_option("LOG", options->log_path, "Cycle log written by cellguardd or cellguard simulate")
      ->required();
  command->add_option("--csv", options->csv_path, "CSV file to write ('-': standard output)")->required();
  command->add_flag("--relative-time", options->relative_time,
                    "Column t counts from the first record instead of the cycle clock");
  command->footer(
      "Columns: t (s), level (low|medium|high|stop), cdf_n, m, f, e_pos (|position error|, m), e_ori\n"
      "(|orientation error|, rad), q1..q6 (rad) and qd1..qd6 (rad/s) as commanded, d<id> per spot id "
      "(filtered spot\n"
      "distances, m; empty when nothing is in range or the spot is faulty), min_sep (the simulator's true\n"
      "separation, m; empty for real logs), override (empty or the reason), then override_spot, cdf_n_spot "
      "(spot ids),\n"
      "phase, task_time (the task trajectory's own clock, s: it advances only while the task runs),\n"
      "hold, limited (why the reference was slowed: joints, presence or \"joints,presence\"; empty when\n"
      "it was not), fate<id> per spot (what became of each spot's reading: person, cell, self, none\n"
      "or fault), q_measured1..6 (rad) and qd_measured1..6 (rad/s), the robot state the cycle received,\n"
      "and last truth<id> per spot (the simulator's truth, what the beam hits first: "
      "person:head, person:torso,\n"
      "person:arm, person:leg, robot, cell or none), sep_head, sep_torso, sep_arm, sep_leg (each body\n"
      "region's true separation from the robot, m; inf with nobody in the cell) and approach_speed (m/s,\n"
      "of the robot's point nearest to a person, positive towards the person), and truth_sep<id> per\n"
      "spot (where its beam meets a person, that point's distance from the robot's surface, m; empty\n"
      "where it meets none and before log format 6); the truth columns are\n"
      "empty for real logs and logs of format 1 and 2. Numbers are printed so that they read back\n"
      "exactly. A truncated log exports its whole records and warns.");
  command->callback([options] { run_export(*options); });
}

}  // namespace cellguard::tools
