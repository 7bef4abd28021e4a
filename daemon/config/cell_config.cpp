#include "daemon/config/cell_config.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "control/beam_model.hpp"
#include "daemon/config/convex_hull.hpp"
#include "daemon/config/yaml_reader.hpp"
#include "drivers/sensing/spot_count.hpp"

#ifndef CELLGUARD_DEFAULT_CONFIG
#define CELLGUARD_DEFAULT_CONFIG "config/cellguard.yaml"
#endif

namespace cellguard::config {
namespace {

namespace fs = std::filesystem;
using control::Transform;
using control::Vector3;

Vector3 read_vector(const YamlNode& node) {
  const auto v = node.as_doubles(3);
  return {v[0], v[1], v[2]};
}

// URDF convention: fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
control::Matrix3 rpy_matrix(const Vector3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3::UnitX()))
      .toRotationMatrix();
}

// A rotation whose z axis is `direction` (the rotation about it does not matter for a distance ray).
control::Matrix3 rotation_with_z(const Vector3& direction) {
  return Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), direction).toRotationMatrix();
}

Transform read_pose(const YamlNode& node) {
  node.expect_keys({"xyz", "rpy"});
  Transform t = Transform::Identity();
  if (node.has("xyz")) t.translation() = read_vector(node["xyz"]);
  if (node.has("rpy")) t.linear() = rpy_matrix(read_vector(node["rpy"]));
  return t;
}

int read_frame(const YamlNode& node, const control::RobotModel& robot) {
  const std::string name = node.as_string();
  const int index = robot.frame_index(name);
  if (index < 0) {
    std::string names;
    for (const auto& n : robot.frame_names) names += (names.empty() ? "" : ", ") + n;
    node.fail("unknown frame '" + name + "' (frames: " + names + ")");
  }
  return index;
}

control::ConvexPolytope read_obstacle(const YamlNode& node) {
  node.expect_keys({"name", "vertices"});
  const std::string name = node["name"].as_string();
  const YamlNode list = node["vertices"];
  std::vector<Vector3> vertices;
  for (std::size_t i = 0; i < list.size(); ++i) vertices.push_back(read_vector(list.at(i)));
  std::string where = node.file() + ":" + std::to_string(node.line()) + ": " + node.path();
  return convex_hull(name, vertices, where);
}

}  // namespace

control::SpotTable read_spot_table(const std::string& path, const control::RobotModel& robot) {
  const YamlNode root = YamlNode::load_file(path);
  root.expect_keys({"format", "spots"});
  if (root["format"].as_string() != "cellguard-spots/1") root["format"].fail("expected 'cellguard-spots/1'");
  const YamlNode list = root["spots"];
  if (list.size() == 0) list.fail("the spot table is empty");
  if (list.size() > static_cast<std::size_t>(control::kMaxSpots)) {
    list.fail("at most " + std::to_string(control::kMaxSpots) + " spots are supported");
  }
  control::SpotTable table;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YamlNode entry = list.at(i);
    entry.expect_keys({"id", "link", "xyz", "rpy", "direction", "channel", "device", "calibration"});
    control::Spot spot;
    spot.id = entry["id"].as_int_in(0, sensing::kMaxSpotId);
    spot.frame = read_frame(entry["link"], robot);
    spot.frame_to_spot.translation() = read_vector(entry["xyz"]);
    if (entry.has("rpy") == entry.has("direction")) entry.fail("give exactly one of 'rpy' and 'direction'");
    if (entry.has("rpy")) {
      spot.frame_to_spot.linear() = rpy_matrix(read_vector(entry["rpy"]));
    } else {
      const Vector3 direction = read_vector(entry["direction"]);
      if (direction.norm() < 1e-9) entry["direction"].fail("must not be zero");
      spot.frame_to_spot.linear() = rotation_with_z(direction.normalized());
    }
    spot.channel = entry["channel"].as_int_in(0, 63);
    // The board (daemon.daq.devices, 0 the first); whether the wiring reads it: config::check_spot_wiring.
    if (entry.has("device")) spot.device = entry["device"].as_int_in(0, control::kMaxSpots / 64 - 1);
    const std::string calibration = entry.get_string("calibration", "nominal");
    spot.calibration = calibration == "nominal" ? std::string() : resolve_file(entry["calibration"], path);
    for (const control::Spot& other : table.spots) {
      if (other.id == spot.id) entry["id"].fail("duplicate spot id " + std::to_string(spot.id));
      if (other.channel == spot.channel && other.device == spot.device)
        entry["channel"].fail("channel " + std::to_string(spot.channel) + " is used twice" +
                              (spot.device == 0 ? "" : " on device " + std::to_string(spot.device)));
    }
    table.spots.push_back(spot);
  }
  return table;
}

CellConfig load_cell_config(const std::string& path) {
  CellConfig config;
  config.path = path;
  const YamlNode root = YamlNode::load_file(path);
  if (!root.is_map()) root.fail("the configuration must be a map");
  // controller and safety: read by controller_config.cpp; daemon: by daemon_config.cpp.
  root.expect_keys(
      {"robot", "danger_field", "detection", "spots", "obstacles", "controller", "safety", "daemon"});

  // Robot model.
  const YamlNode robot = root["robot"];
  robot.expect_keys({"urdf", "tool_frame", "tcp", "tool_radius"});
  config.urdf_path = resolve_file(robot["urdf"], path);
  control::UrdfOptions urdf_options;
  urdf_options.tool_frame = robot.get_string("tool_frame", "");
  if (robot.has("tcp")) urdf_options.tool_to_tcp = read_pose(robot["tcp"]);
  try {
    config.cell.robot = control::load_urdf_model(config.urdf_path, urdf_options);
  } catch (const control::ModelError& e) {
    robot["urdf"].fail(e.what());
  }
  // The tool: a capsule from the tool frame's origin to the TCP, fixed to the tool frame. It is part of the
  // robot for everything that looks at the robot's surface: what the spots expect to see, the self margin,
  // the simulator's beams and separations.
  if (robot.has("tool_radius")) {
    const double radius = robot["tool_radius"].as_double_in(0.0, 0.5);
    if (radius > 0.0) {
      control::Capsule tool;
      tool.frame = control::kToolFrame;
      tool.b = config.cell.robot.tool_to_tcp.translation();
      tool.radius = radius;
      if (config.cell.robot.capsules.size() >= control::kMaxEnvelopeCapsules) {
        robot["tool_radius"].fail("the robot model has " + std::to_string(config.cell.robot.capsules.size()) +
                                  " capsules already; at most " +
                                  std::to_string(control::kMaxEnvelopeCapsules) + " are modelled");
      }
      config.cell.robot.capsules.push_back(tool);
    }
  }
  const control::RobotModel& model = config.cell.robot;

  // Wire model and field gains.
  control::WireModelOptions wire_options;
  control::DetectionParams& detection = config.cell.detection;
  if (root.has("danger_field")) {
    const YamlNode field = root["danger_field"];
    field.expect_keys(
        {"wire_frames", "skip_coincident", "radii", "default_radius", "static_gain", "kinetic_gain"});
    if (field.has("wire_frames")) {
      const YamlNode frames = field["wire_frames"];
      wire_options.frames.clear();
      for (std::size_t i = 0; i < frames.size(); ++i)
        wire_options.frames.push_back(read_frame(frames.at(i), model));
    }
    wire_options.skip_coincident = field.get_bool("skip_coincident", true);
    if (field.has("radii")) {
      wire_options.radii = field["radii"].as_doubles(0);
      for (double r : wire_options.radii) {
        if (r < 0.0) field["radii"].fail("radii must be >= 0 (0: the link's capsule radius)");
      }
    }
    if (field.has("default_radius"))
      wire_options.default_radius = field["default_radius"].as_double_in(1e-3, 1.0);
    if (field.has("static_gain")) detection.gains.static_gain = field["static_gain"].as_double_in(0.0, 1e6);
    if (field.has("kinetic_gain"))
      detection.gains.kinetic_gain = field["kinetic_gain"].as_double_in(0.0, 1e6);
  }
  try {
    config.cell.wire = control::make_wire_model(model, wire_options);
  } catch (const control::ModelError& e) {
    root["danger_field"].fail(e.what());
  }

  if (root.has("detection")) {
    const YamlNode d = root["detection"];
    d.expect_keys({"d_min", "max_range", "mode", "k_sigma", "model_sigma", "beam_half_angle", "range_noise_v",
                   "calibration_error", "self_margin", "obstacle_tolerance", "reading_lag", "fold_back_range",
                   "covered_hold"});
    if (d.has("d_min")) detection.d_min = d["d_min"].as_double_in(0.01, 1.0);
    if (d.has("max_range")) detection.max_range = d["max_range"].as_double_in(0.1, 1.5);
    if (!(detection.max_range > detection.d_min)) d.fail("max_range must be larger than d_min");
    if (d.has("mode")) {
      const std::string mode = d["mode"].as_string();
      if (mode == "model") {
        detection.mode = control::DetectionMode::kModel;
      } else if (mode == "paper") {
        detection.mode = control::DetectionMode::kPaper;
      } else {
        d["mode"].fail("must be model or paper, not '" + mode + "'");
      }
    }
    if (d.has("k_sigma")) detection.k_sigma = d["k_sigma"].as_double_in(0.5, 10.0);
    if (d.has("model_sigma")) detection.model_sigma = d["model_sigma"].as_double_in(0.0, 0.2);
    if (d.has("reading_lag")) detection.reading_lag = d["reading_lag"].as_double_in(0.0, 0.12);
    if (d.has("fold_back_range")) {
      detection.fold_back_range = d["fold_back_range"].as_double_in(0.0, detection.max_range);
      if (detection.fold_back_range > 0.0 && detection.fold_back_range < detection.d_min) {
        d["fold_back_range"].fail("must be 0 (off) or at least d_min");
      }
    }
    if (d.has("covered_hold")) {
      detection.covered_hold = d["covered_hold"].as_bool();
      if (detection.covered_hold && !(detection.fold_back_range > 0.0)) {
        d["covered_hold"].fail("needs fold_back_range (the spot must be fold-back suspect to be covered)");
      }
      if (detection.covered_hold && detection.mode != control::DetectionMode::kModel) {
        d["covered_hold"].fail("acts in mode: model only");
      }
    }
    if (d.has("beam_half_angle")) detection.beam.half_angle_rad = d["beam_half_angle"].as_double_in(0.0, 0.3);
    if (d.has("range_noise_v")) detection.range_noise_v = d["range_noise_v"].as_double_in(0.0, 0.5);
    if (d.has("calibration_error"))
      detection.calibration_error = d["calibration_error"].as_double_in(0.0, 0.5);
    if (d.has("self_margin")) detection.self_margin = d["self_margin"].as_double_in(0.0, 0.5);
    if (d.has("obstacle_tolerance"))
      detection.obstacle_tolerance = d["obstacle_tolerance"].as_double_in(0.0, 0.5);
  }

  config.spots_path = resolve_file(root["spots"], path);
  config.cell.spots = read_spot_table(config.spots_path, model);

  if (root.has("obstacles")) {
    const YamlNode list = root["obstacles"];
    for (std::size_t i = 0; i < list.size(); ++i) config.cell.obstacles.push_back(read_obstacle(list.at(i)));
  }
  return config;
}

std::string resolve_file(const YamlNode& node, const std::string& relative_to) {
  const std::string value = node.as_string();
  fs::path p(value);
  if (p.is_relative()) p = fs::path(relative_to).parent_path() / p;
  if (!fs::exists(p)) node.fail("file '" + p.string() + "' not found");
  return p.lexically_normal().string();
}

std::string default_config_path() {
  if (const char* env = std::getenv("CELLGUARD_CONFIG"); env && *env) return env;
#ifdef CELLGUARD_INSTALLED_CONFIG
  // An installed executable reads the installed configuration; one in the build tree the source tree's.
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error && fs::equivalent(exe.parent_path(), CELLGUARD_INSTALLED_BINDIR, error)) {
    return CELLGUARD_INSTALLED_CONFIG;
  }
#endif
  return CELLGUARD_DEFAULT_CONFIG;
}

}  // namespace cellguard::config
