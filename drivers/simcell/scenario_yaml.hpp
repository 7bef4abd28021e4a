#pragma once
// Scenario files (config/scenarios/*.yaml, format in docs/simcell.md). Unknown keys are errors, except the
// top-level `task:` section, which belongs to the robot's task and is left to its own reader. yaml-cpp
// stays inside scenario_yaml.cpp.

#include <stdexcept>
#include <string>
#include <string_view>

#include "drivers/simcell/scenario.hpp"

namespace cellguard::simcell {

inline constexpr std::string_view kScenarioFormat = "cellguard-scenario/1";

// A refused scenario. what() reads "<file>:<line>: <key>: <why>", e.g.
// "pick-and-place.yaml:14: people[1].path[2].speed: must be > 0 and <= 3, got -1".
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses scenario text; source_name names it in messages. Throws ScenarioError.
Scenario parse_scenario(std::string_view yaml_text, const std::string& source_name);

// Reads and parses a file. Throws ScenarioError (also when it cannot be read).
Scenario load_scenario(const std::string& path);

}  // namespace cellguard::simcell
