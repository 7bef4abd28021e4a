#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "control/types.hpp"

// A serial 6-revolute-joint arm, loaded once from URDF into fixed-size storage (the "model" of the
// model/data split: immutable after loading; per-cycle results live in KinematicsData).
namespace cellguard::control {

// Frame indices. Frames 1..6 are the child links of joints 1..6; the tool frame is the URDF's tool link
// (fixed to link 6, e.g. tool0) and the TCP is the configured tool centre point relative to it.
inline constexpr int kBaseFrame = 0;
inline constexpr int kToolFrame = 7;
inline constexpr int kTcpFrame = 8;
inline constexpr int kNumFrames = 9;

struct JointModel {
  std::string name;
  Transform origin = Transform::Identity();  // parent frame -> joint frame at q = 0
  Vector3 axis = Vector3::UnitZ();           // unit, in the joint frame
  double lower = 0.0;                        // rad
  double upper = 0.0;                        // rad
  double max_velocity = 0.0;                 // rad/s
};

// Collision geometry: a capsule (segment a-b swept by a sphere) fixed to one frame. URDF cylinders become
// capsules of the same length and radius, spheres zero-length capsules.
struct Capsule {
  int frame = kBaseFrame;
  Vector3 a = Vector3::Zero();  // in the frame
  Vector3 b = Vector3::Zero();
  double radius = 0.0;
};

struct RobotModel {
  std::string name;
  std::array<std::string, kNumFrames> frame_names;
  std::array<JointModel, kNumJoints> joints;
  Transform flange_to_tool = Transform::Identity();  // link 6 -> tool frame
  Transform tool_to_tcp = Transform::Identity();     // tool frame -> TCP
  std::vector<Capsule> capsules;

  // -1 when no frame has that name.
  int frame_index(std::string_view frame_name) const;
  // Number of joints (from the base) that move a frame: 0 for the base, 6 for the tool and the TCP.
  static constexpr int joints_moving(int frame) { return frame <= kNumJoints ? frame : kNumJoints; }
};

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct UrdfOptions {
  std::string tool_frame;  // link after joint 6 to use as the tool frame; empty: the chain's last link
  std::string tcp_name = "tcp";
  Transform tool_to_tcp = Transform::Identity();
};

// Parses a URDF file. Refuses (ModelError with a clear message) anything that is not a serial chain of
// exactly six revolute joints with position and velocity limits, possibly with fixed joints in between.
RobotModel load_urdf_model(const std::string& path, const UrdfOptions& options = {});
RobotModel parse_urdf_model(const std::string& xml, const UrdfOptions& options = {},
                            const std::string& source_name = "<string>");

}  // namespace cellguard::control
