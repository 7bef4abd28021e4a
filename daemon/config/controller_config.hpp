#pragma once

#include <string>

#include "control/safety_controller.hpp"
#include "daemon/config/yaml_reader.hpp"

// The safety controller's parameters (optional section `controller:` of config/cellguard.yaml; defaults:
// control::ControllerParams, the paper's Sec. VI values) and the whole controller configuration of a run:
// cell model + parameters + the scenario's task. Errors are ConfigError("file:line: controller.key: why").
namespace cellguard::config {

// The `controller:` map. Keys left out keep their ControllerParams defaults. The task-release thresholds
// (delta_th, epsilon, delta_th_f, epsilon_f) are either inline or all four in the file named by
// `thresholds:` (relative to the file of the map, e.g. config/thresholds/derived.yaml), never both.
control::ControllerParams read_controller_params(const YamlNode& controller);

// `safety.presence_limit:` (docs/safety-case.md). Present means on unless `enabled: false`.
control::PresenceLimitParams read_presence_limit(const YamlNode& presence_limit);

// The `controller:` and `safety:` sections of a cell configuration file; all defaults when it has none.
control::ControllerParams load_controller_params(const std::string& cell_config_path);

// Cell model and controller parameters from the cell configuration file, task from the scenario file.
control::ControllerConfig load_controller_config(const std::string& cell_config_path,
                                                 const std::string& scenario_path);

// Task rows by name: x y z (tool position), rx ry rz (tool orientation), as in the Jacobian's rows.
const char* task_row_name(int row);

}  // namespace cellguard::config
