// The `cellguard kinematics` and `cellguard field` contract, exercised through the real executable.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "control/danger_field.hpp"
#include "control/kinematics.hpp"
#include "daemon/config/cell_config.hpp"
#include "tests/support/run_command.hpp"

namespace cellguard::tools {
namespace {

using cellguard::testing::CommandResult;

CommandResult run(const std::string& args) { return cellguard::testing::run_program("cellguard", args); }

const std::string kConfig = std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml";

control::Vector3 vec(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

TEST(Cli, KinematicsJsonHasTheContractedShapeAndValues) {
  const CommandResult r =
      run("kinematics --config " + kConfig + " --q 0.1,0.4,-0.3,0.2,0.5,-0.1 --qd 0.5,0,0,0,0,0.2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("frames") && j.contains("segments") && j.contains("jacobians"));

  const config::CellConfig config = config::load_cell_config(kConfig);
  control::JointVector q;
  q << 0.1, 0.4, -0.3, 0.2, 0.5, -0.1;
  control::JointVector qd;
  qd << 0.5, 0, 0, 0, 0, 0.2;
  control::KinematicsData data;
  control::update_kinematics(config.cell.robot, q, qd, data);

  ASSERT_EQ(j["frames"].size(), static_cast<std::size_t>(control::kNumFrames));
  for (int f = 0; f < control::kNumFrames; ++f) {
    const auto& frame = j["frames"][f];
    EXPECT_EQ(frame["name"], config.cell.robot.frame_names[f]);
    EXPECT_LT((vec(frame["position"]) - data.frame[f].translation()).norm(), 1e-12);
    ASSERT_EQ(frame["rotation"].size(), 3u);
    for (int r3 = 0; r3 < 3; ++r3) {
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(frame["rotation"][r3][c].get<double>(), data.frame[f].linear()(r3, c), 1e-12);
    }
    const auto& jac = j["jacobians"][config.cell.robot.frame_names[f]];
    ASSERT_EQ(jac.size(), 6u);
    ASSERT_EQ(jac[0].size(), 6u);
    const control::Jacobian expected = control::frame_jacobian(data, f);
    for (int row = 0; row < 6; ++row) {
      for (int col = 0; col < 6; ++col) EXPECT_NEAR(jac[row][col].get<double>(), expected(row, col), 1e-12);
    }
  }
  ASSERT_EQ(j["segments"].size(), config.cell.wire.segments.size());
  for (const auto& s : j["segments"]) {
    for (const char* key : {"from", "to", "p0", "p1", "v0", "v1"}) EXPECT_TRUE(s.contains(key)) << key;
  }
  EXPECT_EQ(j["segments"][0]["from"], "base_link");
  EXPECT_EQ(j["segments"].back()["to"], "tcp");
}

TEST(Cli, FieldJsonMatchesTheLibrary) {
  const CommandResult r =
      run("field --config " + kConfig +
          " --q 0,0.5,-0.5,0,0.6,0 --qd 0.5,0,0,0,0,0 --point 0.9,0,0.7 --point=-0.3,1,1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["points"].size(), 2u);
  const config::CellConfig config = config::load_cell_config(kConfig);
  control::JointVector q;
  q << 0, 0.5, -0.5, 0, 0.6, 0;
  control::JointVector qd;
  qd << 0.5, 0, 0, 0, 0, 0;
  control::KinematicsData data;
  control::update_kinematics(config.cell.robot, q, qd, data);
  control::WireSegments segments;
  control::update_wire_segments(config.cell.wire, data, segments);
  for (const auto& p : j["points"]) {
    for (const char* key : {"point", "cdf", "static", "kinetic", "gradient", "vector"})
      EXPECT_TRUE(p.contains(key)) << key;
    const control::FieldSample f = control::danger_field(segments.view(), vec(p["point"]));
    EXPECT_DOUBLE_EQ(p["cdf"].get<double>(), f.cdf);
    EXPECT_DOUBLE_EQ(p["static"].get<double>(), f.static_part);
    EXPECT_DOUBLE_EQ(p["kinetic"].get<double>(), f.kinetic_part);
    EXPECT_LT((vec(p["gradient"]) - f.gradient).norm(), 1e-12 * f.gradient.norm());
    EXPECT_LT((vec(p["vector"]) - f.vector).norm(), 1e-12 * f.vector.norm());
  }
  EXPECT_EQ(vec(j["points"][1]["point"]), control::Vector3(-0.3, 1, 1));
}

void expect_usage_error(const std::string& args, const std::string& fragment) {
  const CommandResult r = run(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
  EXPECT_NE(r.out.find(fragment), std::string::npos) << args << "\n" << r.out;
  // One line.
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

TEST(Cli, BadInputGivesOneLineAndExitCode2) {
  expect_usage_error("kinematics --q 0,0,0", "expected 6 comma-separated numbers, got 3");
  expect_usage_error("kinematics --q 0,0,0,0,zero,0", "'zero' is not a number");
  expect_usage_error("kinematics --q 0,0,0,0,0,0 --qd 1,2", "--qd");
  expect_usage_error("kinematics --q 0,0,0,0,0,nan", "'nan' is not a number");
  expect_usage_error("kinematics --config /nonexistent.yaml --q 0,0,0,0,0,0",
                     "/nonexistent.yaml: file not found");
  expect_usage_error("field --q 0,0,0,0,0,0 --point 1,2", "--point: expected 3");
  expect_usage_error("field --q 0,0,0,0,0,0", "--point");
  expect_usage_error("kinematics", "--q");
  expect_usage_error("nosuchcommand", "nosuchcommand");
}

TEST(Cli, HelpAndVersion) {
  CommandResult r = run("kinematics --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--qd"), std::string::npos);
  r = run("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("-ffp-contract=off"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace cellguard::tools
