#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/config/cell_config.hpp"
#include "daemon/config/controller_config.hpp"
#include "tests/config/yaml_file_fixture.hpp"

namespace cellguard::config {
namespace {

using testing::config_error_of;
using testing::line_of;
using testing::write_yaml;

const std::string kCellConfig = std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml";
const std::string kCellPcConfig = std::string(CELLGUARD_SOURCE_DIR) + "/config/cell-pc.yaml";
const std::string kDerivedThresholds = std::string(CELLGUARD_SOURCE_DIR) + "/config/thresholds/derived.yaml";
const std::string kPaperThresholds = std::string(CELLGUARD_SOURCE_DIR) + "/config/thresholds/paper.yaml";

control::ControllerParams params_from(const std::string& name, const std::string& body) {
  return load_controller_params(write_yaml(name, "controller:\n" + body));
}

TEST(ControllerConfig, StartUpHysteresisAndEvasionBoundKeys) {
  const control::ControllerParams p =
      params_from("keys.yaml",
                  "  ready_frames: 7\n  level_hysteresis: 0.2\n  evasion_joint_margin: 0.05\n"
                  "  evasion_max_offset: [0.5, 0.5, 0.4, 1.0, 1.0, 1.5]\n");
  EXPECT_EQ(p.ready_frames, 7);
  EXPECT_EQ(p.level_hysteresis, 0.2);
  EXPECT_EQ(p.evasion_joint_margin, 0.05);
  EXPECT_EQ(p.evasion_max_offset[2], 0.4);
  EXPECT_EQ(p.evasion_max_offset[5], 1.5);
  EXPECT_THROW(params_from("bad.yaml", "  ready_frames: 0\n"), ConfigError);
  EXPECT_THROW(params_from("bad.yaml", "  evasion_max_offset: -0.1\n"), ConfigError);
}

TEST(ControllerConfig, ShippedSectionHoldsTheDefaults) {
  const control::ControllerParams loaded = load_controller_params(kCellConfig);
  const control::ControllerParams defaults;
  EXPECT_EQ(loaded.period_s, defaults.period_s);
  EXPECT_EQ(loaded.mass, defaults.mass);
  EXPECT_EQ(loaded.damping, defaults.damping);
  EXPECT_EQ(loaded.cdf_release_s, defaults.cdf_release_s);
  // The task-release thresholds are the exception: derived for this field (ShippedFilesUseTheDerived...).
  EXPECT_EQ(loaded.high_rows, defaults.high_rows);
  EXPECT_EQ(loaded.low_rows, defaults.low_rows);
  EXPECT_EQ(loaded.k_high, defaults.k_high);
  EXPECT_EQ(loaded.k_low, defaults.k_low);
  EXPECT_EQ(loaded.damping_lambda, defaults.damping_lambda);
  EXPECT_EQ(loaded.singular_threshold, defaults.singular_threshold);
  EXPECT_EQ(loaded.recovery.linear_speed, defaults.recovery.linear_speed);
  EXPECT_EQ(loaded.recovery.linear_accel, defaults.recovery.linear_accel);
  EXPECT_EQ(loaded.recovery.angular_speed, defaults.recovery.angular_speed);
  EXPECT_EQ(loaded.recovery.angular_accel, defaults.recovery.angular_accel);
  EXPECT_EQ(loaded.max_acceleration, defaults.max_acceleration);
  EXPECT_EQ(loaded.velocity_scale, defaults.velocity_scale);
  EXPECT_EQ(loaded.position_margin, defaults.position_margin);
  EXPECT_EQ(loaded.sensor_stale_s, defaults.sensor_stale_s);
  EXPECT_EQ(loaded.robot_stale_s, defaults.robot_stale_s);
  EXPECT_EQ(loaded.max_consecutive_overruns, defaults.max_consecutive_overruns);
  EXPECT_EQ(loaded.stop_clear_s, defaults.stop_clear_s);
}

TEST(ControllerConfig, PaperValuesOfSectionSix) {
  const control::ControllerParams p = load_controller_params(kCellConfig);
  EXPECT_EQ(p.k_high, 1.0);
  EXPECT_EQ(p.k_low, 10.0);
  // The paper's thresholds are the preset thresholds/paper.yaml (the built-in defaults are derived.yaml's).
  const control::ControllerParams paper =
      params_from("paper.yaml", "  thresholds: " + kPaperThresholds + "\n");
  EXPECT_EQ(paper.delta_th, 11.5);
  EXPECT_EQ(paper.delta_th_f, 7.5);
  EXPECT_EQ(paper.epsilon, 0.15);
  EXPECT_EQ(paper.epsilon_f, 0.25);
}

// Both shipped cell configurations take their thresholds from thresholds/derived.yaml.
TEST(ControllerConfig, ShippedFilesUseTheDerivedThresholds) {
  const control::ControllerParams derived =
      params_from("derived.yaml", "  thresholds: " + kDerivedThresholds + "\n");
  // The built-in defaults are the derived thresholds.
  EXPECT_EQ(derived.delta_th, control::ControllerParams{}.delta_th);
  EXPECT_EQ(derived.epsilon, control::ControllerParams{}.epsilon);
  EXPECT_EQ(derived.delta_th_f, control::ControllerParams{}.delta_th_f);
  EXPECT_EQ(derived.epsilon_f, control::ControllerParams{}.epsilon_f);
  for (const std::string& file : {kCellConfig, kCellPcConfig}) {
    const control::ControllerParams p = load_controller_params(file);
    EXPECT_EQ(p.delta_th, derived.delta_th) << file;
    EXPECT_EQ(p.epsilon, derived.epsilon) << file;
    EXPECT_EQ(p.delta_th_f, derived.delta_th_f) << file;
    EXPECT_EQ(p.epsilon_f, derived.epsilon_f) << file;
  }
  // cell-pc.yaml names nothing else in `controller:`: the same controller as the simulated cell.
  EXPECT_EQ(load_controller_params(kCellPcConfig).mass, load_controller_params(kCellConfig).mass);
}

// A cell file in <tmp>/<folder>/cell.yaml and a thresholds file at <tmp>/<folder>/<thresholds_path>.
struct ThresholdsCase {
  std::string cell;
  std::string thresholds;
};

ThresholdsCase write_thresholds_case(const std::string& folder, const std::string& cell_text,
                                     const std::string& thresholds_path, const std::string& thresholds_text) {
  const std::filesystem::path base = std::filesystem::path(::testing::TempDir()) / folder;
  const std::filesystem::path thresholds = (base / thresholds_path).lexically_normal();
  std::filesystem::create_directories(thresholds.parent_path());
  std::filesystem::create_directories(base);
  std::ofstream(base / "cell.yaml") << cell_text;
  std::ofstream(thresholds) << thresholds_text;
  return {(base / "cell.yaml").string(), thresholds.string()};
}

const std::string kGoodThresholds =
    "# test values\n"
    "delta_th: 20.0\n"
    "epsilon: 0.1\n"
    "delta_th_f: 12.0\n"
    "epsilon_f: 0.2\n";

TEST(ControllerConfigThresholds, FileGivesTheFourValues) {
  const ThresholdsCase c = write_thresholds_case(
      "thresholds-loads", "controller:\n  k_low: 5.0\n  thresholds: t.yaml\n", "t.yaml", kGoodThresholds);
  const control::ControllerParams p = load_controller_params(c.cell);
  EXPECT_EQ(p.delta_th, 20.0);
  EXPECT_EQ(p.epsilon, 0.1);
  EXPECT_EQ(p.delta_th_f, 12.0);
  EXPECT_EQ(p.epsilon_f, 0.2);
  EXPECT_EQ(p.k_low, 5.0);  // the rest of the section still reads
}

TEST(ControllerConfigThresholds, RelativePathIsRelativeToTheCellFile) {
  // Resolved against the cell file's folder, not the working directory.
  const ThresholdsCase c =
      write_thresholds_case("thresholds-relative/cells", "controller:\n  thresholds: ../presets/t.yaml\n",
                            "../presets/t.yaml", kGoodThresholds);
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(std::filesystem::path(::testing::TempDir()));
  control::ControllerParams p;
  EXPECT_NO_THROW(p = load_controller_params(c.cell));
  std::filesystem::current_path(cwd);
  EXPECT_EQ(p.delta_th, 20.0);
  EXPECT_EQ(p.epsilon_f, 0.2);
}

TEST(ControllerConfigThresholds, AbsolutePathIsTakenAsIs) {
  const ThresholdsCase c = write_thresholds_case("thresholds-absolute", "", "t.yaml", kGoodThresholds);
  const control::ControllerParams p =
      params_from("thresholds-absolute.yaml", "  thresholds: " + c.thresholds + "\n");
  EXPECT_EQ(p.delta_th_f, 12.0);
}

TEST(ControllerConfigThresholds, MissingFileNamesTheKey) {
  const std::string text = "controller:\n  period: 0.004\n  thresholds: nowhere/t.yaml\n";
  const std::string file = write_yaml("thresholds-missing.yaml", text);
  const std::string message = config_error_of([&] { load_controller_params(file); });
  const std::string where =
      file + ":" + std::to_string(line_of(text, "thresholds")) + ": controller.thresholds: ";
  EXPECT_EQ(message.rfind(where, 0), 0u) << message;
  EXPECT_NE(message.find("nowhere/t.yaml' not found"), std::string::npos) << message;
}

TEST(ControllerConfigThresholds, InlineKeyWithTheFileIsRefused) {
  for (const char* key : {"delta_th", "epsilon", "delta_th_f", "epsilon_f"}) {
    const std::string text =
        std::string("controller:\n  thresholds: t.yaml\n  k_high: 1.0\n  ") + key + ": 0.2\n";
    const ThresholdsCase c =
        write_thresholds_case(std::string("thresholds-conflict-") + key, text, "t.yaml", kGoodThresholds);
    const std::string message = config_error_of([&] { load_controller_params(c.cell); });
    const std::string where = c.cell + ":4: controller." + key + ": ";
    EXPECT_EQ(message.rfind(where, 0), 0u) << message << "\nexpected to start with " << where;
    EXPECT_NE(message.find("also given by controller.thresholds (t.yaml)"), std::string::npos) << message;
  }
}

struct BadThresholds {
  const char* name;
  const char* text;    // the thresholds file
  const char* marker;  // text on the line the error must name
  const char* key;     // key path the error must name
  const char* why;
};

class ControllerThresholdsFileErrors : public ::testing::TestWithParam<BadThresholds> {};

// Errors in the thresholds file name that file, its line and the key.
TEST_P(ControllerThresholdsFileErrors, NameTheThresholdsFile) {
  const BadThresholds& b = GetParam();
  const ThresholdsCase c =
      write_thresholds_case(std::string("thresholds-bad-") + b.name,
                            "controller:\n  thresholds: sub/t.yaml\n", "sub/t.yaml", b.text);
  const std::string message = config_error_of([&] { load_controller_params(c.cell); });
  const std::string where =
      c.thresholds + ":" + std::to_string(line_of(b.text, b.marker)) + ": " + b.key + ": ";
  EXPECT_EQ(message.rfind(where, 0), 0u) << message << "\nexpected to start with " << where;
  EXPECT_NE(message.find(b.why), std::string::npos) << message;
}

const BadThresholds kBadThresholds[] = {
    {"epsilon-one", "delta_th: 20\nepsilon: 1.0\ndelta_th_f: 12\nepsilon_f: 0.2\n", "epsilon:", "epsilon",
     "(0, 1)"},
    {"not-a-number", "delta_th: high\nepsilon: 0.1\ndelta_th_f: 12\nepsilon_f: 0.2\n", "high", "delta_th",
     "not a finite number"},
    {"negative", "delta_th: 20\nepsilon: 0.1\ndelta_th_f: -12\nepsilon_f: 0.2\n", "delta_th_f", "delta_th_f",
     "> 0"},
    {"bands-overlap", "delta_th: 20\nepsilon: 0.1\ndelta_th_f: 16\nepsilon_f: 0.2\n", "delta_th_f",
     "delta_th_f", "must be <= delta_th * (1 - epsilon)"},
    {"unknown-key", "delta_th: 20\nepsilon: 0.1\ndelta_th_f: 12\nepsilon_f: 0.2\nk_low: 3\n", "k_low",
     "k_low", "unknown key"},
    {"missing-key", "# three only\ndelta_th: 20\nepsilon: 0.1\ndelta_th_f: 12\n", "delta_th:", "epsilon_f",
     "missing"},
    {"not-a-map", "- 20\n- 0.1\n", "- 20", "(top level)", "must be a map"},
};

INSTANTIATE_TEST_SUITE_P(All, ControllerThresholdsFileErrors, ::testing::ValuesIn(kBadThresholds),
                         [](const ::testing::TestParamInfo<BadThresholds>& param_info) {
                           return testing::identifier(param_info.param.name);
                         });

TEST(ControllerConfig, CellConfigStillLoadsWithTheSection) { EXPECT_NO_THROW(load_cell_config(kCellConfig)); }

TEST(ControllerConfig, MissingSectionGivesDefaults) {
  const control::ControllerParams p = load_controller_params(write_yaml("no-controller.yaml", "robot: {}\n"));
  EXPECT_EQ(p.delta_th, control::ControllerParams{}.delta_th);
  EXPECT_EQ(p.mass, control::ControllerParams{}.mass);
}

TEST(ControllerConfig, ReadsScalarsListsAndRows) {
  const control::ControllerParams p = params_from("values.yaml",
                                                  "  period: 0.008\n"
                                                  "  mass: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]\n"
                                                  "  damping: 2.5\n"
                                                  "  delta_th: 20\n"
                                                  "  high_rows: [x, y, z, rz]\n"
                                                  "  low_rows: [rx, ry]\n"
                                                  "  recovery: {linear_speed: 0.1}\n"
                                                  "  max_acceleration: [1, 2, 3, 4, 5, 6]\n"
                                                  "  sensor_stale: 0.012\n"
                                                  "  robot_stale: 0.016\n"
                                                  "  max_consecutive_overruns: 5\n");
  EXPECT_EQ(p.period_s, 0.008);
  EXPECT_EQ(p.mass[0], 0.1);
  EXPECT_EQ(p.mass[5], 0.6);
  EXPECT_EQ(p.damping, control::JointVector::Constant(2.5));
  EXPECT_EQ(p.delta_th, 20.0);
  EXPECT_EQ(p.high_rows, (control::TaskRows{true, true, true, false, false, true}));
  EXPECT_EQ(p.low_rows, (control::TaskRows{false, false, false, true, true, false}));
  EXPECT_EQ(p.recovery.linear_speed, 0.1);
  EXPECT_EQ(p.recovery.angular_speed, control::MotionLimits{}.angular_speed);  // not given: default
  EXPECT_EQ(p.max_acceleration[3], 4.0);
  EXPECT_EQ(p.sensor_stale_s, 0.012);
  EXPECT_EQ(p.robot_stale_s, 0.016);
  EXPECT_EQ(p.max_consecutive_overruns, 5);
  EXPECT_EQ(p.epsilon, control::ControllerParams{}.epsilon);
}

TEST(ControllerConfig, LowRowsMayBeEmpty) {
  const control::ControllerParams p = params_from("no-low.yaml", "  low_rows: []\n");
  EXPECT_EQ(p.low_rows, (control::TaskRows{}));
}

struct BadCase {
  const char* name;
  const char* body;    // the `controller:` section's lines
  const char* marker;  // text on the line the error must name
  const char* key;     // key path the error must name
  const char* why;     // part of the reason
};

class ControllerConfigErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(ControllerConfigErrors, NameFileLineAndKey) {
  const BadCase& c = GetParam();
  const std::string text = std::string("# a cell\ncontroller:\n") + c.body;
  const std::string file = write_yaml(std::string("bad-") + c.name + ".yaml", text);
  const std::string message = config_error_of([&] { load_controller_params(file); });
  const std::string where = file + ":" + std::to_string(line_of(text, c.marker)) + ": " + c.key + ": ";
  EXPECT_EQ(message.rfind(where, 0), 0u) << message << "\nexpected to start with " << where;
  EXPECT_NE(message.find(c.why), std::string::npos) << message;
}

const BadCase kBadCases[] = {
    {"unknown-key", "  period: 0.004\n  epsilonn: 0.1\n", "epsilonn", "controller.epsilonn", "unknown key"},
    {"wrong-type", "  mass: heavy\n", "heavy", "controller.mass", "not a finite number"},
    {"list-size", "  damping: [1, 1, 1, 1, 1]\n", "damping", "controller.damping", "list of 6"},
    {"negative-mass", "  mass: [0.1, 0.1, -0.1, 0.1, 0.1, 0.1]\n", "mass", "controller.mass[2]", "> 0"},
    {"zero-damping", "  damping: 0\n", "damping", "controller.damping", "> 0"},
    {"epsilon-one", "  epsilon: 1.0\n", "epsilon", "controller.epsilon", "(0, 1)"},
    {"epsilon-f-zero", "  epsilon_f: 0\n", "epsilon_f", "controller.epsilon_f", "(0, 1)"},
    {"bands-overlap", "  delta_th: 11.5\n  delta_th_f: 9.8\n", "delta_th_f", "controller.delta_th_f",
     "must be <= delta_th * (1 - epsilon)"},
    {"bands-overlap-by-epsilon", "  epsilon: 0.3\n  delta_th: 11.5\n", "delta_th:", "controller.delta_th",
     "orientation release must end"},
    {"negative-threshold", "  delta_th: -1\n", "delta_th", "controller.delta_th", "> 0"},
    {"rows-overlap", "  high_rows: [x, y, z]\n  low_rows: [z, rx]\n", "low_rows", "controller.low_rows",
     "'z' is in both"},
    {"rows-overlap-default-low", "  high_rows: [x, rx]\n", "high_rows", "controller.high_rows",
     "'rx' is in both"},
    {"empty-high", "  high_rows: []\n  low_rows: [rx]\n", "high_rows", "controller.high_rows",
     "at least one row"},
    {"unknown-row", "  high_rows: [x, y, w]\n", "high_rows", "controller.high_rows[2]", "unknown row 'w'"},
    {"duplicate-row", "  high_rows: [x, x]\n", "high_rows", "controller.high_rows[1]", "given twice"},
    {"rows-not-list", "  high_rows: xyz\n", "high_rows", "controller.high_rows", "list of row names"},
    {"period-range", "  period: 0.5\n", "period", "controller.period", "out of range"},
    {"k-low-zero", "  k_low: 0\n", "k_low", "controller.k_low", "> 0"},
    {"lambda-range", "  damping_lambda: 2\n", "damping_lambda", "controller.damping_lambda", "out of range"},
    {"recovery-key", "  recovery: {linear_sped: 0.2}\n", "recovery", "controller.recovery.linear_sped",
     "unknown key"},
    {"recovery-value", "  recovery:\n    angular_accel: -2\n", "angular_accel",
     "controller.recovery.angular_accel", "> 0"},
    {"velocity-scale-zero", "  velocity_scale: 0\n", "velocity_scale", "controller.velocity_scale", "(0, 1]"},
    {"velocity-scale-big", "  velocity_scale: 1.5\n", "velocity_scale", "controller.velocity_scale",
     "out of range"},
    {"margin-negative", "  position_margin: -0.1\n", "position_margin", "controller.position_margin",
     "out of range"},
    {"sensor-stale-short", "  period: 0.004\n  sensor_stale: 0.002\n", "sensor_stale",
     "controller.sensor_stale", ">= the period"},
    {"robot-stale-default-short", "  period: 0.01\n", "period", "controller", ">= the period"},
    {"overruns-zero", "  max_consecutive_overruns: 0\n", "max_consecutive",
     "controller.max_consecutive_overruns", "out of range"},
    {"overruns-float", "  max_consecutive_overruns: 2.5\n", "max_consecutive",
     "controller.max_consecutive_overruns", "not an integer"},
    {"stop-clear-negative", "  stop_clear: -1\n", "stop_clear", "controller.stop_clear", "out of range"},
    {"not-a-map", "  - 1\n", "- 1", "controller", "must be a map"},
};

INSTANTIATE_TEST_SUITE_P(All, ControllerConfigErrors, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& param_info) {
                           return testing::identifier(param_info.param.name);
                         });

}  // namespace
}  // namespace cellguard::config

namespace cellguard::config {
namespace {

control::ControllerParams params_with_safety(const std::string& name, const std::string& body) {
  return load_controller_params(testing::write_yaml(name, "safety:\n  presence_limit:\n" + body));
}

TEST(PresenceLimitConfig, ShippedFilesTurnItOnWithTheDatasheetMasses) {
  for (const std::string& file : {kCellConfig, kCellPcConfig}) {
    const control::ControllerParams p = load_controller_params(file);
    EXPECT_TRUE(p.presence.enabled) << file;
    EXPECT_DOUBLE_EQ(p.presence.robot_mass_kg, 98.0 / 2.0 + 6.0) << file;
    EXPECT_DOUBLE_EQ(p.presence.reach_m, 1.0) << file;
    EXPECT_TRUE(p.recovery_wait) << file;
  }
  // Built in off, so that a log recorded without the keys replays as it ran.
  EXPECT_FALSE(control::ControllerParams{}.presence.enabled);
  EXPECT_FALSE(control::ControllerParams{}.recovery_wait);
  EXPECT_FALSE(load_controller_params(testing::write_yaml("none.yaml", "robot: {}\n")).presence.enabled);
}

TEST(PresenceLimitConfig, ReadsEveryKeyAndAPresentSectionMeansOn) {
  const control::ControllerParams p = params_with_safety(
      "presence.yaml",
      "    reach: 0.8\n    hold: 3.5\n    moving_mass: 60\n    payload: 1.5\n    stature: [1.6, 1.9]\n"
      "    floor_height: -0.4\n");
  EXPECT_TRUE(p.presence.enabled);
  EXPECT_DOUBLE_EQ(p.presence.reach_m, 0.8);
  EXPECT_DOUBLE_EQ(p.presence.hold_s, 3.5);
  EXPECT_DOUBLE_EQ(p.presence.robot_mass_kg, 31.5);
  EXPECT_DOUBLE_EQ(p.presence.shortest_m, 1.6);
  EXPECT_DOUBLE_EQ(p.presence.tallest_m, 1.9);
  EXPECT_DOUBLE_EQ(p.presence.floor_z_m, -0.4);
  EXPECT_FALSE(params_with_safety("off.yaml", "    enabled: false\n").presence.enabled);
}

TEST(PresenceLimitConfig, BadKeysNameTheKey) {
  const std::string typo = config_error_of([] { params_with_safety("typo.yaml", "    reech: 1.0\n"); });
  EXPECT_NE(typo.find("safety.presence_limit.reech"), std::string::npos) << typo;
  const std::string order =
      config_error_of([] { params_with_safety("order.yaml", "    stature: [1.9, 1.6]\n"); });
  EXPECT_NE(order.find("safety.presence_limit.stature"), std::string::npos) << order;
  const std::string mass = config_error_of([] { params_with_safety("mass.yaml", "    payload: -1\n"); });
  EXPECT_NE(mass.find("safety.presence_limit.payload"), std::string::npos) << mass;
  const std::string section = config_error_of(
      [] { load_controller_params(testing::write_yaml("section.yaml", "safety:\n  presense_limit: {}\n")); });
  EXPECT_NE(section.find("safety.presense_limit"), std::string::npos) << section;
}

}  // namespace
}  // namespace cellguard::config
