#pragma once
// A scenario of the simulated cell: the people (walks, carried boards, reaches into the workspace), extra
// objects and injected sensor faults. Read from YAML by scenario_yaml.hpp (format in docs/simcell.md); the
// robot's task lives in the same files under `task:` and is read elsewhere.

#include <optional>
#include <string>
#include <vector>

#include "drivers/simcell/person_model.hpp"
#include "drivers/simcell/shapes.hpp"
#include "drivers/simcell/spot_sensor.hpp"
#include "drivers/simcell/waypoint_path.hpp"

namespace cellguard::simcell {

inline constexpr std::size_t kMaxPeople = 8;
inline constexpr std::size_t kMaxObjects = 16;
inline constexpr std::size_t kMaxFaults = 64;

// Which way a person faces.
enum class Facing {
  kPath,   // along the leg being walked (or last walked)
  kRobot,  // towards the robot's base (the origin)
  kFixed,  // a constant yaw
};

// A thin box held in front of the body (the card board of the paper's first two experiments).
struct BoardSpec {
  Vector3 size{0.01, 0.60, 0.80};   // m: thickness (forward), width (sideways), height
  Vector3 centre{0.40, 0.0, 1.10};  // m in the person frame: forward, left, up from the floor
};

// An arm reaching for a point: it moves out over ramp_s from start_s, holds, and moves back from end_s.
struct ReachSpec {
  Arm arm = Arm::kRight;
  double start_s = 0.0;
  double end_s = 0.0;
  double ramp_s = 0.5;
  Vector3 target = Vector3::Zero();  // base frame
};

struct PersonSpec {
  std::string name;
  PersonDimensions dims;
  PathSpec path;
  Facing facing = Facing::kPath;
  double yaw_rad = 0.0;  // kFixed
  std::optional<BoardSpec> board;
  std::vector<ReachSpec> reaches;
};

struct ObjectSpec {
  std::string name;
  HullShape hull;  // boxes are stored as hulls too: one ray test for every fixed object
};

struct FaultSpec {
  int spot_id = 0;  // Spot::id, as printed on the robot
  FaultWindow window;
  std::string where;  // "file:line" of the entry, for errors found when the spot table is known
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;  // file it came from
  double duration_s = 0.0;
  std::vector<PersonSpec> people;
  std::vector<ObjectSpec> objects;
  std::vector<FaultSpec> faults;
};

// Adds the cell's known obstacles (tables, floor: CellModel::obstacles) as objects, so that spots see them.
// Throws std::invalid_argument when they do not fit (kMaxObjects, kMaxHullPlanes).
void add_fixtures(Scenario& scenario, const std::vector<control::ConvexPolytope>& obstacles);

}  // namespace cellguard::simcell
