#include "drivers/simcell/scenario_yaml.hpp"

#include <gtest/gtest.h>

#include <string>

namespace cellguard::simcell {
namespace {

constexpr const char* kHeader = "format: cellguard-scenario/1\nname: t\nduration: 10\n";

Scenario parse(const std::string& body) { return parse_scenario(std::string(kHeader) + body, "s.yaml"); }

// The message of the ScenarioError that parsing text throws ("" when it parses).
std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "s.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
std::string error_of_body(const std::string& body) { return error_of(std::string(kHeader) + body); }

TEST(ScenarioYaml, ParsesAPerson) {
  const Scenario s = parse(R"(people:
  - name: a
    height: 1.6
    start: 1.5
    speed: 0.9
    facing: robot
    board: {size: [0.02, 0.5, 0.7], centre: [0.3, 0.0, 1.0]}
    path:
      - {xy: [2, 0]}
      - {xy: [1, 0], speed: 0.5, pause: 2}
    reach:
      - {arm: left, start: 3, end: 4, target: [0.5, 0.1, 0.6]}
)");
  ASSERT_EQ(s.people.size(), 1u);
  const PersonSpec& p = s.people[0];
  EXPECT_EQ(p.name, "a");
  EXPECT_DOUBLE_EQ(p.dims.stature_m, 1.6);
  EXPECT_DOUBLE_EQ(p.path.start_s, 1.5);
  EXPECT_DOUBLE_EQ(p.path.speed_mps, 0.9);
  EXPECT_EQ(p.facing, Facing::kRobot);
  ASSERT_TRUE(p.board.has_value());
  EXPECT_DOUBLE_EQ(p.board->size.y(), 0.5);
  ASSERT_EQ(p.path.waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(p.path.waypoints[1].speed_mps, 0.5);
  EXPECT_DOUBLE_EQ(p.path.waypoints[1].pause_s, 2.0);
  ASSERT_EQ(p.reaches.size(), 1u);
  EXPECT_EQ(p.reaches[0].arm, Arm::kLeft);
  EXPECT_DOUBLE_EQ(p.reaches[0].target.z(), 0.6);
  EXPECT_DOUBLE_EQ(s.duration_s, 10.0);
}

TEST(ScenarioYaml, ParsesObjectsAndFaults) {
  const Scenario s = parse(R"(objects:
  - {name: b, box: {centre: [1, 0, 0.5], size: [0.2, 0.4, 1.0], rpy: [0, 0, 0.3]}}
  - {name: h, hull: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]}
faults:
  - {spot: 7, kind: stuck, start: 1, end: 2, volts: 1.2}
  - {spot: 3, kind: noise_burst, start: 1, end: 2, sigma: 0.1}
  - {spot: 4, kind: open_wire, start: 5, end: 6}
)");
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].hull.plane_count, 6u);
  EXPECT_EQ(s.objects[1].hull.plane_count, 4u);
  ASSERT_EQ(s.faults.size(), 3u);
  EXPECT_EQ(s.faults[0].spot_id, 7);
  EXPECT_EQ(s.faults[0].window.kind, FaultKind::kStuck);
  EXPECT_DOUBLE_EQ(s.faults[0].window.stuck_v, 1.2);
  EXPECT_EQ(s.faults[1].window.kind, FaultKind::kNoiseBurst);
  EXPECT_DOUBLE_EQ(s.faults[1].window.sigma_v, 0.1);
  EXPECT_EQ(s.faults[2].window.kind, FaultKind::kOpenWire);
  EXPECT_EQ(s.faults[2].where, "s.yaml:10");
}

TEST(ScenarioYaml, IgnoresTheTaskSection) {
  const Scenario s = parse("task:\n  kind: anything\n  whatever: [1, 2, {x: y}]\n");
  EXPECT_TRUE(s.people.empty());
}

TEST(ScenarioYaml, UnknownKeysNameFileLineAndKey) {
  EXPECT_EQ(error_of_body("peeple: []\n"), "s.yaml:4: peeple: unknown key");
  EXPECT_EQ(error_of_body("people:\n  - name: a\n    hieght: 1.7\n    path: [{xy: [0, 0]}]\n"),
            "s.yaml:6: people[0].hieght: unknown key");
  EXPECT_EQ(error_of_body("people:\n  - name: a\n    path:\n      - {xy: [0, 0], wait: 1}\n"),
            "s.yaml:7: people[0].path[0].wait: unknown key");
  EXPECT_EQ(error_of_body("faults:\n  - {spot: 1, kind: stuck, start: 0, end: 1, colour: red}\n"),
            "s.yaml:5: faults[0].colour: unknown key");
}

TEST(ScenarioYaml, BadValuesNameFileLineAndKey) {
  EXPECT_EQ(error_of_body(
                "people:\n  - name: a\n    path:\n      - {xy: [0, 0]}\n      - {xy: [1, 0], speed: -1}\n"),
            "s.yaml:8: people[0].path[1].speed: must be > 0 and <= 3, got -1");
  EXPECT_EQ(error_of_body("people:\n  - name: a\n    height: 2.5\n    path: [{xy: [0, 0]}]\n"),
            "s.yaml:6: people[0].height: must be in [1.5, 1.95], got 2.5");
  EXPECT_EQ(error_of_body("people:\n  - name: a\n    path: [{xy: [0, zero]}]\n"),
            "s.yaml:6: people[0].path[0].xy[1]: 'zero' is not a number");
  EXPECT_EQ(error_of_body("faults:\n  - {spot: 1, kind: melted, start: 0, end: 1}\n"),
            "s.yaml:5: faults[0].kind: must be 'open_wire', 'stuck' or 'noise_burst'");
  EXPECT_EQ(error_of_body("faults:\n  - {spot: 1, kind: open_wire, start: 2, end: 1}\n"),
            "s.yaml:5: faults[0].end: must be after start");
  EXPECT_EQ(error_of_body("faults:\n  - {spot: 1, kind: open_wire, start: 0, end: 1, volts: 1}\n"),
            "s.yaml:5: faults[0].volts: only for kind 'stuck'");
  EXPECT_EQ(error_of_body("people:\n  - name: a\n    path: []\n"),
            "s.yaml:6: people[0].path: needs at least one waypoint");
  EXPECT_EQ(error_of_body(
                "people:\n  - name: a\n    path: [{xy: [0, 0]}]\n  - name: a\n    path: [{xy: [1, 0]}]\n"),
            "s.yaml:7: people[1].name: 'a' is used twice");
  EXPECT_EQ(error_of_body("people:\n  - name: a\n    facing: sideways\n    path: [{xy: [0, 0]}]\n"),
            "s.yaml:6: people[0].facing: must be 'path', 'robot' or a yaw in rad");
}

TEST(ScenarioYaml, MissingAndMisshapenEntries) {
  EXPECT_EQ(error_of("format: cellguard-scenario/1\nduration: 1\n"), "s.yaml:1: name: missing");
  EXPECT_EQ(error_of("format: cellguard-scenario/2\nname: x\nduration: 1\n"),
            "s.yaml:1: format: must be 'cellguard-scenario/1'");
  EXPECT_EQ(error_of_body("people:\n  - name: a\n"), "s.yaml:5: people[0].path: missing");
  EXPECT_EQ(error_of_body("objects:\n  - {name: o, box: {centre: [0, 0, 0], size: [1, 1, 1]}, hull: []}\n"),
            "s.yaml:5: objects[0]: needs exactly one of 'box' and 'hull'");
  EXPECT_EQ(error_of_body("objects:\n  - {name: o, hull: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]}\n"),
            "s.yaml:5: objects[0].hull: convex hull vertices are coplanar: no volume");
  EXPECT_EQ(error_of_body("people: 3\n"), "s.yaml:4: people: must be a list");
  EXPECT_EQ(error_of("name: x\nname: y\n"), "s.yaml:2: name: given twice");
}

TEST(ScenarioYaml, SyntaxErrorsAndMissingFiles) {
  const std::string syntax = error_of("format: [unclosed\n");
  EXPECT_EQ(syntax.rfind("s.yaml:", 0), 0u) << syntax;
  EXPECT_NE(syntax.find("(syntax)"), std::string::npos) << syntax;
  EXPECT_THROW(load_scenario("/nonexistent/scenario.yaml"), ScenarioError);
}

}  // namespace
}  // namespace cellguard::simcell
