// `cellguard export` and `cellguard plot` through the real executable, on synthetic cycle logs.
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
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/cyclelog/log_codes.hpp"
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

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, separator)) cells.push_back(cell);
  if (!line.empty() && line.back() == separator) cells.emplace_back();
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

std::vector<std::string> expected_leading_columns(int spots) {
  std::vector<std::string> c{"t", "level", "cdf_n", "m", "f", "e_pos", "e_ori"};
  for (int j = 1; j <= 6; ++j) c.push_back("q" + std::to_string(j));
  for (int j = 1; j <= 6; ++j) c.push_back("qd" + std::to_string(j));
  for (int i = 1; i <= spots; ++i) c.push_back("d" + std::to_string(i));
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
    }
    EXPECT_EQ(bits(std::strtod(row[csv.column("e_pos")].c_str(), nullptr)),
              bits(std::hypot(rec.e_pos[0], rec.e_pos[1], rec.e_pos[2])));
    EXPECT_EQ(bits(std::strtod(row[csv.column("e_ori")].c_str(), nullptr)),
              bits(std::hypot(rec.e_ori[0], rec.e_ori[1], rec.e_ori[2])));
    EXPECT_EQ(row[csv.column("level")], cyclelog::level_name(rec.level));
    for (int i = 0; i < cyclelog::testing::kSpots; ++i) {
      const std::string& cell = row[csv.column("d" + std::to_string(i + 1))];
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
}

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
  EXPECT_NE(r.out.find("using the defaults delta_th 11.5, epsilon 0.15, delta_th_f 7.5, epsilon_f 0.25"),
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
  EXPECT_EQ(t.epsilon, 0.15);  // the controller's default for a key the section leaves out
  EXPECT_EQ(t.delta_th_f, 7.5);
  EXPECT_FALSE(t.defaulted);
  EXPECT_EQ(t.origin, "the recorded configuration");

  header->config_text.assign("robot:\n  urdf: x.urdf\n");
  t = release_thresholds(*header);
  EXPECT_EQ(t.delta_th, 11.5);
  EXPECT_FALSE(t.defaulted);

  header->config_text.assign("controller: [unbalanced");
  t = release_thresholds(*header);
  EXPECT_TRUE(t.defaulted);
  EXPECT_EQ(t.delta_th, 11.5);
  EXPECT_EQ(t.epsilon, 0.15);
  EXPECT_EQ(t.delta_th_f, 7.5);
  EXPECT_EQ(t.epsilon_f, 0.25);
  EXPECT_NE(t.origin.find("defaults"), std::string::npos);
}

}  // namespace
}  // namespace cellguard::tools
