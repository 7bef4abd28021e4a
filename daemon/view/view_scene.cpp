#include "daemon/view/view_scene.hpp"

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <vector>

#include "control/kinematics.hpp"
#include "control/spot_geometry.hpp"

namespace cellguard::view {
namespace {

using control::Vector3;
using nlohmann::json;

// A number, or null for NaN and infinities (JSON has neither).
json number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

// The scene's resolution: 1 um for positions and sizes, 1e-7 for a quaternion's components, 1e-4 for a
// colour's, so that the text stays short (a number prints in its shortest exact form).
double rounded(double value, double step) { return std::round(value / step) * step; }
constexpr double kMetre = 1e-6;

json vec(const Vector3& v) {
  return {{"x", rounded(v.x(), kMetre)}, {"y", rounded(v.y(), kMetre)}, {"z", rounded(v.z(), kMetre)}};
}

json colour(const char* hex, double alpha) {
  const long rgb = std::strtol(hex + 1, nullptr, 16);
  return {{"r", rounded(static_cast<double>((rgb >> 16) & 0xff) / 255.0, 1e-4)},
          {"g", rounded(static_cast<double>((rgb >> 8) & 0xff) / 255.0, 1e-4)},
          {"b", rounded(static_cast<double>(rgb & 0xff) / 255.0, 1e-4)},
          {"a", alpha}};
}

// A pose at `position` whose z axis points along `axis` (unit or zero).
json pose_along(const Vector3& position, const Vector3& axis) {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  if (axis.norm() > 1e-12) rotation = Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), axis);
  return {
      {"position", vec(position)},
      {"orientation", {{"x", rotation.x()}, {"y", rotation.y()}, {"z", rotation.z()}, {"w", rotation.w()}}}};
}

json identity_pose() { return pose_along(Vector3::Zero(), Vector3::Zero()); }

json timestamp(double time_s) {
  const double whole = std::floor(time_s);
  return {{"sec", static_cast<std::int64_t>(whole)},
          {"nsec", static_cast<std::int64_t>(std::llround((time_s - whole) * 1e9)) % 1'000'000'000}};
}

json entity(const std::string& id, double time_s) {
  return {{"timestamp", timestamp(time_s)},
          {"frame_id", "base"},
          {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}},
          {"frame_locked", false},
          {"metadata", json::array()},
          {"arrows", json::array()},
          {"cubes", json::array()},
          {"spheres", json::array()},
          {"cylinders", json::array()},
          {"lines", json::array()},
          {"triangles", json::array()},
          {"texts", json::array()},
          {"models", json::array()}};
}

json sphere(const Vector3& centre, double radius, const json& rgba) {
  return {{"pose", pose_along(centre, Vector3::Zero())},
          {"size", vec(Vector3::Constant(2 * radius))},
          {"color", rgba}};
}

// A capsule a-b of `radius`: a cylinder and a sphere at each end.
void add_capsule(json& e, const Vector3& a, const Vector3& b, double radius, const json& rgba) {
  const Vector3 axis = b - a;
  const double length = axis.norm();
  e["cylinders"].push_back({{"pose", pose_along((a + b) / 2, length > 0 ? Vector3(axis / length) : axis)},
                            {"size", vec(Vector3(2 * radius, 2 * radius, length))},
                            {"bottom_scale", 1.0},
                            {"top_scale", 1.0},
                            {"color", rgba}});
  for (const Vector3& end : {a, b}) e["spheres"].push_back(sphere(end, radius, rgba));
}

json line(const std::vector<Vector3>& points, int type, double thickness, const json& rgba) {
  json p = json::array();
  for (const Vector3& v : points) p.push_back(vec(v));
  return {{"type", type},  // 0 strip, 1 loop, 2 list
          {"pose", identity_pose()},
          {"thickness", thickness},
          {"scale_invariant", false},
          {"points", std::move(p)},
          {"color", rgba},
          {"colors", json::array()},
          {"indices", json::array()}};
}

json metadata(std::initializer_list<std::pair<const char*, std::string>> pairs) {
  json m = json::array();
  for (const auto& [key, value] : pairs) m.push_back({{"key", key}, {"value", value}});
  return m;
}

// The edges of a convex polytope given by its planes: its vertices are where three planes meet inside all
// the others; an edge joins two vertices that share two planes.
std::vector<Vector3> polytope_edges(const control::ConvexPolytope& polytope) {
  constexpr double kTolerance = 1e-7;
  struct Vertex {
    Vector3 p;
    std::vector<std::size_t> planes;
  };
  std::vector<Vertex> vertices;
  const auto& planes = polytope.planes;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      for (std::size_t k = j + 1; k < planes.size(); ++k) {
        Eigen::Matrix3d n;
        n.row(0) = planes[i].head<3>();
        n.row(1) = planes[j].head<3>();
        n.row(2) = planes[k].head<3>();
        if (std::abs(n.determinant()) < 1e-12) continue;
        const Vector3 p = n.inverse() * Vector3(-planes[i][3], -planes[j][3], -planes[k][3]);
        bool inside = true;
        for (const auto& plane : planes) inside = inside && plane.head<3>().dot(p) + plane[3] <= kTolerance;
        if (!inside) continue;
        bool known = false;
        for (const Vertex& v : vertices) known = known || (v.p - p).norm() < 1e-6;
        if (known) continue;
        Vertex v{p, {}};
        for (std::size_t l = 0; l < planes.size(); ++l) {
          if (std::abs(planes[l].head<3>().dot(p) + planes[l][3]) <= kTolerance) v.planes.push_back(l);
        }
        vertices.push_back(std::move(v));
      }
    }
  }
  std::vector<Vector3> edges;
  for (std::size_t a = 0; a < vertices.size(); ++a) {
    for (std::size_t b = a + 1; b < vertices.size(); ++b) {
      int shared = 0;
      for (std::size_t pa : vertices[a].planes) {
        for (std::size_t pb : vertices[b].planes) shared += pa == pb ? 1 : 0;
      }
      if (shared >= 2) {
        edges.push_back(vertices[a].p);
        edges.push_back(vertices[b].p);
      }
    }
  }
  return edges;
}

control::JointVector joints(const ViewFrame& frame) {
  control::JointVector q;
  for (int i = 0; i < control::kNumJoints; ++i) q[i] = frame.q[static_cast<std::size_t>(i)];
  return q;
}

}  // namespace

const char* level_colour(const std::string& level) noexcept {
  if (level == "low") return "#2ca02c";
  if (level == "medium") return "#e6c000";
  if (level == "high") return "#ff7f0e";
  if (level == "stop") return "#d62728";
  return "#7f7f7f";  // waiting, unknown
}

const char* fate_colour(const std::string& fate) noexcept {
  if (fate == "person") return "#ff00ff";
  if (fate == "cell") return "#1f77ff";
  if (fate == "self") return "#a0a0a0";
  if (fate == "fault") return "#8c2dff";
  return "#40e0ff";  // none: nothing in range
}

struct SceneBuilder::Impl {
  control::CellModel cell;
  std::vector<std::vector<Vector3>> obstacle_edges;
};

SceneBuilder::SceneBuilder(const control::CellModel& cell) : impl_(std::make_unique<Impl>()) {
  impl_->cell = cell;
  for (const auto& obstacle : cell.obstacles) impl_->obstacle_edges.push_back(polytope_edges(obstacle));
}

SceneBuilder::~SceneBuilder() = default;

std::string SceneBuilder::scene_json(const ViewFrame& frame) const {
  const control::CellModel& cell = impl_->cell;
  control::KinematicsData data;
  control::update_kinematics(cell.robot, joints(frame), control::JointVector::Zero(), data);
  json entities = json::array();

  // The robot's capsules in the level's colour; the tool (the capsule on the tool frame) apart.
  const json robot_rgba = colour(level_colour(frame.level), 0.85);
  std::size_t index = 0;
  for (const control::Capsule& c : cell.robot.capsules) {
    const auto& at = data.frame[static_cast<std::size_t>(c.frame)];
    const std::string& frame_name = cell.robot.frame_names[static_cast<std::size_t>(c.frame)];
    const bool tool = c.frame == control::kToolFrame;
    json e = entity(tool ? "tool" : "capsule/" + std::to_string(index), frame.time_s);
    e["metadata"] = metadata({{"kind", tool ? "tool" : "link"}, {"frame", frame_name}});
    add_capsule(e, at * c.a, at * c.b, c.radius, robot_rgba);
    entities.push_back(std::move(e));
    ++index;
  }

  // Each spot's beam from its pose to its reading, or its full range, in the colour of its fate; the
  // points that count as a person.
  json points = entity("points", frame.time_s);
  points["metadata"] = metadata({{"kind", "counted points"}});
  for (std::size_t i = 0; i < frame.spots.size() && i < cell.spots.spots.size(); ++i) {
    const ViewSpot& s = frame.spots[i];
    const control::Spot& spot = cell.spots.spots[i];
    const double reach = std::isfinite(s.distance_m) ? s.distance_m : cell.detection.max_range;
    const Vector3 from = control::spot_origin(data, spot);
    const Vector3 to = control::reconstruct_point(data, spot, reach);
    json e = entity("spot/" + std::to_string(s.id), frame.time_s);
    e["metadata"] = metadata({{"kind", "beam"},
                              {"spot", std::to_string(s.id)},
                              {"link", s.link},
                              {"fate", s.fate},
                              {"reading", std::isfinite(s.distance_m) ? "distance" : "full range"}});
    e["lines"].push_back(line({from, to}, 0, 0.008, colour(fate_colour(s.fate), 1.0)));
    e["spheres"].push_back(sphere(from, 0.012, colour(fate_colour(s.fate), 1.0)));
    entities.push_back(std::move(e));
    if (s.fate == "person") {
      const double counted = std::isfinite(s.distance_m) ? s.distance_m : cell.detection.d_min;
      points["spheres"].push_back(
          sphere(control::reconstruct_point(data, spot, counted), 0.025, colour(fate_colour("person"), 1.0)));
    }
  }
  entities.push_back(std::move(points));

  for (std::size_t i = 0; i < impl_->obstacle_edges.size(); ++i) {
    json e = entity("obstacle/" + std::to_string(i), frame.time_s);
    e["metadata"] = metadata({{"kind", "obstacle"}, {"name", cell.obstacles[i].name}});
    e["lines"].push_back(line(impl_->obstacle_edges[i], 2, 0.006, colour(fate_colour("cell"), 0.9)));
    entities.push_back(std::move(e));
  }

  // The simulated people (the simulator's truth, not what the spots saw).
  json people = entity("people", frame.time_s);
  people["metadata"] = metadata({{"kind", "simulated people (truth)"}});
  const json people_rgba = colour(kPeopleColour, 0.35);
  for (const ViewBody& body : frame.people) {
    add_capsule(people, Vector3(body.a[0], body.a[1], body.a[2]), Vector3(body.b[0], body.b[1], body.b[2]),
                body.radius_m, people_rgba);
  }
  entities.push_back(std::move(people));

  return json{{"deletions", json::array()}, {"entities", std::move(entities)}}.dump();
}

std::string SceneBuilder::state_json(const ViewFrame& frame) const {
  json faults = json::array();
  for (const std::string& fault : frame.faults) faults.push_back(fault);
  const ViewReplay& r = frame.replay;
  json replay =
      r.active ? json{{"playing", r.playing}, {"start_s", r.start_s}, {"end_s", r.end_s}, {"speed", r.speed}}
               : json(nullptr);
  return json{{"time_s", frame.time_s},
              {"replay", std::move(replay)},
              {"q", frame.q},
              {"level", frame.level},
              {"level_colour", level_colour(frame.level)},
              {"phase", frame.phase},
              {"cdf_n", number(frame.cdf_n)},
              {"m", number(frame.m)},
              {"f", number(frame.f)},
              {"override", {{"reason", frame.override_reason}, {"spot", frame.override_spot}}},
              {"limited", frame.limited},
              {"link",
               {{"state", frame.link_state},
                {"quality", frame.link_quality},
                {"success_rate", number(frame.link_success_rate)}}},
              {"faults", std::move(faults)}}
      .dump();
}

std::string SceneBuilder::spots_json(const ViewFrame& frame) const {
  json spots = json::array();
  for (const ViewSpot& s : frame.spots) {
    spots.push_back({{"id", s.id},
                     {"link", s.link},
                     {"volts", number(s.volts)},
                     {"distance_m", number(s.distance_m)},
                     {"fate", s.fate},
                     {"expected_m", number(s.expected_m)},
                     {"status", s.status}});
  }
  return json{{"time_s", frame.time_s}, {"spots", std::move(spots)}}.dump();
}

namespace {

json object_schema(json properties) {
  json required = json::array();
  for (const auto& [key, value] : properties.items()) required.push_back(key);
  return {{"type", "object"}, {"properties", std::move(properties)}, {"required", std::move(required)}};
}

const json kNumber = {{"type", "number"}};
const json kNullableNumber = {{"type", {"number", "null"}}};
const json kString = {{"type", "string"}};
const json kInteger = {{"type", "integer"}};

json array_of(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }

}  // namespace

std::string scene_schema() {
  const json xyz = object_schema({{"x", kNumber}, {"y", kNumber}, {"z", kNumber}});
  const json rgba = object_schema({{"r", kNumber}, {"g", kNumber}, {"b", kNumber}, {"a", kNumber}});
  const json pose = object_schema(
      {{"position", xyz},
       {"orientation", object_schema({{"x", kNumber}, {"y", kNumber}, {"z", kNumber}, {"w", kNumber}})}});
  const json time = object_schema({{"sec", kInteger}, {"nsec", kInteger}});
  const json sphere = object_schema({{"pose", pose}, {"size", xyz}, {"color", rgba}});
  const json cylinder = object_schema(
      {{"pose", pose}, {"size", xyz}, {"bottom_scale", kNumber}, {"top_scale", kNumber}, {"color", rgba}});
  const json line = object_schema({{"type", kInteger},
                                   {"pose", pose},
                                   {"thickness", kNumber},
                                   {"scale_invariant", {{"type", "boolean"}}},
                                   {"points", array_of(xyz)},
                                   {"color", rgba},
                                   {"colors", array_of(rgba)},
                                   {"indices", array_of(kInteger)}});
  const json any_array = {{"type", "array"}};
  json entity = object_schema({{"timestamp", time},
                               {"frame_id", kString},
                               {"id", kString},
                               {"lifetime", time},
                               {"frame_locked", {{"type", "boolean"}}},
                               {"metadata", array_of(object_schema({{"key", kString}, {"value", kString}}))},
                               {"arrows", any_array},
                               {"cubes", any_array},
                               {"spheres", array_of(sphere)},
                               {"cylinders", array_of(cylinder)},
                               {"lines", array_of(line)},
                               {"triangles", any_array},
                               {"texts", any_array},
                               {"models", any_array}});
  json schema = object_schema({{"deletions", any_array}, {"entities", array_of(std::move(entity))}});
  schema["title"] = "foxglove.SceneUpdate";
  return schema.dump();
}

std::string state_schema() {
  json schema = object_schema(
      {{"time_s", kNumber},
       {"q", array_of(kNumber)},
       {"level", {{"type", "string"}, {"enum", {"low", "medium", "high", "stop", "waiting"}}}},
       {"level_colour", kString},
       {"phase", kString},
       {"cdf_n", kNullableNumber},
       {"m", kNullableNumber},
       {"f", kNullableNumber},
       {"override", object_schema({{"reason", kString}, {"spot", kInteger}})},
       {"limited", kString},
       {"link", object_schema({{"state", kString}, {"quality", kString}, {"success_rate", kNullableNumber}})},
       {"faults", array_of(kString)},
       {"replay", {{"type", {"object", "null"}}}}});
  schema["title"] = "cellguard.State";
  return schema.dump();
}

std::string spots_schema() {
  json spot =
      object_schema({{"id", kInteger},
                     {"link", kString},
                     {"volts", kNullableNumber},
                     {"distance_m", kNullableNumber},
                     {"fate", {{"type", "string"}, {"enum", {"person", "cell", "self", "none", "fault"}}}},
                     {"expected_m", kNullableNumber},
                     {"status", kString}});
  json schema = object_schema({{"time_s", kNumber}, {"spots", array_of(std::move(spot))}});
  schema["title"] = "cellguard.Spots";
  return schema.dump();
}

}  // namespace cellguard::view
