// `cellguard judge` through the executable: a log with the simulator's truth (constructed here: an arm
// contact above its limit while the robot moves, a stop that clears late, a lunge) gives those figures in
// the JSON schema that tools/behaviour-table reads; a log without truth says "unknown"; a file that is not a
// log is exit 2.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/cycle.hpp"
#include "control/detection.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "tests/support/run_command.hpp"

namespace cellguard::tools {
namespace {

namespace fs = std::filesystem;
using cellguard::testing::CommandResult;
using cellguard::testing::run_cellguard;
using cyclelog::BodyPart;
using cyclelog::CycleRecord;

constexpr double kPeriod = 0.004;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::uint8_t code(auto value) { return static_cast<std::uint8_t>(value); }

cyclelog::LogHeader header() {
  cyclelog::LogHeader h;
  h.period_s = kPeriod;
  h.spot_count = 2;
  return h;  // no configuration file: the built-in parameters (d_min 0.2 m, stop_clear 1 s)
}

// 4 s: the arm touches the moving robot at 1.5 m/s from 1.0 to 1.1 s (limit 1.03 m/s); a minimum-range stop
// from 2.0 s whose cause goes at 2.2 s and which ends at 3.5 s (late); a recovery at 0.5 s that level high
// interrupts at 0.7 s (a lunge).
CycleRecord record_at(int i, bool truth) {
  CycleRecord r;
  r.cycle = i;
  r.t_s = i * kPeriod;
  const double t = r.t_s + 1e-9;
  r.sensor_age_s = kPeriod;
  r.robot_fresh = true;
  r.qd = {0.5, 0, 0, 0, 0, 0};
  r.level = code(control::DangerLevel::kLow);
  r.phase = code(control::TaskPhase::kRunning);
  r.task_time_s = r.t_s;
  for (int s = 0; s < 2; ++s) {
    r.spot_kind.push_back(code(control::ReadingKind::kNothingInRange));
    r.spot_input_m.push_back(1.0);
    r.spot_sigma_m.push_back(0.01);
    r.fate.push_back(code(control::PointFate::kNoReading));
    if (truth) r.truth.push_back(code(cyclelog::TruthHit::kNone));
  }
  r.min_separation_m = truth ? 0.5 : kNaN;
  r.sep_region =
      truth ? std::array<double, 4>{kInf, 0.6, 0.5, 0.9} : std::array<double, 4>{kNaN, kNaN, kNaN, kNaN};
  r.approach_speed_mps = truth ? 0.0 : kNaN;
  if (t >= 0.5 && t < 0.7) r.phase = code(control::TaskPhase::kRecovering);
  if (t >= 0.7 && t < 0.8) {
    r.phase = code(control::TaskPhase::kSuspended);
    r.level = code(control::DangerLevel::kHigh);
  }
  if (truth && t >= 1.0 && t < 1.1) {
    r.sep_region[static_cast<std::size_t>(BodyPart::kArm)] = 0.0;
    r.min_separation_m = 0.0;
    r.approach_speed_mps = 1.5;
  }
  if (t >= 2.0 && t < 3.5) {
    r.level = code(control::DangerLevel::kStop);
    r.phase = code(control::TaskPhase::kStopped);
    r.override_reason = code(control::OverrideReason::kMinimumRange);
    r.qd = {};
    if (t < 2.2) {
      r.spot_kind[0] = code(control::ReadingKind::kMinimumRange);
      r.fate[0] = code(control::PointFate::kCounted);
    }
  }
  return r;
}

void write_log(const fs::path& path, bool truth) {
  std::vector<std::uint8_t> buffer(1 << 16);
  cyclelog::LogWriter writer(buffer);
  ASSERT_EQ(writer.open(path.string(), header()), cyclelog::WriteStatus::kOk);
  auto record = std::make_unique<CycleRecord>();
  for (int i = 0; i < 1000; ++i) {
    *record = record_at(i, truth);
    ASSERT_EQ(writer.write(*record), cyclelog::WriteStatus::kOk);
  }
  ASSERT_EQ(writer.close(), cyclelog::WriteStatus::kOk);
}

class JudgeCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellguard-judge-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(JudgeCommand, JsonOfALogWithTruth) {
  write_log(dir_ / "truth.cglog", true);
  const CommandResult r = run_cellguard("judge --json " + (dir_ / "truth.cglog").string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["cycles"], 1000);
  EXPECT_NEAR(j["duration_s"].get<double>(), 4.0, 1e-9);
  EXPECT_EQ(j["truth"], true);
  for (const char* key : {"close_s", "close_medium_s", "close_seen_s", "close_seen_medium_s", "near_s",
                          "near_high_s", "near_seen_s", "near_seen_high_s"})
    EXPECT_TRUE(j["coverage"][key].is_number()) << key;
  EXPECT_NEAR(j["coverage"]["near_s"].get<double>(), 25 * kPeriod, 1e-9);  // the contact's cycles
  EXPECT_TRUE(j["ssm"]["below_s"].is_number());
  EXPECT_TRUE(j["ssm"]["worst_margin_m"].is_number());
  ASSERT_EQ(j["contacts"].size(), 1u);
  const auto& contact = j["contacts"][0];
  EXPECT_NEAR(contact["t_s"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(contact["end_s"].get<double>(), 1.096, 1e-9);
  EXPECT_EQ(contact["region"], "arm");
  EXPECT_DOUBLE_EQ(contact["approach_speed_mps"].get<double>(), 1.5);
  EXPECT_NEAR(contact["limit_mps"].get<double>(), 1.027, 0.001);
  EXPECT_EQ(contact["admissible"], false);
  EXPECT_EQ(j["contacts_moving"], 1);
  EXPECT_EQ(j["contacts_inadmissible"], 1);
  EXPECT_EQ(j["head_contacts_moving"], 0);
  EXPECT_EQ(j["lunges"], 1);
  EXPECT_NEAR(j["lunges_per_min"].get<double>(), 15.0, 1e-6);
  ASSERT_EQ(j["stops"].size(), 1u);
  const auto& stop = j["stops"][0];
  EXPECT_NEAR(stop["start_s"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(stop["end_s"].get<double>(), 3.5, 1e-9);
  EXPECT_EQ(stop["cause"], "minimum_range");
  EXPECT_NEAR(stop["cause_gone_s"].get<double>(), 2.2, 1e-9);
  EXPECT_EQ(stop["late"], true);
  EXPECT_EQ(j["stops_late"], 1);
  EXPECT_TRUE(j["progress"]["low_medium_s"].is_number());
  EXPECT_TRUE(j["progress"]["task_advance_s"].is_number());
  EXPECT_EQ(j["presence_limited_s"], 0.0);
}

TEST_F(JudgeCommand, ALogWithoutTruthSaysUnknown) {
  write_log(dir_ / "real.cglog", false);
  const CommandResult text = run_cellguard("judge " + (dir_ / "real.cglog").string());
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("coverage: unknown (no simulator truth)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("contacts: unknown (no simulator truth)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("stops: 1, 1 clearing late"), std::string::npos) << text.out;
  const CommandResult r = run_cellguard("judge --json " + (dir_ / "real.cglog").string());
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["truth"], false);
  EXPECT_TRUE(j["contacts"].is_null());
  EXPECT_TRUE(j["coverage"]["close_s"].is_null());
  EXPECT_TRUE(j["ssm"]["below_s"].is_null());
  EXPECT_EQ(j["lunges"], 1);
}

TEST_F(JudgeCommand, AFileThatIsNotALogIsExitTwo) {
  std::ofstream(dir_ / "junk.cglog") << "not a log\n";
  const CommandResult r = run_cellguard("judge " + (dir_ / "junk.cglog").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cellguard judge: "), std::string::npos) << r.out;
  EXPECT_EQ(run_cellguard("judge --help").exit_code, 0);
}

}  // namespace
}  // namespace cellguard::tools
