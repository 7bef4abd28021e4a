#pragma once
// Test helpers: the configured cell (IRB 140, 20 spots, tables) and a person standing still.

#include <string>

#include "control/kinematics.hpp"
#include "daemon/config/cell_config.hpp"
#include "drivers/simcell/scenario.hpp"

namespace cellguard::simcell::testing {

inline const config::CellConfig& cell_config() {
  static const config::CellConfig config =
      config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
  return config;
}

inline control::KinematicsData kinematics_at(const control::JointVector& q) {
  control::KinematicsData data;
  control::update_kinematics(cell_config().cell.robot, q, control::JointVector::Zero(), data);
  return data;
}

inline PersonSpec standing_person(const std::string& name, Eigen::Vector2d xy,
                                  Facing facing = Facing::kRobot) {
  PersonSpec person;
  person.name = name;
  person.facing = facing;
  person.path.waypoints = {{xy, 0.0, 0.0}};
  return person;
}

inline std::string scenario_path(const std::string& name) {
  return std::string(CELLGUARD_SOURCE_DIR) + "/config/scenarios/" + name;
}

}  // namespace cellguard::simcell::testing
