#include "drivers/simcell/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

namespace cellguard::simcell {
namespace {

constexpr std::size_t kMaxReaches = 16;
constexpr std::size_t kMaxWaypoints = 64;
constexpr double kMaxWalkingSpeed = 3.0;  // m/s: faster than anyone walks in a cell (ISO 13855 uses 1.6-2.0)
constexpr double kMaxCoordinate = 20.0;   // m: anything farther is a typo, not a cell

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& key, const std::string& why) const {
    std::string where = source_;
    if (!mark.is_null()) {
      where += ":" + std::to_string(mark.line + 1);
    }
    throw ScenarioError(where + ": " + key + ": " + why);
  }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& why) const {
    fail(node.Mark(), key, why);
  }

  std::string where(const YAML::Node& node) const {
    return source_ + ":" + std::to_string(node.Mark().line + 1);
  }

  // The node must be a map whose keys are all in allowed (each once).
  void expect_map(const YAML::Node& node, const std::string& path,
                  std::initializer_list<std::string_view> allowed) const {
    if (!node.IsMap()) {
      fail(node, path.empty() ? "(document)" : path, "must be a map");
    }
    std::set<std::string> seen;
    for (const auto& entry : node) {
      const std::string key = entry.first.Scalar();
      const std::string full = path.empty() ? key : path + "." + key;
      bool known = false;
      for (const std::string_view name : allowed) {
        known = known || key == name;
      }
      if (!known) {
        fail(entry.first, full, "unknown key");
      }
      if (!seen.insert(key).second) {
        fail(entry.first, full, "given twice");
      }
    }
  }

  YAML::Node need(const YAML::Node& map, const char* key, const std::string& path) const {
    const YAML::Node node = map[key];
    if (!node.IsDefined() || node.IsNull()) {
      fail(map, join(path, key), "missing");
    }
    return node;
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }
  static std::string index(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  double number(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) {
      fail(node, path, "must be a number");
    }
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::BadConversion&) {
      fail(node, path, "'" + node.Scalar() + "' is not a number");
    }
    if (!std::isfinite(value)) {
      fail(node, path, "must be finite");
    }
    return value;
  }

  double number_in(const YAML::Node& node, const std::string& path, double lo, double hi) const {
    const double value = number(node, path);
    if (value < lo || value > hi) {
      std::ostringstream why;
      why << "must be in [" << lo << ", " << hi << "], got " << value;
      fail(node, path, why.str());
    }
    return value;
  }

  double positive(const YAML::Node& node, const std::string& path, double hi) const {
    const double value = number(node, path);
    if (!(value > 0.0) || value > hi) {
      std::ostringstream why;
      why << "must be > 0 and <= " << hi << ", got " << value;
      fail(node, path, why.str());
    }
    return value;
  }

  int integer(const YAML::Node& node, const std::string& path) const {
    if (node.IsScalar()) {
      try {
        return node.as<int>();
      } catch (const YAML::BadConversion&) {
      }
    }
    fail(node, path, "must be an integer");
  }

  std::string text(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) {
      fail(node, path, "must be a string");
    }
    return node.Scalar();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& node, const std::string& path) const {
    if (!node.IsSequence() || node.size() != static_cast<std::size_t>(N)) {
      fail(node, path, "must be a list of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      v[i] = number_in(node[static_cast<std::size_t>(i)], index(path, static_cast<std::size_t>(i)),
                       -kMaxCoordinate, kMaxCoordinate);
    }
    return v;
  }

  YAML::Node sequence(const YAML::Node& node, const std::string& path, std::size_t max_size) const {
    if (!node.IsSequence()) {
      fail(node, path, "must be a list");
    }
    if (node.size() > max_size) {
      fail(node, path, "at most " + std::to_string(max_size) + " entries");
    }
    return node;
  }

 private:
  std::string source_;
};

Transform rpy_transform(const Vector3& centre, const Vector3& rpy) {
  Transform pose = Transform::Identity();
  // URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll).
  pose.linear() =
      (Eigen::AngleAxisd(rpy.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Vector3::UnitX()))
          .toRotationMatrix();
  pose.translation() = centre;
  return pose;
}

Waypoint read_waypoint(const Reader& r, const YAML::Node& node, const std::string& path) {
  r.expect_map(node, path, {"xy", "speed", "pause"});
  Waypoint w;
  w.xy = r.vector<2>(r.need(node, "xy", path), path + ".xy");
  if (node["speed"]) {
    w.speed_mps = r.positive(node["speed"], path + ".speed", kMaxWalkingSpeed);
  }
  if (node["pause"]) {
    w.pause_s = r.number_in(node["pause"], path + ".pause", 0.0, 3600.0);
  }
  return w;
}

BoardSpec read_board(const Reader& r, const YAML::Node& node, const std::string& path) {
  r.expect_map(node, path, {"size", "centre"});
  BoardSpec board;
  if (node["size"]) {
    board.size = r.vector<3>(node["size"], path + ".size");
    for (int i = 0; i < 3; ++i) {
      if (!(board.size[i] > 0.0) || board.size[i] > 2.0) {
        r.fail(node["size"], path + ".size", "each edge must be > 0 and <= 2 m");
      }
    }
  }
  if (node["centre"]) {
    board.centre = r.vector<3>(node["centre"], path + ".centre");
    if (board.centre.head<2>().norm() > 1.0 || board.centre.z() < 0.0 || board.centre.z() > 2.5) {
      r.fail(node["centre"], path + ".centre", "a held board is within 1 m of the body and 0-2.5 m high");
    }
  }
  return board;
}

ReachSpec read_reach(const Reader& r, const YAML::Node& node, const std::string& path) {
  r.expect_map(node, path, {"arm", "start", "end", "ramp", "target"});
  ReachSpec reach;
  const YAML::Node arm = r.need(node, "arm", path);
  const std::string arm_name = r.text(arm, path + ".arm");
  if (arm_name == "left") {
    reach.arm = Arm::kLeft;
  } else if (arm_name == "right") {
    reach.arm = Arm::kRight;
  } else {
    r.fail(arm, path + ".arm", "must be 'left' or 'right'");
  }
  reach.start_s = r.number_in(r.need(node, "start", path), path + ".start", 0.0, 1e6);
  const YAML::Node end = r.need(node, "end", path);
  reach.end_s = r.number_in(end, path + ".end", 0.0, 1e6);
  if (!(reach.end_s > reach.start_s)) {
    r.fail(end, path + ".end", "must be after start");
  }
  if (node["ramp"]) {
    reach.ramp_s = r.positive(node["ramp"], path + ".ramp", 10.0);
  }
  reach.target = r.vector<3>(r.need(node, "target", path), path + ".target");
  return reach;
}

PersonSpec read_person(const Reader& r, const YAML::Node& node, const std::string& path) {
  r.expect_map(node, path, {"name", "height", "start", "speed", "facing", "path", "board", "reach"});
  PersonSpec person;
  person.name = r.text(r.need(node, "name", path), path + ".name");
  if (node["height"]) {
    person.dims.stature_m = r.number_in(node["height"], path + ".height", kMinStature, kMaxStature);
  }
  if (node["start"]) {
    person.path.start_s = r.number_in(node["start"], path + ".start", 0.0, 1e6);
  }
  if (node["speed"]) {
    person.path.speed_mps = r.positive(node["speed"], path + ".speed", kMaxWalkingSpeed);
  }
  if (node["facing"]) {
    const YAML::Node facing = node["facing"];
    const std::string value = r.text(facing, path + ".facing");
    if (value == "path") {
      person.facing = Facing::kPath;
    } else if (value == "robot") {
      person.facing = Facing::kRobot;
    } else {
      try {
        person.yaw_rad = facing.as<double>();
      } catch (const YAML::BadConversion&) {
        r.fail(facing, path + ".facing", "must be 'path', 'robot' or a yaw in rad");
      }
      if (!std::isfinite(person.yaw_rad)) {
        r.fail(facing, path + ".facing", "yaw must be finite");
      }
      person.facing = Facing::kFixed;
    }
  }
  const std::string path_key = path + ".path";
  const YAML::Node waypoints = r.sequence(r.need(node, "path", path), path_key, kMaxWaypoints);
  if (waypoints.size() == 0) {
    r.fail(waypoints, path_key, "needs at least one waypoint");
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    person.path.waypoints.push_back(read_waypoint(r, waypoints[i], Reader::index(path_key, i)));
  }
  if (node["board"]) {
    const YAML::Node board = node["board"];
    person.board = board.IsNull() ? BoardSpec{} : read_board(r, board, path + ".board");
  }
  if (node["reach"]) {
    const std::string reach_key = path + ".reach";
    const YAML::Node reaches = r.sequence(node["reach"], reach_key, kMaxReaches);
    for (std::size_t i = 0; i < reaches.size(); ++i) {
      person.reaches.push_back(read_reach(r, reaches[i], Reader::index(reach_key, i)));
    }
  }
  return person;
}

ObjectSpec read_object(const Reader& r, const YAML::Node& node, const std::string& path) {
  r.expect_map(node, path, {"name", "box", "hull"});
  ObjectSpec object;
  object.name = r.text(r.need(node, "name", path), path + ".name");
  if (node["box"].IsDefined() == node["hull"].IsDefined()) {
    r.fail(node, path, "needs exactly one of 'box' and 'hull'");
  }
  if (node["box"]) {
    const YAML::Node box = node["box"];
    const std::string key = path + ".box";
    r.expect_map(box, key, {"centre", "size", "rpy"});
    BoxShape shape;
    const YAML::Node size = r.need(box, "size", key);
    shape.half_extents = 0.5 * r.vector<3>(size, key + ".size");
    if (!(shape.half_extents.minCoeff() > 0.0)) {
      r.fail(size, key + ".size", "each edge must be > 0");
    }
    const Vector3 rpy = box["rpy"] ? r.vector<3>(box["rpy"], key + ".rpy") : Vector3::Zero();
    shape.pose = rpy_transform(r.vector<3>(r.need(box, "centre", key), key + ".centre"), rpy);
    object.hull = hull_from_box(shape);
  } else {
    const YAML::Node hull = node["hull"];
    const std::string key = path + ".hull";
    r.sequence(hull, key, 64);
    std::vector<Vector3> vertices;
    for (std::size_t i = 0; i < hull.size(); ++i) {
      vertices.push_back(r.vector<3>(hull[i], Reader::index(key, i)));
    }
    try {
      object.hull = hull_from_vertices(vertices);
    } catch (const std::invalid_argument& e) {
      r.fail(hull, key, e.what());
    }
  }
  return object;
}

FaultSpec read_fault(const Reader& r, const YAML::Node& node, const std::string& path) {
  r.expect_map(node, path, {"spot", "kind", "start", "end", "volts", "sigma"});
  FaultSpec fault;
  fault.where = r.where(node);
  const YAML::Node spot = r.need(node, "spot", path);
  fault.spot_id = r.integer(spot, path + ".spot");
  if (fault.spot_id < 0) {
    r.fail(spot, path + ".spot", "must be a spot id (>= 0)");
  }
  const YAML::Node kind = r.need(node, "kind", path);
  const std::string kind_name = r.text(kind, path + ".kind");
  if (kind_name == "open_wire") {
    fault.window.kind = FaultKind::kOpenWire;
  } else if (kind_name == "stuck") {
    fault.window.kind = FaultKind::kStuck;
  } else if (kind_name == "noise_burst") {
    fault.window.kind = FaultKind::kNoiseBurst;
  } else {
    r.fail(kind, path + ".kind", "must be 'open_wire', 'stuck' or 'noise_burst'");
  }
  fault.window.start_s = r.number_in(r.need(node, "start", path), path + ".start", 0.0, 1e6);
  const YAML::Node end = r.need(node, "end", path);
  fault.window.end_s = r.number_in(end, path + ".end", 0.0, 1e6);
  if (!(fault.window.end_s > fault.window.start_s)) {
    r.fail(end, path + ".end", "must be after start");
  }
  if (node["volts"]) {
    if (fault.window.kind != FaultKind::kStuck) {
      r.fail(node["volts"], path + ".volts", "only for kind 'stuck'");
    }
    fault.window.stuck_v = r.number_in(node["volts"], path + ".volts", 0.0, 5.0);
  }
  if (node["sigma"]) {
    if (fault.window.kind != FaultKind::kNoiseBurst) {
      r.fail(node["sigma"], path + ".sigma", "only for kind 'noise_burst'");
    }
    fault.window.sigma_v = r.positive(node["sigma"], path + ".sigma", 5.0);
  }
  return fault;
}

}  // namespace

Scenario parse_scenario(std::string_view yaml_text, const std::string& source_name) {
  const Reader r(source_name);
  const YAML::Node root = [&] {
    try {
      return YAML::Load(std::string(yaml_text));
    } catch (const YAML::ParserException& e) {
      r.fail(e.mark, "(syntax)", e.msg);
    }
  }();
  // `task:` is the robot task's section (read by the task's own loader); accepted here and not looked into.
  r.expect_map(root, "",
               {"format", "name", "description", "duration", "people", "objects", "faults", "task"});

  const YAML::Node format = r.need(root, "format", "");
  if (!format.IsScalar() || format.Scalar() != kScenarioFormat) {
    r.fail(format, "format", "must be '" + std::string(kScenarioFormat) + "'");
  }
  Scenario scenario;
  scenario.source = source_name;
  scenario.name = r.text(r.need(root, "name", ""), "name");
  if (root["description"]) {
    scenario.description = r.text(root["description"], "description");
  }
  scenario.duration_s = r.positive(r.need(root, "duration", ""), "duration", 1e6);

  if (root["people"]) {
    const YAML::Node people = r.sequence(root["people"], "people", kMaxPeople);
    std::set<std::string> names;
    for (std::size_t i = 0; i < people.size(); ++i) {
      const std::string path = Reader::index("people", i);
      PersonSpec person = read_person(r, people[i], path);
      if (!names.insert(person.name).second) {
        r.fail(people[i]["name"], path + ".name", "'" + person.name + "' is used twice");
      }
      scenario.people.push_back(std::move(person));
    }
  }
  if (root["objects"]) {
    const YAML::Node objects = r.sequence(root["objects"], "objects", kMaxObjects);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      scenario.objects.push_back(read_object(r, objects[i], Reader::index("objects", i)));
    }
  }
  if (root["faults"]) {
    const YAML::Node faults = r.sequence(root["faults"], "faults", kMaxFaults);
    for (std::size_t i = 0; i < faults.size(); ++i) {
      scenario.faults.push_back(read_fault(r, faults[i], Reader::index("faults", i)));
    }
  }
  return scenario;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw ScenarioError(path + ": (file): cannot be read");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), path);
}

}  // namespace cellguard::simcell
