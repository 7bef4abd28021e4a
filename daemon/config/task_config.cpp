#include "daemon/config/task_config.hpp"

#include <cmath>
#include <stdexcept>

namespace cellguard::config {
namespace {

using control::Quaternion;
using control::TaskKind;
using control::Vector3;

double read_positive(const YamlNode& node) {
  const double value = node.as_double();
  if (!(value > 0.0)) node.fail("must be > 0, got " + node.as_string());
  return value;
}

Vector3 read_vector3(const YamlNode& node) {
  const auto v = node.as_doubles(3);
  return {v[0], v[1], v[2]};
}

TaskKind read_kind(const YamlNode& node) {
  const std::string name = node.as_string();
  if (name == "fixed-pose") return TaskKind::kFixedPose;
  if (name == "linear-path") return TaskKind::kLinearPath;
  if (name == "waypoints") return TaskKind::kWaypoints;
  node.fail("unknown kind '" + name + "' (expected one of: fixed-pose, linear-path, waypoints)");
}

Quaternion read_orientation(const YamlNode& waypoint) {
  if (waypoint.has("rpy") == waypoint.has("quaternion")) {
    waypoint.fail("give exactly one of 'rpy' and 'quaternion'");
  }
  if (waypoint.has("rpy")) {
    const Vector3 rpy = read_vector3(waypoint["rpy"]);
    return rpy_quaternion(rpy.x(), rpy.y(), rpy.z());
  }
  const YamlNode node = waypoint["quaternion"];
  const auto q = node.as_doubles(4);  // w, x, y, z
  const Quaternion orientation(q[0], q[1], q[2], q[3]);
  const double norm = orientation.norm();
  // Rounded decimals are normalised; anything further from unit length is a typing error.
  if (std::abs(norm - 1.0) > 1e-3) {
    node.fail("must be a unit quaternion [w, x, y, z], has norm " + std::to_string(norm));
  }
  return orientation.normalized();
}

control::Waypoint read_waypoint(const YamlNode& node) {
  node.expect_keys({"position", "rpy", "quaternion", "dwell"});
  control::Waypoint waypoint;
  waypoint.pose.position = read_vector3(node["position"]);
  if (waypoint.pose.position.norm() > 5.0) node["position"].fail("is more than 5 m from the robot's base");
  waypoint.pose.orientation = read_orientation(node);
  if (node.has("dwell")) waypoint.dwell_s = node["dwell"].as_double_in(0.0, 3600.0);
  return waypoint;
}

}  // namespace

const char* to_string(TaskKind kind) {
  switch (kind) {
    case TaskKind::kFixedPose:
      return "fixed-pose";
    case TaskKind::kLinearPath:
      return "linear-path";
    case TaskKind::kWaypoints:
      return "waypoints";
  }
  return "unknown";
}

Quaternion rpy_quaternion(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3::UnitX()))
      .normalized();
}

control::MotionLimits read_motion_limits(const YamlNode& node, const control::MotionLimits& defaults) {
  node.expect_keys({"linear_speed", "linear_accel", "angular_speed", "angular_accel"});
  control::MotionLimits limits = defaults;
  if (node.has("linear_speed")) limits.linear_speed = read_positive(node["linear_speed"]);
  if (node.has("linear_accel")) limits.linear_accel = read_positive(node["linear_accel"]);
  if (node.has("angular_speed")) limits.angular_speed = read_positive(node["angular_speed"]);
  if (node.has("angular_accel")) limits.angular_accel = read_positive(node["angular_accel"]);
  return limits;
}

control::TaskSpec read_task_spec(const YamlNode& task) {
  task.expect_keys({"kind", "cyclic", "limits", "waypoints"});
  control::TaskSpec spec;
  spec.kind = read_kind(task["kind"]);
  spec.cyclic = task.get_bool("cyclic", true);
  if (task.has("limits")) spec.limits = read_motion_limits(task["limits"], spec.limits);

  const YamlNode list = task["waypoints"];
  const std::size_t count = list.size();
  const std::size_t expected = spec.kind == TaskKind::kFixedPose    ? 1
                               : spec.kind == TaskKind::kLinearPath ? 2
                                                                    : 0;
  if (expected != 0 && count != expected) {
    list.fail(std::string("a ") + to_string(spec.kind) + " task has exactly " + std::to_string(expected) +
              (expected == 1 ? " waypoint" : " waypoints") + ", got " + std::to_string(count));
  }
  if (count < 1 || count > static_cast<std::size_t>(control::kMaxWaypoints)) {
    list.fail("must have 1 to " + std::to_string(control::kMaxWaypoints) + " waypoints, got " +
              std::to_string(count));
  }
  spec.count = static_cast<int>(count);
  for (std::size_t i = 0; i < count; ++i) spec.waypoints[i] = read_waypoint(list.at(i));

  // Whatever the trajectory still refuses is reported at the section (the checks above cover its rules).
  try {
    const control::TaskTrajectory check(spec);
  } catch (const std::invalid_argument& e) {
    task.fail(e.what());
  }
  return spec;
}

std::string task_spec_yaml(const control::TaskSpec& spec) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "kind" << YAML::Value << to_string(spec.kind);
  out << YAML::Key << "cyclic" << YAML::Value << spec.cyclic;
  out << YAML::Key << "limits" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "linear_speed" << YAML::Value << spec.limits.linear_speed;
  out << YAML::Key << "linear_accel" << YAML::Value << spec.limits.linear_accel;
  out << YAML::Key << "angular_speed" << YAML::Value << spec.limits.angular_speed;
  out << YAML::Key << "angular_accel" << YAML::Value << spec.limits.angular_accel << YAML::EndMap;
  out << YAML::Key << "waypoints" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < spec.count; ++i) {
    const control::Waypoint& w = spec.waypoints[static_cast<std::size_t>(i)];
    const Vector3& p = w.pose.position;
    const Quaternion& q = w.pose.orientation;
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.x() << p.y() << p.z()
        << YAML::EndSeq;
    out << YAML::Key << "quaternion" << YAML::Value << YAML::Flow << YAML::BeginSeq << q.w() << q.x() << q.y()
        << q.z() << YAML::EndSeq;
    out << YAML::Key << "dwell" << YAML::Value << w.dwell_s << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return out.c_str();
}

control::TaskSpec load_task_spec(const std::string& scenario_path) {
  const YamlNode root = YamlNode::load_file(scenario_path);
  if (!root.is_map()) root.fail("a scenario must be a map");
  return read_task_spec(root["task"]);
}

}  // namespace cellguard::config
