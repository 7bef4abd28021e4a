// The golden logs of tests/replay/ (simulations of every scenario and one daemon run with link faults)
// replay through today's build and configuration without a divergence: a change of the control code,
// the configuration or a scenario that changes behaviour fails here until the logs are regenerated on
// purpose (tools/regenerate-golden-logs prints what changed).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "drivers/cyclelog/log_reader.hpp"
#include "tests/support/run_command.hpp"

namespace cellguard::replay {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> golden_logs() {
  std::vector<fs::path> logs;
  for (const auto& entry : fs::directory_iterator(fs::path(CELLGUARD_SOURCE_DIR) / "tests/replay")) {
    if (entry.path().extension() == ".cglog") logs.push_back(entry.path());
  }
  std::sort(logs.begin(), logs.end());
  return logs;
}

TEST(GoldenLogs, EveryOneReplaysWithoutADivergence) {
  const std::vector<fs::path> logs = golden_logs();
  ASSERT_GE(logs.size(), 8u) << "every scenario and the daemon run";
  std::uintmax_t bytes = 0;
  for (const fs::path& log : logs) {
    bytes += fs::file_size(log);
    // The files the log was made with, found in this tree by name (the recorded paths are another
    // machine's).
    cyclelog::LogReader reader(log.string());
    const std::string config = fs::path(std::string(reader.header().config_path.view())).filename().string();
    const std::string scenario =
        fs::path(std::string(reader.header().scenario_path.view())).filename().string();
    ASSERT_FALSE(scenario.empty()) << log << " names no scenario";
    const auto r = cellguard::testing::run_program(
        "cellguard", "replay --quiet " + log.string() + " --config " + CELLGUARD_SOURCE_DIR + "/config/" +
                         config + " --scenario " + CELLGUARD_SOURCE_DIR + "/config/scenarios/" + scenario);
    EXPECT_EQ(r.exit_code, 0) << log.filename() << ":\n" << r.out << "(tools/regenerate-golden-logs)";
    EXPECT_NE(r.out.find(" 0 divergent"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("not checked:"), std::string::npos) << r.out;
    // A log older than format 4 says what it lacks (what the daemon's control thread did outside the step).
    const bool older = reader.header().format_version < cyclelog::kFormatVersion;
    EXPECT_EQ(r.out.find("older log: the records of format version ") != std::string::npos, older) << r.out;
  }
  EXPECT_LE(bytes, 4u << 20) << "golden logs must stay small";
}

}  // namespace
}  // namespace cellguard::replay
