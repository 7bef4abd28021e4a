// `cellguard simulate` through the executable: the same inputs give the same log, bit for bit; another
// seed gives another run; the log exports with the required columns; bad input is one clear line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "drivers/cyclelog/log_reader.hpp"
#include "tests/support/read_file.hpp"
#include "tests/support/run_command.hpp"

namespace cellguard::tools {
namespace {

namespace fs = std::filesystem;
using cellguard::testing::CommandResult;
using cellguard::testing::run_cellguard;

using cellguard::testing::read_file;

class SimulateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellguard-simulate-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string scenario(const char* name) const {
    return std::string(CELLGUARD_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
  }
  CommandResult simulate(const std::string& out, const std::string& extra = "") const {
    return run_cellguard("simulate --quiet --scenario " + scenario("pick-and-place") +
                         " --duration 12 --out " + (dir_ / out).string() + " " + extra);
  }

  fs::path dir_;
};

TEST_F(SimulateCommand, SameInputsGiveTheSameLogBitForBit) {
  const CommandResult a = simulate("a.log");
  ASSERT_EQ(a.exit_code, 0) << a.out;
  const CommandResult b = simulate("b.log");
  ASSERT_EQ(b.exit_code, 0) << b.out;
  const std::string log_a = read_file(dir_ / "a.log");
  EXPECT_GT(log_a.size(), 100000u);
  EXPECT_TRUE(log_a == read_file(dir_ / "b.log"));

  const CommandResult other = simulate("c.log", "--seed 7");
  ASSERT_EQ(other.exit_code, 0) << other.out;
  EXPECT_FALSE(log_a == read_file(dir_ / "c.log")) << "the seed does not reach the sensor noise";
}

TEST_F(SimulateCommand, PrintsTheSummaryAndTheSpeed) {
  const CommandResult r = simulate("run.log");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("3000 cycles, 12.00 s"), std::string::npos) << r.out;
  for (const char* level : {"low", "medium", "high", "stop"}) EXPECT_NE(r.out.find(level), std::string::npos);
  EXPECT_NE(r.out.find("minimum separation"), std::string::npos);
  // pick-and-place has people: where they came nearest, e.g. "...: worker-box's right arm and link_6, ...".
  EXPECT_TRUE(std::regex_search(
      r.out, std::regex("\n  closest approach: [0-9.]+ m at [0-9.]+ s: worker-(box|support)'s "
                        "(head|torso|left arm|right arm|left leg|right leg) and "
                        "(base_link|link_[1-6]|tool0), level (low|medium|high|stop)\n")))
      << r.out;
  EXPECT_NE(r.out.find("\n  stops by cause: "), std::string::npos) << r.out;
  // The simulator's task clock reaches the summary: the pick-and-place task runs within 12 s.
  EXPECT_NE(r.out.find(" s nominal ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\n    near      (< 0.25 m): "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\n    very near (< 0.15 m): "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("x real time"), std::string::npos);
}

TEST_F(SimulateCommand, TheLogExportsOneRowPerCycle) {
  ASSERT_EQ(simulate("run.log").exit_code, 0);
  const std::string csv = (dir_ / "run.csv").string();
  const CommandResult r = run_cellguard("export " + (dir_ / "run.log").string() + " --csv " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,level,cdf_n,m,f,e_pos,e_ori,q1,", 0), 0u) << header;
  EXPECT_NE(header.find(",d20,"), std::string::npos) << header;
  EXPECT_NE(header.find(",min_sep,override"), std::string::npos) << header;
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 3000);
}

// The closed loop puts the simulator's truth into every record: a truth per spot, the region separations
// (whose minimum is the true minimum separation, bit for bit) and the approach speed; and the export
// appends their columns.
TEST_F(SimulateCommand, EveryRecordCarriesTheSimulatorsTruth) {
  ASSERT_EQ(simulate("run.log").exit_code, 0);
  cyclelog::LogReader reader((dir_ / "run.log").string());
  const auto spots = static_cast<std::size_t>(reader.header().spot_count);
  ASSERT_EQ(spots, 22u);
  std::set<std::uint8_t> truths;
  std::uint64_t records = 0;
  std::uint64_t approaching = 0;
  std::uint64_t receding = 0;
  std::uint64_t person_hits = 0;
  for (cyclelog::LogReader::Item item; (item = reader.next()) != cyclelog::LogReader::Item::kEnd;) {
    if (item != cyclelog::LogReader::Item::kRecord) continue;
    const cyclelog::CycleRecord& r = reader.record();
    ASSERT_EQ(r.truth.size(), spots) << "cycle " << r.cycle;
    for (const std::uint8_t code : r.truth) truths.insert(code);
    // Where a beam meets a person, that point lies on the region's surface: never nearer to the robot
    // than the region's own separation; a beam that meets no person has no such point.
    ASSERT_EQ(r.truth_separation_m.size(), spots) << "cycle " << r.cycle;
    for (std::size_t i = 0; i < spots; ++i) {
      const int region = static_cast<int>(r.truth[i]) - static_cast<int>(cyclelog::TruthHit::kPersonHead);
      if (region < 0) {
        ASSERT_TRUE(std::isnan(r.truth_separation_m[i])) << "cycle " << r.cycle << " spot " << i;
        continue;
      }
      ++person_hits;
      ASSERT_GE(r.truth_separation_m[i], r.sep_region[static_cast<std::size_t>(region)] - 1e-9)
          << "cycle " << r.cycle << " spot " << i;
    }
    const double nearest = *std::min_element(r.sep_region.begin(), r.sep_region.end());
    ASSERT_EQ(nearest, r.min_separation_m) << "cycle " << r.cycle;
    ASSERT_TRUE(std::isfinite(nearest)) << "pick-and-place has two people in the cell";
    ASSERT_TRUE(std::isfinite(r.approach_speed_mps)) << "cycle " << r.cycle;
    if (r.approach_speed_mps > 1e-3) ++approaching;
    if (r.approach_speed_mps < -1e-3) ++receding;
    ++records;
  }
  EXPECT_EQ(records, 3000u);
  EXPECT_GT(person_hits, 0u);
  EXPECT_GT(approaching, 0u);
  EXPECT_GT(receding, 0u);
  // The beams meet the cell (tables, floor), the people and nothing at some time.
  EXPECT_TRUE(truths.count(static_cast<std::uint8_t>(cyclelog::TruthHit::kCell))) << truths.size();
  EXPECT_TRUE(truths.count(static_cast<std::uint8_t>(cyclelog::TruthHit::kNone))) << truths.size();
  EXPECT_TRUE(truths.count(static_cast<std::uint8_t>(cyclelog::TruthHit::kPersonTorso)) ||
              truths.count(static_cast<std::uint8_t>(cyclelog::TruthHit::kPersonArm)))
      << truths.size();

  const std::string csv = (dir_ / "run.csv").string();
  ASSERT_EQ(run_cellguard("export " + (dir_ / "run.log").string() + " --csv " + csv).exit_code, 0);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_NE(header.find(",qd_measured6,truth1,truth2,"), std::string::npos) << header;
  EXPECT_NE(header.find(",truth22,sep_head,sep_torso,sep_arm,sep_leg,approach_speed,truth_sep1,"),
            std::string::npos)
      << header;
  const std::string tail = ",truth_sep21,truth_sep22";
  EXPECT_EQ(header.substr(header.size() - tail.size()), tail) << header;
}

TEST_F(SimulateCommand, MissingScenarioIsOneLineAndExitTwo) {
  const CommandResult r = run_cellguard("simulate --scenario " + (dir_ / "nope.yaml").string() + " --out " +
                                        (dir_ / "x.log").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("nope.yaml"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

TEST_F(SimulateCommand, UnwritableLogExitsOne) {
  const CommandResult r = run_cellguard("simulate --quiet --scenario " + scenario("fixed-pose") +
                                        " --duration 1 --out /nonexistent-folder/x.log");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("/nonexistent-folder/x.log"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace cellguard::tools
