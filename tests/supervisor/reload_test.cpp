// Reload: restart-only changes are refused naming file, line and key; allowed changes are applied; the
// running configuration stays in every failure case.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "daemon/config/yaml_reader.hpp"
#include "daemon/supervisor/reload.hpp"
#include "daemon/supervisor/yaml_compare.hpp"
#include "tests/supervisor/supervisor_test_support.hpp"

namespace cellguard::supervisor {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::trunc) << text;
}

// Replaces the one occurrence of `from` in the file; fails the test if there is not exactly one.
void edit(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = read_text(path);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  ASSERT_EQ(text.find(from, at + 1), std::string::npos) << from << " twice in " << path;
  text.replace(at, from.size(), to);
  write_text(path, text);
}

int line_containing(const std::string& path, const std::string& needle) {
  std::ifstream in(path);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find(needle) != std::string::npos) return n;
  }
  return 0;
}

// A copy of config/ in a temporary folder, loaded as the running configuration.
class ReloadTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::copy(std::string(CELLGUARD_SOURCE_DIR) + "/config", dir_.file("config"), fs::copy_options::recursive);
    // The tests edit the 20-spot table (its last spot is id 20 on channel 19).
    edit(main(), "spots: spots/irb140-22.yaml", "spots: spots/irb140-20.yaml");
    edit(main(), ", 18, 19, 20, 21]", ", 18, 19]");
    running_ = load_config(main());
    pristine_main_ = read_text(main());
  }

  std::string main() const { return dir_.file("config/cellguard.yaml"); }
  std::string spots() const { return dir_.file("config/spots/irb140-20.yaml"); }
  std::string urdf() const { return dir_.file("config/robots/irb140.urdf"); }

  // The running configuration is the one loaded in SetUp, whatever was attempted since.
  void expect_running_unchanged() const {
    EXPECT_EQ(running_.source.fingerprint, fingerprint_at_start_);
    EXPECT_DOUBLE_EQ(running_.cell->cell.detection.d_min, 0.20);
    EXPECT_EQ(running_.source.document["detection"]["d_min"].as<std::string>(), "0.20");
    EXPECT_EQ(running_.source.document["robot"]["urdf"].as<std::string>(), "robots/irb140.urdf");
    EXPECT_EQ(running_.cell->cell.spots.spots.size(), 20u);
    EXPECT_EQ(running_.cell->cell.spots.spots.back().channel, 19);
  }

  void remember_start() { fingerprint_at_start_ = running_.source.fingerprint; }

  TempDir dir_;
  LoadedConfig running_;
  std::string pristine_main_;
  std::string fingerprint_at_start_;
};

TEST_F(ReloadTest, UnchangedFilesApplyWithNoChanges) {
  remember_start();
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_TRUE(attempt.outcome.is_applied()) << attempt.outcome.reason;
  EXPECT_TRUE(attempt.outcome.changes.empty());
  ASSERT_TRUE(attempt.candidate.has_value());
  EXPECT_EQ(attempt.candidate->source.fingerprint, running_.source.fingerprint);
}

TEST_F(ReloadTest, DMinChangeIsApplied) {
  remember_start();
  edit(main(), "d_min: 0.20", "d_min: 0.25");
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_TRUE(attempt.outcome.is_applied()) << attempt.outcome.reason;
  ASSERT_TRUE(attempt.candidate.has_value());
  EXPECT_DOUBLE_EQ(attempt.candidate->cell->cell.detection.d_min, 0.25);
  EXPECT_NE(attempt.candidate->source.fingerprint, running_.source.fingerprint);
  ASSERT_EQ(attempt.outcome.changes.size(), 1u);
  EXPECT_EQ(attempt.outcome.changes[0], "detection.d_min: changed from '0.20' to '0.25'");
  // Applying is the caller's swap: the attempt itself left the running configuration alone.
  expect_running_unchanged();
}

TEST_F(ReloadTest, SameNumberWrittenDifferentlyIsNoChange) {
  remember_start();
  edit(main(), "d_min: 0.20", "d_min: 0.2");
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_TRUE(attempt.outcome.is_applied()) << attempt.outcome.reason;
  // No key differs; only the bytes (and so the fingerprint) do.
  ASSERT_EQ(attempt.outcome.changes.size(), 1u);
  EXPECT_EQ(attempt.outcome.changes[0].rfind("file contents changed", 0), 0u) << attempt.outcome.changes[0];
}

TEST_F(ReloadTest, DaemonSectionChangeIsRefused) {
  // A configuration of its own, so the test does not depend on what config/cellguard.yaml sets.
  const std::string path = dir_.file("config/daemon-test.yaml");
  const std::string text =
      "robot: {urdf: robots/irb140.urdf, tool_frame: tool0}\n"
      "spots: spots/irb140-20.yaml\n"
      "daemon:\n"
      "  link:\n"
      "    bind_port: 6510\n";
  write_text(path, text);
  const LoadedConfig running = load_config(path);
  const std::string fingerprint = running.source.fingerprint;
  edit(path, "bind_port: 6510", "bind_port: 6600");
  const ReloadAttempt attempt = attempt_reload(running);
  ASSERT_FALSE(attempt.outcome.is_applied());
  EXPECT_EQ(attempt.outcome.reason, path +
                                        ":5: daemon.link.bind_port: changed from '6510' to '6600'; this "
                                        "needs a restart of cellguardd");
  EXPECT_EQ(running.source.fingerprint, fingerprint);
  EXPECT_EQ(running.source.document["daemon"]["link"]["bind_port"].as<int>(), 6510);
}

TEST_F(ReloadTest, CandidateCheckCanRejectAndTheRunningConfigurationStays) {
  remember_start();
  edit(main(), "d_min: 0.20", "d_min: 0.25");
  const auto refuse = [](const LoadedConfig& candidate) {
    throw config::ConfigError(candidate.source.path + ":40: controller.k_high: out of range");
  };
  const ReloadAttempt attempt = attempt_reload(running_, {}, {}, refuse);
  ASSERT_FALSE(attempt.outcome.is_applied());
  EXPECT_EQ(attempt.outcome.reason, main() + ":40: controller.k_high: out of range");
  EXPECT_FALSE(attempt.candidate.has_value());
  expect_running_unchanged();

  bool checked = false;
  const ReloadAttempt accepted = attempt_reload(running_, {}, {}, [&](const LoadedConfig& candidate) {
    checked = candidate.cell->cell.detection.d_min == 0.25;
  });
  EXPECT_TRUE(checked);
  EXPECT_TRUE(accepted.outcome.is_applied()) << accepted.outcome.reason;
}

TEST_F(ReloadTest, UrdfChangeIsRefusedNamingFileLineAndKey) {
  remember_start();
  fs::copy_file(urdf(), dir_.file("config/robots/irb140-copy.urdf"));
  edit(main(), "urdf: robots/irb140.urdf", "urdf: robots/irb140-copy.urdf");
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_FALSE(attempt.outcome.is_applied());
  EXPECT_FALSE(attempt.candidate.has_value());
  const int line = line_containing(main(), "urdf:");
  EXPECT_EQ(attempt.outcome.reason, main() + ":" + std::to_string(line) +
                                        ": robot.urdf: changed from 'robots/irb140.urdf' to "
                                        "'robots/irb140-copy.urdf'; this needs a restart of cellguardd");
  expect_running_unchanged();
}

TEST_F(ReloadTest, RobotModelFileEditedInPlaceIsRefused) {
  remember_start();
  std::ofstream(urdf(), std::ios::app) << "<!-- edited -->\n";
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_FALSE(attempt.outcome.is_applied());
  EXPECT_NE(attempt.outcome.reason.find(main() + ":" + std::to_string(line_containing(main(), "urdf:")) +
                                        ": robot.urdf: the robot model file"),
            std::string::npos)
      << attempt.outcome.reason;
  expect_running_unchanged();
}

TEST_F(ReloadTest, ToolCentrePointChangeIsRefused) {
  remember_start();
  edit(main(), "xyz: [0.0, 0.0, 0.10]", "xyz: [0.0, 0.0, 0.12]");
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_FALSE(attempt.outcome.is_applied());
  EXPECT_NE(attempt.outcome.reason.find(": robot.tcp.xyz[2]: changed from '0.10' to '0.12'"),
            std::string::npos)
      << attempt.outcome.reason;
  expect_running_unchanged();
}

TEST_F(ReloadTest, SpotChannelChangeIsRefusedNamingTheSpotTable) {
  remember_start();
  edit(spots(), "channel: 19,", "channel: 21,");
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_FALSE(attempt.outcome.is_applied());
  const int line = line_containing(spots(), "channel: 21,");
  EXPECT_EQ(attempt.outcome.reason,
            spots() + ":" + std::to_string(line) +
                ": spots[19].channel: changed from '19' to '21'; this needs a restart of "
                "cellguardd");
  expect_running_unchanged();
}

TEST_F(ReloadTest, SpotCountChangeIsRefused) {
  remember_start();
  std::string text = read_text(spots());
  text.erase(text.rfind("  - {id: 20"));
  write_text(spots(), text);
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_FALSE(attempt.outcome.is_applied());
  EXPECT_NE(attempt.outcome.reason.find(spots() + ":"), std::string::npos) << attempt.outcome.reason;
  EXPECT_NE(attempt.outcome.reason.find(": spots: has 19 entries, was 20"), std::string::npos)
      << attempt.outcome.reason;
  expect_running_unchanged();
}

TEST_F(ReloadTest, SpotPositionChangeIsApplied) {
  remember_start();
  edit(spots(), "xyz: [-0.017, -0.032, 0.032]", "xyz: [-0.017, -0.037, 0.032]");
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_TRUE(attempt.outcome.is_applied()) << attempt.outcome.reason;
  ASSERT_EQ(attempt.outcome.changes.size(), 1u);
  EXPECT_EQ(attempt.outcome.changes[0], spots() + ": spots[19].xyz[1]: changed from '-0.032' to '-0.037'");
  expect_running_unchanged();
}

TEST_F(ReloadTest, InvalidConfigurationIsRejectedWithTheLoadersMessage) {
  remember_start();
  edit(main(), "d_min: 0.20", "d_min: -1");
  const ReloadAttempt attempt = attempt_reload(running_);
  ASSERT_FALSE(attempt.outcome.is_applied());
  EXPECT_FALSE(attempt.candidate.has_value());
  const std::string expected_prefix =
      main() + ":" + std::to_string(line_containing(main(), "d_min:")) + ": detection.d_min: ";
  EXPECT_EQ(attempt.outcome.reason.rfind(expected_prefix, 0), 0u) << attempt.outcome.reason;
  expect_running_unchanged();
}

TEST_F(ReloadTest, BrokenYamlAndMissingFileAreRejected) {
  remember_start();
  write_text(main(), pristine_main_ + "\n  : [unclosed\n");
  const ReloadAttempt broken = attempt_reload(running_);
  ASSERT_FALSE(broken.outcome.is_applied());
  EXPECT_NE(broken.outcome.reason.find("not valid YAML"), std::string::npos) << broken.outcome.reason;

  fs::remove(main());
  const ReloadAttempt missing = attempt_reload(running_);
  ASSERT_FALSE(missing.outcome.is_applied());
  EXPECT_NE(missing.outcome.reason.find(main()), std::string::npos) << missing.outcome.reason;
  expect_running_unchanged();

  // Once the file is back, the reload goes through.
  write_text(main(), pristine_main_);
  EXPECT_TRUE(attempt_reload(running_).outcome.is_applied());
}

TEST(YamlCompare, KeyPathsSelectWhatIsCompared) {
  const YAML::Node a = YAML::Load("daemon:\n  link:\n    port: 6510\n    host: a\n  log: info\nx: 1\n");
  const YAML::Node b = YAML::Load("daemon:\n  link:\n    port: 6511\n    host: a\n  log: debug\nx: 2\n");
  const auto link = compare_yaml(a, b, {"daemon.link"});
  ASSERT_EQ(link.size(), 1u);
  EXPECT_EQ(link[0].key, "daemon.link.port");
  EXPECT_EQ(link[0].line, 3);
  EXPECT_EQ(link[0].why, "changed from '6510' to '6511'");
  EXPECT_EQ(describe(link[0], "c.yaml"), "c.yaml:3: daemon.link.port: changed from '6510' to '6511'");

  EXPECT_TRUE(compare_yaml(a, b, {"daemon.daq", "y"}).empty()) << "absent on both sides is equal";
  EXPECT_EQ(compare_yaml(a, b).size(), 3u);
}

TEST(YamlCompare, AddedRemovedAndTypeChanges) {
  const YAML::Node a = YAML::Load("daemon:\n  link: {port: 1}\n");
  const YAML::Node b = YAML::Load("daemon:\n  link: {port: 1, host: h}\n");
  const auto added = compare_yaml(a, b, {"daemon.link"});
  ASSERT_EQ(added.size(), 1u);
  EXPECT_EQ(added[0].key, "daemon.link.host");
  EXPECT_EQ(added[0].why, "added");
  const auto removed = compare_yaml(b, a, {"daemon.link"});
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0].why, "removed");

  const YAML::Node c = YAML::Load("daemon: {link: 5}\n");
  const auto type = compare_yaml(a, c, {"daemon.link"});
  ASSERT_EQ(type.size(), 1u);
  EXPECT_EQ(type[0].key, "daemon.link");

  const YAML::Node none = YAML::Load("other: 1\n");
  const auto whole = compare_yaml(none, a, {"daemon.link"});
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].key, "daemon.link");
  EXPECT_EQ(whole[0].why, "added");
}

TEST(YamlCompare, EveryEntryAndIndexedPaths) {
  const YAML::Node a = YAML::Load("s:\n  - {c: 1, p: 0.1}\n  - {c: 2, p: 0.2}\n");
  const YAML::Node b = YAML::Load("s:\n  - {c: 1, p: 0.15}\n  - {c: 3, p: 0.2}\n");
  const auto channels = compare_yaml(a, b, {"s[*].c"});
  ASSERT_EQ(channels.size(), 1u);
  EXPECT_EQ(channels[0].key, "s[1].c");
  EXPECT_EQ(channels[0].line, 3);
  EXPECT_TRUE(compare_yaml(a, b, {"s[1].p"}).empty());
  EXPECT_EQ(compare_yaml(a, b, {"s[0].p"}).size(), 1u);
}

TEST(YamlCompare, ComparingDoesNotChangeTheDocuments) {
  const YAML::Node a = YAML::Load("k: 1\n");
  const YAML::Node b = YAML::Load("k: 1\n");
  compare_yaml(a, b, {"daemon.link.port", "s[*].c", "k"});
  EXPECT_EQ(YAML::Dump(a), "k: 1");
  EXPECT_EQ(YAML::Dump(b), "k: 1");
}

TEST(YamlCompare, MalformedKeyPathsThrow) {
  const YAML::Node a = YAML::Load("k: 1\n");
  for (const char* bad : {"", "a..b", "a.", "a[", "a[x]", ".a"}) {
    EXPECT_THROW(compare_yaml(a, a, {bad}), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace cellguard::supervisor
