// A 64-spot table (one board read single-ended) loads, simulates and replays bit for bit, and the same
// table on differential wiring (32 inputs per board) is refused, naming the first spot it cannot read.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "control/detection.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "tests/support/run_command.hpp"

namespace cellguard::replay {
namespace {

namespace fs = std::filesystem;

const std::string kSource = CELLGUARD_SOURCE_DIR;
const std::string kTable = kSource + "/config/spots/irb140-64-plan.yaml";
const std::string kScenario = kSource + "/config/scenarios/pick-and-place.yaml";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// config/cellguard.yaml with its relative files made absolute and the spot table replaced.
std::string config_with_table(const std::string& table) {
  static const std::regex relative(R"(^(\s*(urdf|spots|scenario|thresholds):\s+)([^/\s#][^\s#]*))",
                                   std::regex::multiline);
  std::string text = std::regex_replace(read_text(kSource + "/config/cellguard.yaml"), relative,
                                        "$1" + kSource + "/config/$3");
  const std::string from = kSource + "/config/spots/irb140-22.yaml";
  text.replace(text.find(from), from.size(), table);
  return text;
}

class ManySpots : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellguard-many-spots-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(ManySpots, A64SpotTableLoadsSimulatesAndReplaysBitForBit) {
  const std::string config = write("cellguard.yaml", config_with_table(kTable));
  const std::string simulate =
      "simulate --quiet --config " + config + " --scenario " + kScenario + " --duration 3 --seed 27 --out ";
  const auto first = cellguard::testing::run_cellguard(simulate + file("a.cglog"));
  ASSERT_EQ(first.exit_code, 0) << first.out;
  const auto second = cellguard::testing::run_cellguard(simulate + file("b.cglog"));
  ASSERT_EQ(second.exit_code, 0) << second.out;
  EXPECT_EQ(read_text(file("a.cglog")), read_text(file("b.cglog"))) << "the same run, bit for bit";

  cyclelog::LogReader reader(file("a.cglog"));
  EXPECT_EQ(reader.header().spot_count, 64);
  int records = 0;
  int beyond_32_seen = 0;  // cycles in which a spot past the 32nd read something in range
  for (cyclelog::LogReader::Item item; (item = reader.next()) != cyclelog::LogReader::Item::kEnd;) {
    if (item != cyclelog::LogReader::Item::kRecord) continue;
    const cyclelog::CycleRecord& r = reader.record();
    ASSERT_EQ(r.counts.size(), 64u);
    ASSERT_EQ(r.fate.size(), 64u);
    ASSERT_EQ(r.truth.size(), 64u);
    bool seen = false;
    for (std::size_t i = 32; i < 64; ++i) {
      seen = seen || r.fate[i] != static_cast<std::uint8_t>(control::PointFate::kNoReading);
    }
    beyond_32_seen += seen;
    ++records;
  }
  EXPECT_EQ(records, 750);
  EXPECT_GT(beyond_32_seen, 0) << "the spots past the 32nd take part";

  const auto replayed = cellguard::testing::run_cellguard("replay --quiet " + file("a.cglog") + " --config " +
                                                          config + " --scenario " + kScenario);
  EXPECT_EQ(replayed.exit_code, 0) << replayed.out;
  EXPECT_NE(replayed.out.find(" 0 divergent"), std::string::npos) << replayed.out;
}

TEST_F(ManySpots, TheSameTableOnDifferentialWiringIsRefusedNamingTheSpotAndTheKey) {
  std::string text = config_with_table(kTable);
  text.replace(text.find("  daq:\n"), 7, "  daq:\n    reference: diff\n");
  const std::string config = write("cellguard.yaml", text);
  const auto r = cellguard::testing::run_cellguard("simulate --quiet --config " + config + " --scenario " +
                                                   kScenario + " --duration 1 --out " + file("c.cglog"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("spot 33 (position 33 of the spot table)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("daemon.daq.reference: diff"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace cellguard::replay
