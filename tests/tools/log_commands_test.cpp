// `cellguard export` and `cellguard plot` through the real executable, on synthetic cycle logs; the plot's
// data and script through their functions.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "control/detection.hpp"
#include "drivers/cyclelog/log_codes.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "drivers/sensing/reading.hpp"
#include "tests/cyclelog/synthetic_log.hpp"
#include "tests/support/run_command.hpp"
#include "tools/cli/plot_command.hpp"

namespace cellguard::tools {
namespace {

namespace fs = std::filesystem;
using cyclelog::LogSource;

using cellguard::testing::CommandResult;

CommandResult run(const std::string& args, const std::string& environment = "") {
  return cellguard::testing::run_program("cellguard", args, environment);
}

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("log_commands_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// CSV cells; a quoted cell may hold the separator (limited "joints,presence").
std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == separator && !quoted) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  if (line.empty()) cells.clear();
  return cells;
}

struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv read_csv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  if (std::getline(in, line)) csv.columns = split(line, ',');
  while (std::getline(in, line)) csv.rows.push_back(split(line, ','));
  return csv;
}

// Spot columns and spot numbers are the spot ids of the log's header (the synthetic log's ids are 100 + i).
std::string spot_id(int index) {
  static const auto header = std::make_unique<cyclelog::LogHeader>(cyclelog::testing::synthetic_header());
  return std::to_string(header->spot_ids[static_cast<std::size_t>(index)]);
}

std::vector<std::string> expected_leading_columns(int spots) {
  std::vector<std::string> c{"t", "level", "cdf_n", "m", "f", "e_pos", "e_ori"};
  for (int j = 1; j <= 6; ++j) c.push_back("q" + std::to_string(j));
  for (int j = 1; j <= 6; ++j) c.push_back("qd" + std::to_string(j));
  for (int i = 0; i < spots; ++i) c.push_back("d" + spot_id(i));
  c.emplace_back("min_sep");
  c.emplace_back("override");
  return c;
}

std::uint64_t bits(double value) { return std::bit_cast<std::uint64_t>(value); }

bool gnuplot_installed() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

constexpr int kRecords = 120;

TEST(ExportCommand, ColumnsAreNamedExactlyInOrder) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, kRecords);
  const CommandResult r = run("export " + log + " --csv " + dir.file("run.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Csv csv = read_csv(dir.file("run.csv"));
  const auto expected = expected_leading_columns(cyclelog::testing::kSpots);
  ASSERT_GE(csv.columns.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(csv.columns[i], expected[i]) << "column " << i;
  for (const auto& row : csv.rows) ASSERT_EQ(row.size(), csv.columns.size());
}

TEST(ExportCommand, OneRowPerRecordWithExactValuesAndEmptyCells) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, kRecords, LogSource::kSimulate);
  const CommandResult r = run("export " + log + " --csv " + dir.file("run.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Csv csv = read_csv(dir.file("run.csv"));
  ASSERT_EQ(csv.rows.size(), static_cast<std::size_t>(kRecords));  // events are not rows

  int empty_distances = 0;
  int stops = 0;
  for (int k = 0; k < kRecords; ++k) {
    const auto& row = csv.rows[static_cast<std::size_t>(k)];
    const cyclelog::CycleRecord rec = cyclelog::testing::synthetic_record(k, LogSource::kSimulate);
    EXPECT_EQ(bits(std::strtod(row[csv.column("t")].c_str(), nullptr)), bits(rec.t_s));
    EXPECT_EQ(bits(std::strtod(row[csv.column("cdf_n")].c_str(), nullptr)), bits(rec.cdf_n));
    EXPECT_EQ(bits(std::strtod(row[csv.column("m")].c_str(), nullptr)), bits(rec.m));
    EXPECT_EQ(bits(std::strtod(row[csv.column("f")].c_str(), nullptr)), bits(rec.f));
    for (int j = 0; j < 6; ++j) {
      const auto sj = std::to_string(j + 1);
      EXPECT_EQ(bits(std::strtod(row[csv.column("q" + sj)].c_str(), nullptr)), bits(rec.q_ref[j]));
      EXPECT_EQ(bits(std::strtod(row[csv.column("qd" + sj)].c_str(), nullptr)), bits(rec.qd_ref[j]));
      EXPECT_EQ(bits(std::strtod(row[csv.column("q_measured" + sj)].c_str(), nullptr)), bits(rec.q[j]));
      EXPECT_EQ(bits(std::strtod(row[csv.column("qd_measured" + sj)].c_str(), nullptr)), bits(rec.qd[j]));
    }
    EXPECT_EQ(bits(std::strtod(row[csv.column("e_pos")].c_str(), nullptr)),
              bits(std::hypot(rec.e_pos[0], rec.e_pos[1], rec.e_pos[2])));
    EXPECT_EQ(bits(std::strtod(row[csv.column("e_ori")].c_str(), nullptr)),
              bits(std::hypot(rec.e_ori[0], rec.e_ori[1], rec.e_ori[2])));
    EXPECT_EQ(row[csv.column("level")], cyclelog::level_name(rec.level));
    for (int i = 0; i < cyclelog::testing::kSpots; ++i) {
      const std::string& cell = row[csv.column("d" + spot_id(i))];
      const auto status = static_cast<sensing::SpotStatus>(rec.spot_status[static_cast<std::size_t>(i)]);
      if (status == sensing::SpotStatus::kValid) {
        EXPECT_EQ(bits(std::strtod(cell.c_str(), nullptr)),
                  bits(rec.distance_m[static_cast<std::size_t>(i)]));
      } else {
        EXPECT_EQ(cell, "") << "cycle " << k << " spot " << i;
        ++empty_distances;
      }
    }
    const std::string& min_sep = row[csv.column("min_sep")];
    if (std::isinf(rec.min_separation_m)) {
      EXPECT_EQ(min_sep, "inf");
    } else {
      EXPECT_EQ(bits(std::strtod(min_sep.c_str(), nullptr)), bits(rec.min_separation_m));
    }
    const std::string& override_cell = row[csv.column("override")];
    if (rec.override_reason == 0) {
      EXPECT_EQ(override_cell, "");
    } else {
      EXPECT_EQ(override_cell, "minimum_range");
      EXPECT_EQ(row[csv.column("override_spot")], rec.override_spot >= 0 ? spot_id(rec.override_spot) : "");
      ++stops;
    }
  }
  EXPECT_GT(empty_distances, 0);
  EXPECT_GT(stops, 0);
}

TEST(ExportCommand, RealLogsLeaveMinSepEmpty) {
  TempDir dir;
  const std::string log = dir.file("real.cglog");
  cyclelog::testing::write_synthetic_log(log, 10, LogSource::kDaemon);
  ASSERT_EQ(run("export " + log + " --csv " + dir.file("real.csv")).exit_code, 0);
  const Csv csv = read_csv(dir.file("real.csv"));
  ASSERT_EQ(csv.rows.size(), 10u);
  for (const auto& row : csv.rows) EXPECT_EQ(row[csv.column("min_sep")], "");
}

TEST(ExportCommand, TruncatedLogExportsItsWholeRecordsAndWarns) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, 20);
  fs::resize_file(log, fs::file_size(log) - 7);  // the writer died in the middle of the last record
  const CommandResult r = run("export " + log + " --csv " + dir.file("run.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("truncated"), std::string::npos) << r.out;
  EXPECT_EQ(read_csv(dir.file("run.csv")).rows.size(), 19u);
}

TEST(ExportCommand, MissingOrForeignFilesFailWithOneLine) {
  TempDir dir;
  CommandResult r = run("export " + dir.file("nope.cglog") + " --csv " + dir.file("out.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("nope.cglog"), std::string::npos) << r.out;

  const std::string text = dir.file("notes.txt");
  std::ofstream(text) << "this is not a log\n";
  r = run("export " + text + " --csv " + dir.file("out.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("not a cellguard log"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir.file("out.csv")));

  r = run("export " + dir.file("nope.cglog"));  // --csv missing
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

TEST(ExportCommand, HelpNamesTheColumns) {
  const CommandResult r = run("export --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--csv"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("min_sep"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("task_time"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fate<id> per spot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("qd_measured1..6"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("limited (why the reference was slowed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("approach_speed"), std::string::npos) << r.out;
  for (const char* fate : {"person", "cell", "self", "none", "fault"})
    EXPECT_NE(r.out.find(fate), std::string::npos) << fate << "\n" << r.out;
}

// The fate code of spot i in cycle k of fated_log(): every code, and one this build does not know.
std::uint8_t fate_code(std::int64_t k, int i) {
  constexpr std::array<std::uint8_t, 7> kCodes{0, 1, 2, 3, 4, 0, 200};
  return kCodes[static_cast<std::size_t>((k + i) % static_cast<std::int64_t>(kCodes.size()))];
}

// The synthetic records with fates of every kind (the synthetic controller output counts every point).
void write_fated_log(const std::string& path, std::int64_t records) {
  std::vector<std::uint8_t> buffer(cyclelog::LogWriter::min_buffer_bytes());
  cyclelog::LogWriter writer(buffer);
  ASSERT_EQ(writer.open(path, cyclelog::testing::synthetic_header()), cyclelog::WriteStatus::kOk);
  for (std::int64_t k = 0; k < records; ++k) {
    cyclelog::CycleRecord record = cyclelog::testing::synthetic_record(k);
    for (int i = 0; i < cyclelog::testing::kSpots; ++i)
      record.fate[static_cast<std::size_t>(i)] = fate_code(k, i);
    ASSERT_EQ(writer.write(record), cyclelog::WriteStatus::kOk);
  }
  ASSERT_EQ(writer.close(), cyclelog::WriteStatus::kOk);
}

TEST(ExportCommand, TaskTimeFollowsPhaseAndTheFatesAndTheMeasuredStateComeLast) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, 3);
  ASSERT_EQ(run("export " + log + " --csv " + dir.file("run.csv")).exit_code, 0);
  const Csv csv = read_csv(dir.file("run.csv"));
  std::vector<std::string> expected = expected_leading_columns(cyclelog::testing::kSpots);
  for (const char* name : {"override_spot", "cdf_n_spot", "phase", "task_time", "hold", "limited"})
    expected.emplace_back(name);
  for (int i = 0; i < cyclelog::testing::kSpots; ++i) expected.push_back("fate" + spot_id(i));
  for (int j = 1; j <= 6; ++j) expected.push_back("q_measured" + std::to_string(j));
  for (int j = 1; j <= 6; ++j) expected.push_back("qd_measured" + std::to_string(j));
  for (int i = 0; i < cyclelog::testing::kSpots; ++i) expected.push_back("truth" + spot_id(i));
  for (const char* name : {"sep_head", "sep_torso", "sep_arm", "sep_leg", "approach_speed"})
    expected.emplace_back(name);
  for (int i = 0; i < cyclelog::testing::kSpots; ++i) expected.push_back("truth_sep" + spot_id(i));
  EXPECT_EQ(csv.columns, expected);
}

// Log format 3's columns: the limit's reasons by name, the truth per spot, the region separations (inf
// with nobody in the cell) and the approach speed, read back exactly.
TEST(ExportCommand, LimitReasonsAndTheSimulatorsTruth) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, kRecords, LogSource::kSimulate);
  ASSERT_EQ(run("export " + log + " --csv " + dir.file("run.csv")).exit_code, 0);
  const Csv csv = read_csv(dir.file("run.csv"));
  ASSERT_EQ(csv.rows.size(), static_cast<std::size_t>(kRecords));
  const std::map<std::uint8_t, std::string> reasons{
      {0, ""}, {1, "joints"}, {2, "presence"}, {3, "joints,presence"}};
  const std::map<std::uint8_t, std::string> truths{{0, "none"},        {1, "robot"},        {2, "cell"},
                                                   {3, "person:head"}, {4, "person:torso"}, {5, "person:arm"},
                                                   {6, "person:leg"}};
  const std::array<const char*, 4> regions{"sep_head", "sep_torso", "sep_arm", "sep_leg"};
  std::set<std::string> seen_reasons;
  std::set<std::string> seen_truths;
  int nobody = 0;
  for (int k = 0; k < kRecords; ++k) {
    const auto& row = csv.rows[static_cast<std::size_t>(k)];
    ASSERT_EQ(row.size(), csv.columns.size());
    const cyclelog::CycleRecord rec = cyclelog::testing::synthetic_record(k, LogSource::kSimulate);
    const std::string& limit = row[csv.column("limited")];
    EXPECT_EQ(limit, reasons.at(rec.limit_reasons)) << "cycle " << k;
    seen_reasons.insert(limit);
    for (int i = 0; i < cyclelog::testing::kSpots; ++i) {
      const std::string& cell = row[csv.column("truth" + spot_id(i))];
      EXPECT_EQ(cell, truths.at(rec.truth[static_cast<std::size_t>(i)])) << "cycle " << k << " spot " << i;
      seen_truths.insert(cell);
      const std::string& where = row[csv.column("truth_sep" + spot_id(i))];
      const double separation = rec.truth_separation_m[static_cast<std::size_t>(i)];
      if (std::isnan(separation)) {
        EXPECT_EQ(where, "") << "cycle " << k << " spot " << i;
      } else {
        EXPECT_EQ(bits(std::strtod(where.c_str(), nullptr)), bits(separation)) << where;
      }
    }
    for (std::size_t part = 0; part < regions.size(); ++part) {
      const std::string& cell = row[csv.column(regions[part])];
      if (std::isinf(rec.sep_region[part])) {
        EXPECT_EQ(cell, "inf");
      } else {
        EXPECT_EQ(bits(std::strtod(cell.c_str(), nullptr)), bits(rec.sep_region[part])) << cell;
      }
    }
    const std::string& approach = row[csv.column("approach_speed")];
    if (std::isnan(rec.approach_speed_mps)) {
      EXPECT_EQ(approach, "");  // nobody in the cell
      ++nobody;
    } else {
      EXPECT_EQ(bits(std::strtod(approach.c_str(), nullptr)), bits(rec.approach_speed_mps)) << approach;
    }
  }
  EXPECT_EQ(seen_reasons.size(), 4u);
  EXPECT_EQ(seen_truths.size(), 7u);
  EXPECT_GT(nobody, 0);
}

TEST(ExportCommand, RealLogsLeaveTheTruthColumnsEmpty) {
  TempDir dir;
  const std::string log = dir.file("real.cglog");
  cyclelog::testing::write_synthetic_log(log, 12, LogSource::kDaemon);
  ASSERT_EQ(run("export " + log + " --csv " + dir.file("real.csv")).exit_code, 0);
  const Csv csv = read_csv(dir.file("real.csv"));
  ASSERT_EQ(csv.rows.size(), 12u);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const auto& row = csv.rows[k];
    ASSERT_EQ(row.size(), csv.columns.size());
    for (int i = 0; i < cyclelog::testing::kSpots; ++i) {
      EXPECT_EQ(row[csv.column("truth" + spot_id(i))], "");
      EXPECT_EQ(row[csv.column("truth_sep" + spot_id(i))], "");
    }
    for (const char* name : {"sep_head", "sep_torso", "sep_arm", "sep_leg", "approach_speed"})
      EXPECT_EQ(row[csv.column(name)], "") << name;
    // The limit's reasons are the controller's, in real logs as well.
    EXPECT_EQ(row[csv.column("limited")], k == 0 ? "joints,presence" : k == 11 ? "joints" : "");
  }
}

TEST(ExportCommand, TaskTimeIsTheTaskClockReadBackExactly) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, kRecords);
  ASSERT_EQ(run("export " + log + " --csv " + dir.file("run.csv") + " --relative-time").exit_code, 0);
  const Csv csv = read_csv(dir.file("run.csv"));
  ASSERT_EQ(csv.rows.size(), static_cast<std::size_t>(kRecords));
  for (int k = 0; k < kRecords; ++k) {
    const cyclelog::CycleRecord rec = cyclelog::testing::synthetic_record(k);
    const std::string& cell = csv.rows[static_cast<std::size_t>(k)][csv.column("task_time")];
    // The task's own clock (0.75 of the cycle clock in the synthetic run), not shifted by --relative-time.
    EXPECT_EQ(bits(std::strtod(cell.c_str(), nullptr)), bits(rec.task_time_s))
        << "cycle " << k << ": " << cell;
  }
  EXPECT_NE(csv.rows.back()[csv.column("task_time")], csv.rows.back()[csv.column("t")]);
}

TEST(ExportCommand, FatesAreNamedPerSpotAndUnknownCodesReadFault) {
  TempDir dir;
  const std::string log = dir.file("fates.cglog");
  constexpr int kFatedRecords = 14;
  ASSERT_NO_FATAL_FAILURE(write_fated_log(log, kFatedRecords));
  ASSERT_EQ(run("export " + log + " --csv " + dir.file("fates.csv")).exit_code, 0);
  const Csv csv = read_csv(dir.file("fates.csv"));
  ASSERT_EQ(csv.rows.size(), static_cast<std::size_t>(kFatedRecords));
  const std::map<std::uint8_t, std::string> names{{0, "person"}, {1, "cell"},  {2, "self"},
                                                  {3, "none"},   {4, "fault"}, {200, "fault"}};
  std::set<std::string> seen;
  for (int k = 0; k < kFatedRecords; ++k) {
    const auto& row = csv.rows[static_cast<std::size_t>(k)];
    ASSERT_EQ(row.size(), csv.columns.size());
    for (int i = 0; i < cyclelog::testing::kSpots; ++i) {
      const std::string& cell = row[csv.column("fate" + spot_id(i))];
      EXPECT_EQ(cell, names.at(fate_code(k, i))) << "cycle " << k << " spot " << i;
      seen.insert(cell);
    }
  }
  EXPECT_EQ(seen, (std::set<std::string>{"person", "cell", "self", "none", "fault"}));
}

TEST(LogCodes, FateNames) {
  EXPECT_EQ(cyclelog::fate_name(static_cast<std::uint8_t>(control::PointFate::kCounted)), "person");
  EXPECT_EQ(cyclelog::fate_name(static_cast<std::uint8_t>(control::PointFate::kKnownObstacle)), "cell");
  EXPECT_EQ(cyclelog::fate_name(static_cast<std::uint8_t>(control::PointFate::kSelf)), "self");
  EXPECT_EQ(cyclelog::fate_name(static_cast<std::uint8_t>(control::PointFate::kNoReading)), "none");
  EXPECT_EQ(cyclelog::fate_name(static_cast<std::uint8_t>(control::PointFate::kFault)), "fault");
  EXPECT_EQ(cyclelog::fate_name(255), "fault");
}

// A point hidden behind the robot reads as "self" (PointFate::kOccluded, where this build has it).
template <class Fate>
void expect_occluded_reads_self() {
  if constexpr (requires { Fate::kOccluded; }) {
    EXPECT_EQ(cyclelog::fate_name(static_cast<std::uint8_t>(Fate::kOccluded)), "self");
  }
}

TEST(LogCodes, OccludedReadsSelf) { expect_occluded_reads_self<control::PointFate>(); }

TEST(PlotCommand, WritesAPng) {
  if (!gnuplot_installed()) GTEST_SKIP() << "gnuplot is not installed (Debian package gnuplot-nox)";
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, 400);
  const std::string png = dir.file("run.png");
  const CommandResult r = run("plot " + log + " --out " + png);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_TRUE(fs::exists(png)) << r.out;
  std::ifstream in(png, std::ios::binary);
  const std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in),
                                         std::istreambuf_iterator<char>()};
  const std::array<unsigned char, 8> signature{0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  ASSERT_GE(bytes.size(), signature.size());
  EXPECT_TRUE(std::equal(signature.begin(), signature.end(), bytes.begin()));
  EXPECT_GT(bytes.size(), 20'000u);  // four panels with curves and shading, not an empty canvas
}

TEST(PlotCommand, SaysWhenItFallsBackToDefaultThresholds) {
  if (!gnuplot_installed()) GTEST_SKIP() << "gnuplot is not installed (Debian package gnuplot-nox)";
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  {
    auto header = std::make_unique<cyclelog::LogHeader>(cyclelog::testing::synthetic_header());
    header->delta_th = header->epsilon = header->delta_th_f = header->epsilon_f = std::nan("");
    header->config_text.assign("controller: [unbalanced");
    std::vector<std::uint8_t> buffer(cyclelog::LogWriter::min_buffer_bytes());
    cyclelog::LogWriter writer(buffer);
    ASSERT_EQ(writer.open(log, *header), cyclelog::WriteStatus::kOk);
    for (int k = 0; k < 50; ++k) writer.write(cyclelog::testing::synthetic_record(k));
    ASSERT_EQ(writer.close(), cyclelog::WriteStatus::kOk);
  }
  const CommandResult r = run("plot " + log + " --out " + dir.file("run.png"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("using the defaults delta_th 11.81, epsilon 0.096, delta_th_f 8.475, epsilon_f 0.109"),
            std::string::npos)
      << r.out;
}

TEST(PlotCommand, MissingGnuplotIsNamedWithItsPackage) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, 5);
  const CommandResult r = run("plot " + log + " --out " + dir.file("run.png"), "PATH=/nonexistent");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("gnuplot-nox"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir.file("run.png")));
}

TEST(PlotCommand, ForeignFileIsBadInput) {
  TempDir dir;
  const std::string text = dir.file("notes.txt");
  std::ofstream(text) << "not a log\n";
  const CommandResult r = run("plot " + text + " --out " + dir.file("x.png"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("not a cellguard log"), std::string::npos) << r.out;
}

// A PNG to a folder that does not exist is refused before gnuplot runs (which would print the PNG's bytes
// on the terminal instead).
TEST(PlotCommand, AMissingOutputFolderIsNamed) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, 5);
  const std::string missing = dir.file("no-such-folder");
  const CommandResult r = run("plot " + log + " --out " + missing + "/run.png");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("the folder " + missing + " does not exist"), std::string::npos) << r.out;
  EXPECT_LT(r.out.size(), 400u) << "no PNG bytes on the terminal";
  EXPECT_FALSE(fs::exists(missing));
  const CommandResult folder = run("plot " + log + " --out " + dir.file(""));
  EXPECT_EQ(folder.exit_code, 2) << folder.out;
  EXPECT_NE(folder.out.find("is a folder"), std::string::npos) << folder.out;
}

// The plot data of the first `records` synthetic cycles, as write_plot_data writes it, split in cells.
struct WrittenPlotData {
  PlotData data;
  std::vector<std::vector<std::string>> rows;
  std::string notes;
};

WrittenPlotData plot_data_of(const std::string& log) {
  WrittenPlotData written;
  cyclelog::LogReader reader(log);
  std::ostringstream data;
  std::ostringstream notes;
  written.data = write_plot_data(reader, data, notes, "test");
  written.notes = notes.str();
  std::istringstream lines(data.str());
  for (std::string line; std::getline(lines, line);) written.rows.push_back(split(line, ' '));
  return written;
}

TEST(PlotData, SpotsWithoutAReadingAreGapsNotJoinedLines) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  cyclelog::testing::write_synthetic_log(log, kRecords);
  const WrittenPlotData written = plot_data_of(log);
  EXPECT_EQ(written.notes, "");
  ASSERT_EQ(written.data.rows, static_cast<std::uint64_t>(kRecords));
  ASSERT_EQ(written.rows.size(), static_cast<std::size_t>(kRecords));
  ASSERT_EQ(written.data.spot_shown.size(), static_cast<std::size_t>(cyclelog::testing::kSpots));
  int gaps = 0;
  int shown = 0;
  for (int k = 0; k < kRecords; ++k) {
    const auto& row = written.rows[static_cast<std::size_t>(k)];
    ASSERT_EQ(row.size(), static_cast<std::size_t>(4 + cyclelog::testing::kSpots)) << "cycle " << k;
    const cyclelog::CycleRecord rec = cyclelog::testing::synthetic_record(k);
    EXPECT_EQ(bits(std::strtod(row[0].c_str(), nullptr)), bits(rec.t_s - 12.5)) << "t from the first record";
    EXPECT_EQ(bits(std::strtod(row[1].c_str(), nullptr)), bits(rec.cdf_n));
    for (int i = 0; i < cyclelog::testing::kSpots; ++i) {
      const std::string& cell = row[static_cast<std::size_t>(4 + i)];
      const auto status = static_cast<sensing::SpotStatus>(rec.spot_status[static_cast<std::size_t>(i)]);
      const double d = rec.distance_m[static_cast<std::size_t>(i)];
      if (status == sensing::SpotStatus::kValid && d <= 0.8) {
        EXPECT_EQ(bits(std::strtod(cell.c_str(), nullptr)), bits(d)) << "cycle " << k << " spot " << i;
        ++shown;
      } else {
        // Nothing in range or a fault: NaN, which gnuplot takes as invalid and breaks the line at. Never
        // an empty field: columns are separated by spaces, so an empty one would shift the next ones.
        EXPECT_EQ(cell, "NaN") << "cycle " << k << " spot " << i;
        ++gaps;
      }
    }
  }
  EXPECT_GT(gaps, kRecords) << "the synthetic run has a spot without a reading in every fifth cycle";
  EXPECT_GT(shown, gaps);
  for (int i = 0; i < cyclelog::testing::kSpots; ++i)
    EXPECT_TRUE(written.data.spot_shown[static_cast<std::size_t>(i)]) << "spot " << i;
  EXPECT_NEAR(written.data.t_end, 0.004 * kRecords, 1e-12);
  EXPECT_FALSE(written.data.shades.empty());
}

TEST(PlotData, ASpotThatNeverSawAnythingIsNotShown) {
  TempDir dir;
  const std::string log = dir.file("run.cglog");
  {
    std::vector<std::uint8_t> buffer(cyclelog::LogWriter::min_buffer_bytes());
    cyclelog::LogWriter writer(buffer);
    ASSERT_EQ(writer.open(log, cyclelog::testing::synthetic_header()), cyclelog::WriteStatus::kOk);
    for (int k = 0; k < 20; ++k) {
      cyclelog::CycleRecord record = cyclelog::testing::synthetic_record(k);
      record.spot_status[7] = static_cast<std::uint8_t>(sensing::SpotStatus::kNothingInRange);
      record.distance_m[9] = 0.95;  // valid, but beyond what panel (a) shows
      ASSERT_EQ(writer.write(record), cyclelog::WriteStatus::kOk);
    }
    ASSERT_EQ(writer.close(), cyclelog::WriteStatus::kOk);
  }
  const WrittenPlotData written = plot_data_of(log);
  ASSERT_EQ(written.rows.size(), 20u);
  for (const auto& row : written.rows) {
    EXPECT_EQ(row[4 + 7], "NaN");
    EXPECT_EQ(row[4 + 9], "NaN");
  }
  EXPECT_FALSE(written.data.spot_shown[7]);
  EXPECT_FALSE(written.data.spot_shown[9]);
  EXPECT_TRUE(written.data.spot_shown[8]);
}

TEST(PlotScript, NamesTheShownSpotsByIdAndLeavesNaNInvalid) {
  auto header = std::make_unique<cyclelog::LogHeader>(cyclelog::testing::synthetic_header());
  PlotData data;
  data.rows = 10;
  data.t_end = 0.04;
  data.spot_shown.assign(cyclelog::testing::kSpots, false);
  data.spot_shown[0] = data.spot_shown[4] = data.spot_shown[19] = true;
  PlotRequest request;
  request.out_path = "out.png";
  PlotScriptFiles files;
  files.data = "/tmp/cycles.dat";
  files.shades = "/tmp/levels.dat";
  const std::string script = plot_script(request, *header, data, release_thresholds(*header), files);
  // Columns 5.. are the spots; the legend names them by the header's ids (100 + index).
  EXPECT_NE(script.find("using 1:5 with lines"), std::string::npos) << script;
  EXPECT_NE(script.find("title '100'"), std::string::npos) << script;
  EXPECT_NE(script.find("using 1:9 with lines"), std::string::npos) << script;
  EXPECT_NE(script.find("title '104'"), std::string::npos) << script;
  EXPECT_NE(script.find("using 1:24 with lines"), std::string::npos) << script;
  EXPECT_NE(script.find("title '119'"), std::string::npos) << script;
  EXPECT_EQ(script.find("using 1:6 with lines"), std::string::npos) << "spot 2 never saw anything";
  EXPECT_EQ(script.find("title '101'"), std::string::npos) << script;
  // Declaring NaN "missing" would make gnuplot join the line across it.
  EXPECT_EQ(script.find("datafile missing"), std::string::npos) << script;

  EXPECT_EQ(spot_label(*header, 3), "103");
  header->spot_ids.resize(0);  // a header without ids: numbered from 1
  EXPECT_EQ(spot_label(*header, 3), "4");
  const std::string numbered = plot_script(request, *header, data, release_thresholds(*header), files);
  EXPECT_NE(numbered.find("title '1'"), std::string::npos) << numbered;
  EXPECT_NE(numbered.find("title '5'"), std::string::npos) << numbered;
  EXPECT_NE(numbered.find("title '20'"), std::string::npos) << numbered;
}

TEST(PlotThresholds, FromTheHeaderThenTheConfigurationThenTheDefaults) {
  auto header = std::make_unique<cyclelog::LogHeader>(cyclelog::testing::synthetic_header());
  header->delta_th = 13.0;
  ReleaseThresholds t = release_thresholds(*header);
  EXPECT_EQ(t.delta_th, 13.0);
  EXPECT_EQ(t.epsilon_f, header->epsilon_f);
  EXPECT_FALSE(t.defaulted);

  header->delta_th = std::nan("");
  header->config_text.assign("robot:\n  urdf: x.urdf\ncontroller:\n  delta_th: 20\n  epsilon_f: 0.3\n");
  t = release_thresholds(*header);
  EXPECT_EQ(t.delta_th, 20.0);
  EXPECT_EQ(t.epsilon_f, 0.3);
  EXPECT_EQ(t.epsilon, 0.096);  // the controller's default for a key the section leaves out
  EXPECT_EQ(t.delta_th_f, 8.475);
  EXPECT_FALSE(t.defaulted);
  EXPECT_EQ(t.origin, "the recorded configuration");

  header->config_text.assign("robot:\n  urdf: x.urdf\n");
  t = release_thresholds(*header);
  EXPECT_EQ(t.delta_th, 11.81);
  EXPECT_FALSE(t.defaulted);

  header->config_text.assign("controller: [unbalanced");
  t = release_thresholds(*header);
  EXPECT_TRUE(t.defaulted);
  EXPECT_EQ(t.delta_th, 11.81);
  EXPECT_EQ(t.epsilon, 0.096);
  EXPECT_EQ(t.delta_th_f, 8.475);
  EXPECT_EQ(t.epsilon_f, 0.109);
  EXPECT_NE(t.origin.find("defaults"), std::string::npos);
}

}  // namespace
}  // namespace cellguard::tools
