#include "daemon/config/cell_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "control/beam_model.hpp"
#include "control/kinematics.hpp"
#include "daemon/config/sensing_setup.hpp"
#include "daemon/config/yaml_reader.hpp"

namespace cellguard::config {
namespace {

namespace fs = std::filesystem;

const std::string kConfig = std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml";

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Writes a variant of the default configuration into a temporary folder beside copies of the files it
// names, and returns the error message of loading it ("" when it loads).
class ConfigVariant : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellguard-config-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::copy(std::string(CELLGUARD_SOURCE_DIR) + "/config", dir_, fs::copy_options::recursive);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string load_variant(const std::string& from, const std::string& to,
                           const std::string& file = "cellguard.yaml") {
    const fs::path path = dir_ / file;
    std::string text = read_file(path);
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "test text not found: " << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    std::ofstream(path) << text;
    try {
      load_cell_config((dir_ / "cellguard.yaml").string());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST(CellConfig, TheSymmetricWristTableIsTheDefaultTablePlusTheMirrorImagesOfSpots18And20) {
  const CellConfig config = load_cell_config(kConfig);
  const std::string spots = std::string(CELLGUARD_SOURCE_DIR) + "/config/spots/";
  const control::SpotTable twenty = read_spot_table(spots + "irb140-20.yaml", config.cell.robot);
  const control::SpotTable table = config.cell.spots;
  EXPECT_EQ(config.spots_path, spots + "irb140-22.yaml");
  ASSERT_EQ(twenty.spots.size(), 20u);
  ASSERT_EQ(table.spots.size(), 22u);
  for (std::size_t i = 0; i < twenty.spots.size(); ++i) {
    EXPECT_EQ(table.spots[i].id, twenty.spots[i].id);
    EXPECT_EQ(table.spots[i].frame, twenty.spots[i].frame);
    EXPECT_EQ(table.spots[i].channel, twenty.spots[i].channel);
    EXPECT_TRUE(table.spots[i].frame_to_spot.isApprox(twenty.spots[i].frame_to_spot, 1e-12)) << i;
  }
  // S = diag(1, -1, 1) in the link frame: position and measuring axis mirrored, on the same link.
  const control::Vector3 flip(1.0, -1.0, 1.0);
  for (const auto& [mirror, original] : {std::pair{20, 17}, std::pair{21, 19}}) {
    const control::Spot& m = table.spots[static_cast<std::size_t>(mirror)];
    const control::Spot& o = twenty.spots[static_cast<std::size_t>(original)];
    EXPECT_EQ(m.id, mirror + 1);
    EXPECT_EQ(m.channel, mirror);
    EXPECT_EQ(m.frame, o.frame);
    EXPECT_TRUE(
        m.frame_to_spot.translation().isApprox(o.frame_to_spot.translation().cwiseProduct(flip), 1e-3))
        << m.id;
    const control::Vector3 axis = m.frame_to_spot.linear().col(2);
    EXPECT_TRUE(axis.isApprox(o.frame_to_spot.linear().col(2).cwiseProduct(flip), 1e-3)) << m.id;
  }
}

TEST(CellConfig, LoadsTheDefaultConfiguration) {
  const CellConfig config = load_cell_config(kConfig);
  EXPECT_EQ(config.cell.robot.name, "abb_irb140");
  EXPECT_EQ(config.cell.spots.spots.size(), 22u);
  EXPECT_EQ(config.cell.wire.segments.size(), 6u);
  EXPECT_EQ(config.cell.obstacles.size(), 5u);  // floor, two tables, the screw box and its support
  EXPECT_DOUBLE_EQ(config.cell.detection.d_min, 0.20);
  EXPECT_DOUBLE_EQ(config.cell.detection.gains.static_gain, 1.0);
  EXPECT_TRUE(config.cell.robot.tool_to_tcp.translation().isApprox(control::Vector3(0, 0, 0.1)));
  // Every spot looks outwards along its z axis and sits on a known link.
  for (const control::Spot& s : config.cell.spots.spots) {
    EXPECT_GE(s.frame, 1);
    EXPECT_LE(s.frame, 6);
    EXPECT_NEAR(s.frame_to_spot.linear().determinant(), 1.0, 1e-12);
  }
  // The simulated cell's sensors follow the nominal curve: no spot has a table of its own.
  for (const control::Spot& s : config.cell.spots.spots) EXPECT_TRUE(s.calibration.empty()) << s.id;
}

TEST(CellConfig, TheToolIsACapsuleFromTheToolFrameToTheTcpThatTheSpotsExpectToSee) {
  CellConfig config = load_cell_config(kConfig);
  control::CellModel& cell = config.cell;
  ASSERT_FALSE(cell.robot.capsules.empty());
  const control::Capsule& tool = cell.robot.capsules.back();
  EXPECT_EQ(tool.frame, control::kToolFrame);
  EXPECT_TRUE(tool.a.isZero());
  EXPECT_TRUE(tool.b.isApprox(control::Vector3(0, 0, 0.1)));
  EXPECT_DOUBLE_EQ(tool.radius, 0.02);

  // A spot 0.10 m beside the tool's axis, halfway along it, looking at it: it expects the robot itself
  // 0.08 m away (the tool's surface); without the tool's capsule its beam meets nothing there.
  control::Spot spot;
  spot.frame = control::kToolFrame;
  spot.frame_to_spot = control::Transform::Identity();
  spot.frame_to_spot.translation() = control::Vector3(0.10, 0.0, 0.05);
  spot.frame_to_spot.linear() = Eigen::AngleAxisd(-M_PI / 2.0, control::Vector3::UnitY()).toRotationMatrix();
  control::KinematicsData data;
  control::JointVector q;
  q << 0.0, 0.3, -0.2, 0.0, 0.8, 0.0;
  control::update_kinematics(cell.robot, q, control::JointVector::Zero(), data);
  const control::ExpectedBeam with_tool =
      control::expect_beam(cell.robot, cell.obstacles, data, spot, cell.detection.beam);
  EXPECT_EQ(with_tool.nearest_target, control::BeamTarget::kRobot);
  EXPECT_NEAR(with_tool.nearest_m, 0.08, 1e-3);
  cell.robot.capsules.pop_back();
  const control::ExpectedBeam without_tool =
      control::expect_beam(cell.robot, cell.obstacles, data, spot, cell.detection.beam);
  EXPECT_GT(without_tool.nearest_m, 0.2);
}

TEST_F(ConfigVariant, WithoutToolRadiusTheRobotIsItsUrdfCapsulesOnly) {
  const std::size_t with_tool = load_cell_config(kConfig).cell.robot.capsules.size();
  for (const char* without : {"  tool_radius: 0.0\n", "\n"}) {  // zero, and the key left out
    EXPECT_EQ(load_variant("  tool_radius: 0.02", without), "");
    const CellConfig config = load_cell_config((dir_ / "cellguard.yaml").string());
    EXPECT_EQ(config.cell.robot.capsules.size(), with_tool - 1) << without;
    for (const control::Capsule& c : config.cell.robot.capsules) EXPECT_NE(c.frame, control::kToolFrame);
    SetUp();  // a fresh copy of the shipped files
  }
}

TEST_F(ConfigVariant, TheWireSegmentToTheTcpIsAsThickAsTheFlangeOrTheToolWhicheverIsThicker) {
  const auto tcp_segment_radius = [](const CellConfig& config) {
    for (const control::WireSegment& segment : config.cell.wire.segments) {
      if (segment.to == control::kTcpFrame) return segment.radius;
    }
    return -1.0;
  };
  EXPECT_DOUBLE_EQ(tcp_segment_radius(load_cell_config(kConfig)), 0.04);  // the flange's capsule
  EXPECT_EQ(load_variant("  tool_radius: 0.02", "  tool_radius: 0.06"), "");
  EXPECT_DOUBLE_EQ(tcp_segment_radius(load_cell_config((dir_ / "cellguard.yaml").string())), 0.06);
}

TEST_F(ConfigVariant, ANegativeToolRadiusIsRefused) {
  const std::string message = load_variant("  tool_radius: 0.02", "  tool_radius: -0.03");
  EXPECT_NE(message.find("robot.tool_radius"), std::string::npos) << message;
}

TEST(CellConfig, ExampleSpotsSitOnTheSurfaceAndLookOutwards) {
  // A spot buried in a capsule would read the robot itself below d_min, which always counts: a spurious stop.
  const CellConfig config = load_cell_config(kConfig);
  const control::CellModel& cell = config.cell;
  control::KinematicsData data;
  for (const double q2 : {0.0, 0.5}) {
    control::JointVector q = control::JointVector::Zero();
    q[1] = q2;
    control::update_kinematics(cell.robot, q, control::JointVector::Zero(), data);
    for (const control::Spot& spot : cell.spots.spots) {
      const control::Vector3 origin = control::spot_origin(data, spot);
      const control::Vector3 direction = control::spot_direction(data, spot);
      for (const control::Capsule& c : cell.robot.capsules) {
        const control::Transform& frame = data.frame[c.frame];
        const double d = control::distance_to_segment(origin, frame * c.a, frame * c.b);
        EXPECT_GT(d, c.radius - 2e-3)
            << "spot " << spot.id << " is inside the capsule of " << cell.robot.frame_names[c.frame];
        // Looking outwards: a step along the axis leaves the capsule the spot sits on.
        if (d < c.radius + 0.01) {
          EXPECT_GT(control::distance_to_segment(origin + 0.02 * direction, frame * c.a, frame * c.b), d)
              << "spot " << spot.id << " looks into " << cell.robot.frame_names[c.frame];
        }
      }
    }
  }
}

TEST(CellConfig, ConvexHullsContainTheirInsideOnly) {
  const CellConfig config = load_cell_config(kConfig);
  const control::ConvexPolytope& table = config.cell.obstacles[1];
  EXPECT_EQ(table.name, "pick_table");
  EXPECT_EQ(table.planes.size(), 6u);  // a box: qhull merges coplanar triangles into its six faces
  EXPECT_TRUE(control::contains(table, {0.6, -0.4, 0.1}));
  EXPECT_FALSE(control::contains(table, {0.6, -0.4, 0.3}));
  EXPECT_FALSE(control::contains(table, {0.3, -0.4, 0.1}));
  EXPECT_TRUE(control::contains(table, {0.6, -0.4, 0.255}, 0.01));
}

// A calibration table carries the id of the spot it was made for (`spot:`); loaded for another spot it is
// refused, naming both, instead of converting that spot's voltages with someone else's curve.
TEST_F(ConfigVariant, ACalibrationTableLoadsOnlyForItsOwnSpot) {
  const fs::path spots = dir_ / "spots/irb140-22.yaml";
  const std::string original = read_file(spots.string());
  const auto with_table = [&](const std::string& entry) {
    std::string text = original;
    const auto at = text.find(entry);
    EXPECT_NE(at, std::string::npos) << entry;
    text.replace(at, entry.size(), entry.substr(0, entry.find("nominal")) + "../calibration/spot-07.yaml");
    std::ofstream(spots) << text;
    try {
      const CellConfig config = load_cell_config((dir_ / "cellguard.yaml").string());
      (void)load_calibration_tables(config.cell.spots);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(with_table("channel: 6, calibration: nominal"), "");             // id 7
  const std::string error = with_table("channel: 7, calibration: nominal");  // id 8
  EXPECT_NE(error.find("spot 8: calibration: "), std::string::npos) << error;
  EXPECT_NE(error.find("spot-07.yaml is the table of spot 7 (its 'spot:'), not of spot 8"), std::string::npos)
      << error;
}

TEST_F(ConfigVariant, UnknownKeyNamesFileLineAndKey) {
  const std::string message = load_variant("  static_gain: 1.0", "  static_gian: 1.0");
  EXPECT_NE(message.find("cellguard.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("danger_field.static_gian: unknown key"), std::string::npos) << message;
}

TEST_F(ConfigVariant, DetectionModeAndUncertaintyKeys) {
  const CellConfig defaults = load_cell_config(kConfig);
  EXPECT_EQ(defaults.cell.detection.mode, control::DetectionMode::kModel);
  EXPECT_EQ(defaults.cell.detection.k_sigma, 3.0);
  EXPECT_EQ(defaults.cell.detection.max_range, 0.80);
  EXPECT_EQ(defaults.cell.detection.beam.half_angle_rad, 0.03);
  // Paper mode has no covered spots: the shipped covered_hold is refused there, and paper mode loads without
  // it.
  const std::string paper = load_variant("  mode: model ", "  mode: paper ");
  EXPECT_NE(paper.find("detection.covered_hold: acts in mode: model only"), std::string::npos) << paper;
  EXPECT_EQ(load_variant("  covered_hold: true ", "  covered_hold: false "), "");
  load_variant("  covered_hold: false ", "  covered_hold: true ");
  const std::string bad = load_variant("  mode: paper ", "  mode: magic ");
  EXPECT_NE(bad.find("detection.mode: must be model or paper, not 'magic'"), std::string::npos) << bad;
  load_variant("  mode: magic ", "  mode: model ");
  const std::string range = load_variant("  max_range: 0.80 ", "  max_range: 0.15 ");
  EXPECT_NE(range.find("max_range must be larger than d_min"), std::string::npos) << range;
  load_variant("  max_range: 0.15 ", "  max_range: 0.80 ");
  EXPECT_EQ(defaults.cell.detection.reading_lag, 0.060);
  const std::string lag = load_variant("  reading_lag: 0.060 ", "  reading_lag: 0.5 ");
  EXPECT_NE(lag.find("detection.reading_lag"), std::string::npos) << lag;
  EXPECT_NE(lag.find("out of range"), std::string::npos) << lag;
  load_variant("  reading_lag: 0.5 ", "  reading_lag: 0.060 ");
  // Fold-back suspicion: 0.6 m in the shipped configuration (the built-in default is 0, off), 0 or from
  // d_min to the maximum range.
  EXPECT_EQ(control::DetectionParams{}.fold_back_range, 0.0);
  EXPECT_EQ(defaults.cell.detection.fold_back_range, 0.60);
  const std::string small = load_variant("  fold_back_range: 0.60 ", "  fold_back_range: 0.10 ");
  EXPECT_NE(small.find("detection.fold_back_range: must be 0 (off) or at least d_min"), std::string::npos)
      << small;
  const std::string fold = load_variant("  fold_back_range: 0.10 ", "  fold_back_range: 0.9 ");
  EXPECT_NE(fold.find("detection.fold_back_range"), std::string::npos) << fold;
  EXPECT_EQ(load_variant("  fold_back_range: 0.9 ", "  fold_back_range: 0.6 "), "");
  // Covered spots: on in the shipped configuration, off built in; only with fold-back suspicion.
  EXPECT_FALSE(control::DetectionParams{}.covered_hold);
  EXPECT_TRUE(defaults.cell.detection.covered_hold);
  const std::string without = load_variant("  fold_back_range: 0.6 ", "  fold_back_range: 0 ");
  EXPECT_NE(without.find("detection.covered_hold: needs fold_back_range"), std::string::npos) << without;
  const std::string word = load_variant("  covered_hold: true ", "  covered_hold: maybe ");
  EXPECT_NE(word.find("detection.covered_hold"), std::string::npos) << word;
  EXPECT_EQ(load_variant("  covered_hold: maybe ", "  covered_hold: false "), "");
}

TEST_F(ConfigVariant, OutOfRangeValueNamesTheKeyAndLine) {
  const std::string text = read_file(kConfig);
  const std::string needle = "  d_min: 0.20";
  const auto line = 1 + std::count(text.begin(), text.begin() + text.find(needle), '\n');
  const std::string message = load_variant(needle, "  d_min: -3");
  EXPECT_NE(message.find("cellguard.yaml:" + std::to_string(line) + ": detection.d_min"), std::string::npos)
      << message;
  EXPECT_NE(message.find("out of range"), std::string::npos) << message;
}

TEST_F(ConfigVariant, WrongTypeIsRefused) {
  const std::string message = load_variant("  kinetic_gain: 1.0", "  kinetic_gain: fast");
  EXPECT_NE(message.find("danger_field.kinetic_gain: 'fast' is not a finite number"), std::string::npos)
      << message;
}

TEST_F(ConfigVariant, MissingFilesAreNamed) {
  const std::string message = load_variant("urdf: robots/irb140.urdf", "urdf: robots/irb4600.urdf");
  EXPECT_NE(message.find("robot.urdf: file '"), std::string::npos) << message;
  EXPECT_NE(message.find("irb4600.urdf' not found"), std::string::npos) << message;
}

TEST_F(ConfigVariant, UnknownFrameInTheWireModel) {
  const std::string message = load_variant("link_5, link_6, tcp]", "link_5, link_7, tcp]");
  EXPECT_NE(message.find("danger_field.wire_frames[6]: unknown frame 'link_7'"), std::string::npos)
      << message;
}

TEST_F(ConfigVariant, SpotTableErrorsNameTheSpotFile) {
  std::string message = load_variant("{id: 3, link: link_2", "{id: 2, link: link_2", "spots/irb140-22.yaml");
  EXPECT_NE(message.find("irb140-22.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("spots[2].id: duplicate spot id 2"), std::string::npos) << message;
}

TEST_F(ConfigVariant, SpotDirectionMustNotBeZero) {
  const std::string message =
      load_variant("xyz: [0.02, 0.13, 0.12], direction: [0, 1, 0]",
                   "xyz: [0.02, 0.13, 0.12], direction: [0, 0, 0]", "spots/irb140-22.yaml");
  EXPECT_NE(message.find("spots[0].direction: must not be zero"), std::string::npos) << message;
}

TEST_F(ConfigVariant, FlatObstacleIsRefused) {
  const std::string message =
      load_variant("[0.30, 0.25, 0.30], [0.70, 0.25, 0.30], [0.70, 0.65, 0.30], [0.30, 0.65, 0.30]",
                   "[0.30, 0.25, 0.0], [0.70, 0.25, 0.0], [0.70, 0.65, 0.0], [0.30, 0.65, 0.0]");
  EXPECT_NE(message.find("obstacles[2]"), std::string::npos) << message;
  EXPECT_NE(message.find("do not span a volume"), std::string::npos) << message;
}

TEST_F(ConfigVariant, InvalidYamlNamesTheLine) {
  const std::string message = load_variant("detection:\n", "detection: [\n");
  EXPECT_NE(message.find("not valid YAML"), std::string::npos) << message;
}

TEST(CellConfig, MissingMainFile) {
  try {
    load_cell_config("/nonexistent/cellguard.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/cellguard.yaml: file not found");
  }
}

}  // namespace
}  // namespace cellguard::config
