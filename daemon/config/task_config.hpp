#pragma once

#include <string>

#include "control/task_trajectory.hpp"
#include "daemon/config/yaml_reader.hpp"

// The robot task of a scenario file (config/scenarios/*.yaml, section `task:`; format in docs/simcell.md):
// a fixed tool pose, a linear path back and forth or a cycle through waypoints. Errors are
// ConfigError("file:line: task.key: why"); a spec that loads is accepted by control::TaskTrajectory.
namespace cellguard::config {

// The `task:` map of a scenario.
control::TaskSpec read_task_spec(const YamlNode& task);

// Loads `scenario_path` and reads its `task:` section (required).
control::TaskSpec load_task_spec(const std::string& scenario_path);

// Speed and acceleration bounds {linear_speed, linear_accel, angular_speed, angular_accel}, each optional
// (falling back to `defaults`) and > 0.
control::MotionLimits read_motion_limits(const YamlNode& node, const control::MotionLimits& defaults);

// Fixed-axis roll, pitch, yaw (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)) as a unit quaternion.
control::Quaternion rpy_quaternion(double roll, double pitch, double yaw);

const char* to_string(control::TaskKind kind);

// The spec as a `task:` map in the same format (orientations as quaternions [w, x, y, z], full precision):
// read_task_spec of it gives the spec back.
std::string task_spec_yaml(const control::TaskSpec& spec);

}  // namespace cellguard::config
