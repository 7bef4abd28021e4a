#include "tools/cli/model_commands.hpp"

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "control/danger_field.hpp"
#include "control/kinematics.hpp"
#include "control/wire_model.hpp"
#include "daemon/config/cell_config.hpp"
#include "tools/cli/arguments.hpp"

namespace cellguard::tools {
namespace {

using control::JointVector;
using control::Vector3;
using Json = nlohmann::ordered_json;

struct ModelOptions {
  std::string config = config::default_config_path();
  std::string q;
  std::string qd;
  bool json = false;
};

void add_model_options(CLI::App& command, ModelOptions& options) {
  command.add_option("--config", options.config, "cell configuration file")->capture_default_str();
  command.add_option("--q", options.q, "joint positions q1,...,q6 (rad)")->required();
  command.add_option("--qd", options.qd, "joint speeds qd1,...,qd6 (rad/s); default 0");
  command.add_flag("--json", options.json, "print one JSON object");
}

JointVector joint_vector(const std::string& text, const std::string& what) {
  const auto v = parse_numbers(text, control::kNumJoints, what);
  return Eigen::Map<const JointVector>(v.data());
}

struct Evaluated {
  config::CellConfig config;
  control::KinematicsData data;
  control::WireSegments segments;
};

std::unique_ptr<Evaluated> evaluate(const ModelOptions& options) {
  auto e = std::make_unique<Evaluated>();
  const JointVector q = joint_vector(options.q, "--q");
  const JointVector qd = options.qd.empty() ? JointVector::Zero() : joint_vector(options.qd, "--qd");
  e->config = config::load_cell_config(options.config);
  const control::RobotModel& robot = e->config.cell.robot;
  for (int j = 0; j < control::kNumJoints; ++j) {
    const auto& joint = robot.joints[j];
    if (q[j] < joint.lower || q[j] > joint.upper) {
      std::cerr << "warning: q" << j + 1 << " = " << q[j] << " rad is outside the limits of " << joint.name
                << " [" << joint.lower << ", " << joint.upper << "]\n";
    }
  }
  control::update_kinematics(robot, q, qd, e->data);
  control::update_wire_segments(e->config.cell.wire, e->data, e->segments);
  return e;
}

Json vec(const Vector3& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json matrix_rows(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

void print_kinematics(const Evaluated& e, bool json) {
  const control::RobotModel& robot = e.config.cell.robot;
  Json out;
  out["frames"] = Json::array();
  out["segments"] = Json::array();
  out["jacobians"] = Json::object();
  for (int f = 0; f < control::kNumFrames; ++f) {
    out["frames"].push_back({{"name", robot.frame_names[f]},
                             {"position", vec(e.data.frame[f].translation())},
                             {"rotation", matrix_rows(e.data.frame[f].linear())}});
  }
  for (int i = 0; i < e.segments.count; ++i) {
    const auto& w = e.config.cell.wire.segments[i];
    const auto& s = e.segments.segment[i];
    out["segments"].push_back({{"from", robot.frame_names[w.from]},
                               {"to", robot.frame_names[w.to]},
                               {"p0", vec(s.p0)},
                               {"p1", vec(s.p1)},
                               {"v0", vec(s.v0)},
                               {"v1", vec(s.v1)}});
  }
  for (int f = 0; f < control::kNumFrames; ++f) {
    out["jacobians"][robot.frame_names[f]] = matrix_rows(control::frame_jacobian(e.data, f));
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("%-10s %10s %10s %10s\n", "frame", "x (m)", "y (m)", "z (m)");
  for (int f = 0; f < control::kNumFrames; ++f) {
    const Vector3 p = e.data.frame[f].translation();
    std::printf("%-10s %10.4f %10.4f %10.4f\n", robot.frame_names[f].c_str(), p.x(), p.y(), p.z());
  }
  std::printf("\nwire model: %d segments\n", e.segments.count);
  for (int i = 0; i < e.segments.count; ++i) {
    const auto& w = e.config.cell.wire.segments[i];
    const auto& s = e.segments.segment[i];
    std::printf("  %-8s -> %-8s length %.4f m, |v0| %.4f m/s, |v1| %.4f m/s\n",
                robot.frame_names[w.from].c_str(), robot.frame_names[w.to].c_str(), (s.p1 - s.p0).norm(),
                s.v0.norm(), s.v1.norm());
  }
}

void print_field(const Evaluated& e, const std::vector<std::string>& points, bool json) {
  Json out;
  out["points"] = Json::array();
  if (!json) std::printf("%28s %12s %12s %12s\n", "point (m)", "cdf", "static", "kinetic");
  for (const std::string& text : points) {
    const auto v = parse_numbers(text, 3, "--point");
    const Vector3 point(v[0], v[1], v[2]);
    const control::FieldSample f =
        control::danger_field(e.segments.view(), point, e.config.cell.detection.gains);
    out["points"].push_back({{"point", vec(point)},
                             {"cdf", f.cdf},
                             {"static", f.static_part},
                             {"kinetic", f.kinetic_part},
                             {"gradient", vec(f.gradient)},
                             {"vector", vec(f.vector)}});
    if (!json) {
      std::printf("(%8.4f, %8.4f, %8.4f) %12.6g %12.6g %12.6g\n", point.x(), point.y(), point.z(), f.cdf,
                  f.static_part, f.kinetic_part);
    }
  }
  if (json) std::cout << out.dump(2) << "\n";
}

}  // namespace

void add_kinematics_command(CLI::App& app) {
  auto options = std::make_shared<ModelOptions>();
  CLI::App* command = app.add_subcommand(
      "kinematics", "Frames, wire-model segments and Jacobians of the robot at the given joint state");
  add_model_options(*command, *options);
  command->callback([options] { print_kinematics(*evaluate(*options), options->json); });
}

void add_field_command(CLI::App& app) {
  auto options = std::make_shared<ModelOptions>();
  auto points = std::make_shared<std::vector<std::string>>();
  CLI::App* command =
      app.add_subcommand("field", "Danger field (CDF, parts, gradient, vector) at points, eqs. (5)-(6)");
  add_model_options(*command, *options);
  command->add_option("--point", *points, "point x,y,z in the base frame (m); repeatable")->required();
  command->callback([options, points] {
    // Check the points before loading the configuration, so that a typo is reported first.
    for (const std::string& p : *points) parse_numbers(p, 3, "--point");
    print_field(*evaluate(*options), *points, options->json);
  });
}

}  // namespace cellguard::tools
