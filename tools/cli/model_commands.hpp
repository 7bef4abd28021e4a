#pragma once

#include <CLI/CLI.hpp>

// `cellguard kinematics` and `cellguard field`: evaluate the robot model and the danger field at given
// joint positions and speeds.
namespace cellguard::tools {

void add_kinematics_command(CLI::App& app);
void add_field_command(CLI::App& app);

}  // namespace cellguard::tools
