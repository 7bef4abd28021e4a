// `cellguard replay` through the executable: a simulation's log replays bit for bit; a changed output, a
// changed output below the tolerance of another build (--exact), a changed input, a truncated tail, a
// what-if configuration and an unusable file each give their exit code and say what they found.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "tests/support/read_file.hpp"
#include "tests/support/run_command.hpp"

namespace cellguard::tools {
namespace {

namespace fs = std::filesystem;
using cellguard::testing::CommandResult;
using cellguard::testing::run_cellguard;

using cellguard::testing::read_file;

// Copies a log record by record, letting `edit` change the record of one cycle and `edit_header` the header.
template <class Edit, class EditHeader>
void copy_log(const fs::path& from, const fs::path& to, std::int64_t cycle, Edit edit,
              EditHeader edit_header) {
  cyclelog::LogReader reader(from.string());
  auto header = std::make_unique<cyclelog::LogHeader>(reader.header());
  edit_header(*header);
  std::vector<std::uint8_t> buffer(1 << 16);
  cyclelog::LogWriter writer(buffer);
  ASSERT_EQ(writer.open(to.string(), *header), cyclelog::WriteStatus::kOk);
  auto record = std::make_unique<cyclelog::CycleRecord>();
  for (cyclelog::LogReader::Item item; (item = reader.next()) != cyclelog::LogReader::Item::kEnd;) {
    if (item == cyclelog::LogReader::Item::kEvent) {
      writer.write(reader.event());
      continue;
    }
    *record = reader.record();
    if (record->cycle == cycle && !edit(*record)) continue;  // false: drop the record
    ASSERT_EQ(writer.write(*record), cyclelog::WriteStatus::kOk);
  }
  ASSERT_EQ(writer.close(), cyclelog::WriteStatus::kOk);
}

template <class Edit>
void copy_log(const fs::path& from, const fs::path& to, std::int64_t cycle, Edit edit) {
  copy_log(from, to, cycle, edit, [](cyclelog::LogHeader&) {});
}

class ReplayCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cellguard-replay-" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    // Pick-and-place with the workers: every level, suspensions and recoveries within 12 s.
    const CommandResult run = run_cellguard(
        "simulate --quiet --seed 7 --scenario " + std::string(CELLGUARD_SOURCE_DIR) +
        "/config/scenarios/pick-and-place.yaml --duration 12 --out " + (*dir_ / "run.cglog").string());
    ASSERT_EQ(run.exit_code, 0) << run.out;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path log() { return *dir_ / "run.cglog"; }
  static fs::path file(const char* name) { return *dir_ / name; }

  static fs::path* dir_;
};

fs::path* ReplayCommand::dir_ = nullptr;

TEST_F(ReplayCommand, ASimulationReplaysBitForBit) {
  const CommandResult r = run_cellguard("replay --quiet " + log().string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("3000 records, 3000 checked, 0 divergent"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("every checked cycle matched bit for bit"), std::string::npos) << r.out;

  // --out writes the replayed outputs: the same records, so the same bytes.
  const CommandResult out =
      run_cellguard("replay --quiet " + log().string() + " --out " + file("again.cglog").string());
  ASSERT_EQ(out.exit_code, 0) << out.out;
  EXPECT_TRUE(read_file(log()) == read_file(file("again.cglog")));
}

TEST_F(ReplayCommand, AChangedOutputIsTheFirstDivergence) {
  copy_log(log(), file("m.cglog"), 1500, [](cyclelog::CycleRecord& r) {
    r.m = std::nextafter(r.m, 0.0);  // one bit
    return true;
  });
  const CommandResult r = run_cellguard("replay --quiet --json " + file("m.cglog").string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  const auto summary = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(summary["divergent_cycles"], 1);
  EXPECT_EQ(summary["first_divergence"]["cycle"], 1500);
  EXPECT_EQ(summary["first_divergence"]["field"], "m");
  EXPECT_EQ(summary["match"], "exact");
}

TEST_F(ReplayCommand, ExactRefusesADifferenceThatTheToleranceOfAnotherBuildAccepts) {
  // A log of another build with one output 1 nrad off, far below the tolerance of q_ref (1 urad).
  copy_log(
      log(), file("other-build.cglog"), 1500,
      [](cyclelog::CycleRecord& r) {
        r.q_ref[2] += 1e-9;
        return true;
      },
      [](cyclelog::LogHeader& h) { ASSERT_TRUE(h.build_commit.assign("another-commit")); });

  const CommandResult tolerant = run_cellguard("replay --quiet " + file("other-build.cglog").string());
  EXPECT_EQ(tolerant.exit_code, 0) << tolerant.out;
  EXPECT_NE(tolerant.out.find("the log was written by another build"), std::string::npos) << tolerant.out;
  EXPECT_NE(tolerant.out.find("3000 records, 3000 checked, 0 divergent"), std::string::npos) << tolerant.out;
  EXPECT_NE(tolerant.out.find("every checked cycle matched within the tolerances"), std::string::npos)
      << tolerant.out;

  const CommandResult exact = run_cellguard("replay --quiet --exact " + file("other-build.cglog").string());
  EXPECT_EQ(exact.exit_code, 1) << exact.out;
  EXPECT_NE(exact.out.find("--exact: every output must still match bit for bit"), std::string::npos)
      << exact.out;
  EXPECT_NE(exact.out.find("3000 records, 3000 checked, 1 divergent"), std::string::npos) << exact.out;
  EXPECT_NE(exact.out.find("first divergence: cycle 1500, "), std::string::npos) << exact.out;
  EXPECT_NE(exact.out.find(", q_ref[2]: recorded "), std::string::npos) << exact.out;
  EXPECT_NE(exact.out.find("DIVERGED"), std::string::npos) << exact.out;

  const CommandResult json =
      run_cellguard("replay --quiet --exact --json " + file("other-build.cglog").string());
  EXPECT_EQ(json.exit_code, 1) << json.out;
  const auto summary = nlohmann::json::parse(json.out.substr(json.out.find('{')));
  EXPECT_EQ(summary["match"], "exact");
  EXPECT_EQ(summary["divergent_cycles"], 1);
  EXPECT_EQ(summary["first_divergence"]["cycle"], 1500);
  EXPECT_EQ(summary["first_divergence"]["field"], "q_ref[2]");

  // The unchanged log of this build replays with --exact as without it.
  const CommandResult same = run_cellguard("replay --quiet --exact " + log().string());
  EXPECT_EQ(same.exit_code, 0) << same.out;
  EXPECT_NE(same.out.find("every checked cycle matched bit for bit"), std::string::npos) << same.out;
}

TEST_F(ReplayCommand, AChangedInputDivergesFromItsCycleOn) {
  // A worker's hand 10 cm nearer on the spot that attains CDF_n in the middle of the approach.
  std::int64_t changed = -1;
  copy_log(log(), file("input.cglog"), 2000, [&](cyclelog::CycleRecord& r) {
    for (std::size_t i = 0; i < r.spot_kind.size(); ++i)
      r.spot_input_m[i] = std::max(0.1, r.spot_input_m[i] - 0.1);
    r.spot_kind[0] = 0;  // valid
    changed = r.cycle;
    return true;
  });
  ASSERT_EQ(changed, 2000);
  const CommandResult r = run_cellguard("replay --quiet --json " + file("input.cglog").string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  const auto summary = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(summary["first_divergence"]["cycle"], 2000);
  EXPECT_GE(summary["divergent_cycles"].get<int>(), 1);
}

TEST_F(ReplayCommand, ADroppedRecordStopsTheCheckAndSaysSo) {
  copy_log(log(), file("gap.cglog"), 1000, [](cyclelog::CycleRecord&) { return false; });
  const CommandResult r = run_cellguard("replay --quiet " + file("gap.cglog").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;  // what it could check matched
  EXPECT_NE(r.out.find("2999 records, 1000 checked, 0 divergent"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not checked: records 1000 to 1000 are missing"), std::string::npos) << r.out;
}

TEST_F(ReplayCommand, ATruncatedLogReplaysUpToItsLastWholeRecord) {
  const std::string bytes = read_file(log());
  std::ofstream(file("cut.cglog"), std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  const CommandResult r = run_cellguard("replay --quiet " + file("cut.cglog").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("not checked: the log ends inside a sample (truncated"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 divergent"), std::string::npos) << r.out;
}

TEST_F(ReplayCommand, AWhatIfSummarisesWhatChanged) {
  // The same cell with a wider hysteresis: the thresholds file is found relative to the configuration's
  // folder.
  const std::string config_dir = std::string(CELLGUARD_SOURCE_DIR) + "/config";
  std::string text = read_file(config_dir + "/cellguard.yaml");
  const std::string key = "  level_hysteresis: 0.1";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "  level_hysteresis: 0.4");
  const fs::path what_if = fs::path(config_dir) / ("replay-what-if-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(what_if) << text;
  const CommandResult r = run_cellguard("replay --quiet " + log().string() + " --config " + what_if.string() +
                                        " --report " + file("report.csv").string());
  fs::remove(what_if);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("(what-if: not the recorded configuration)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("time per level (s), recorded -> replayed: low "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("last divergence: cycle "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the what-if changed the outputs"), std::string::npos) << r.out;
  // The safety case of both, the replayed levels over the recorded truth and motion.
  EXPECT_NE(r.out.find("recorded outputs:\n  safety case (ISO/TS 15066 oracle"), std::string::npos) << r.out;
  EXPECT_NE(
      r.out.find("replayed outputs (the log's truth and motion with the replayed levels):\n  safety case"),
      std::string::npos)
      << r.out;
  const std::string report = read_file(file("report.csv"));
  EXPECT_EQ(report.rfind("cycle,t,level_recorded,level_replayed,", 0), 0u) << report.substr(0, 200);
  EXPECT_EQ(std::count(report.begin(), report.end(), '\n'), 3001);

  // The recorded configuration given as --config is not a what-if.
  const CommandResult same =
      run_cellguard("replay --quiet " + log().string() + " --config " + config_dir + "/cellguard.yaml");
  EXPECT_EQ(same.exit_code, 0) << same.out;
}

TEST_F(ReplayCommand, AFileThatIsNotALogIsExitTwo) {
  std::ofstream(file("junk.cglog")) << "not a log\n";
  const CommandResult r = run_cellguard("replay " + file("junk.cglog").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("not a cellguard log"), std::string::npos) << r.out;
  EXPECT_EQ(run_cellguard("replay " + file("missing.cglog").string()).exit_code, 2);
}

}  // namespace
}  // namespace cellguard::tools
