// The view's scene builder: the known obstacles' hull edges, the counted points, beams without a reading,
// and unknown quantities as null (docs/view.md, "Channels").
#include "daemon/view/view_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "control/kinematics.hpp"
#include "control/spot_geometry.hpp"
#include "daemon/config/cell_config.hpp"
#include "daemon/config/convex_hull.hpp"

namespace cellguard::view {
namespace {

using nlohmann::json;

control::CellModel shipped_cell() {
  return config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml").cell;
}

ViewFrame frame_of(const control::CellModel& cell) {
  ViewFrame f;
  f.time_s = 12.5;
  f.q = {0.1, -0.2, 0.3, 0.0, 0.5, -0.4};
  f.level = "medium";
  for (const control::Spot& spot : cell.spots.spots) {
    f.spots.push_back({spot.id, "link", 1.0, std::nan(""), "none", INFINITY, "nothing in range"});
  }
  return f;
}

const json& entity(const json& scene, const std::string& id) {
  for (const json& e : scene["entities"]) {
    if (e["id"] == id) return e;
  }
  throw std::runtime_error("no entity " + id);
}

control::Vector3 point(const json& p) {
  return control::Vector3(p["x"].get<double>(), p["y"].get<double>(), p["z"].get<double>());
}

TEST(ViewScene, ABoxObstacleIsDrawnAsItsTwelveEdges) {
  control::CellModel cell = shipped_cell();
  std::vector<control::Vector3> corners;
  for (double x : {0.5, 0.9}) {
    for (double y : {-0.2, 0.1}) {
      for (double z : {0.0, 0.3}) corners.emplace_back(x, y, z);
    }
  }
  cell.obstacles = {config::convex_hull("box", corners, "test")};
  const json scene = json::parse(SceneBuilder(cell).scene_json(frame_of(cell)));
  const json& lines = entity(scene, "obstacle/0")["lines"][0];
  EXPECT_EQ(lines["type"], 2);  // a line list
  ASSERT_EQ(lines["points"].size(), 24u);
  std::set<std::pair<int, int>> edges;
  for (std::size_t i = 0; i < 24; i += 2) {
    const control::Vector3 a = point(lines["points"][i]), b = point(lines["points"][i + 1]);
    int ia = -1, ib = -1;
    for (int k = 0; k < 8; ++k) {
      if ((corners[static_cast<std::size_t>(k)] - a).norm() < 1e-6) ia = k;
      if ((corners[static_cast<std::size_t>(k)] - b).norm() < 1e-6) ib = k;
    }
    ASSERT_GE(ia, 0);
    ASSERT_GE(ib, 0);
    // An edge of the box joins corners that differ in one coordinate only.
    EXPECT_EQ(__builtin_popcount(static_cast<unsigned>(ia ^ ib)), 1) << ia << " - " << ib;
    edges.insert({std::min(ia, ib), std::max(ia, ib)});
  }
  EXPECT_EQ(edges.size(), 12u);
}

TEST(ViewScene, CountedPointsSitAtTheReadingAndBeamsWithoutOneRunTheFullRange) {
  const control::CellModel cell = shipped_cell();
  ViewFrame f = frame_of(cell);
  f.spots[3].distance_m = 0.42;
  f.spots[3].fate = "person";
  f.spots[5].distance_m = 0.61;
  f.spots[5].fate = "cell";
  const json scene = json::parse(SceneBuilder(cell).scene_json(f));
  control::KinematicsData data;
  control::JointVector q;
  for (int i = 0; i < 6; ++i) q[i] = f.q[static_cast<std::size_t>(i)];
  control::update_kinematics(cell.robot, q, control::JointVector::Zero(), data);

  const json& points = entity(scene, "points")["spheres"];
  ASSERT_EQ(points.size(), 1u);  // the person only
  EXPECT_LT(
      (point(points[0]["pose"]["position"]) - control::reconstruct_point(data, cell.spots.spots[3], 0.42))
          .norm(),
      2e-6);
  const json& none = entity(scene, "spot/" + std::to_string(cell.spots.spots[0].id))["lines"][0]["points"];
  EXPECT_NEAR((point(none[1]) - point(none[0])).norm(), cell.detection.max_range, 2e-6);
  const json& seen = entity(scene, "spot/" + std::to_string(cell.spots.spots[5].id));
  EXPECT_NEAR((point(seen["lines"][0]["points"][1]) - point(seen["lines"][0]["points"][0])).norm(), 0.61,
              2e-6);
  EXPECT_EQ(seen["lines"][0]["color"]["b"], 1.0);  // cell: #1f77ff
  EXPECT_EQ(entity(scene, "capsule/0")["cylinders"][0]["color"]["r"], std::round(0xe6 / 255.0 * 1e4) / 1e4);
}

TEST(ViewScene, UnknownQuantitiesAreNull) {
  const control::CellModel cell = shipped_cell();
  ViewFrame f = frame_of(cell);
  f.cdf_n = std::nan("");
  const SceneBuilder builder(cell);
  const json spots = json::parse(builder.spots_json(f));
  EXPECT_TRUE(spots["spots"][0]["distance_m"].is_null());
  EXPECT_TRUE(spots["spots"][0]["expected_m"].is_null());
  EXPECT_EQ(spots["spots"][0]["volts"], 1.0);
  const json state = json::parse(builder.state_json(f));
  EXPECT_TRUE(state["cdf_n"].is_null());
  EXPECT_TRUE(state["replay"].is_null());
  EXPECT_EQ(state["level_colour"], "#e6c000");
  EXPECT_EQ(state["time_s"], 12.5);
}

TEST(ViewScene, SchemasAreJsonSchemasOfObjects) {
  for (const std::string& text : std::vector<std::string>{scene_schema(), state_schema(), spots_schema()}) {
    const json schema = json::parse(text);
    EXPECT_EQ(schema["type"], "object");
    EXPECT_FALSE(schema["required"].empty());
  }
}

}  // namespace
}  // namespace cellguard::view
