#pragma once

#include <string>

#include "control/robot_model.hpp"

namespace cellguard::control::testing {

inline std::string source_path(const std::string& relative) {
  return std::string(CELLGUARD_SOURCE_DIR) + "/" + relative;
}

inline const RobotModel& irb140() {
  static const RobotModel model = [] {
    UrdfOptions options;
    options.tool_frame = "tool0";
    options.tool_to_tcp.translation() = Vector3(0, 0, 0.1);
    return load_urdf_model(source_path("config/robots/irb140.urdf"), options);
  }();
  return model;
}

}  // namespace cellguard::control::testing
