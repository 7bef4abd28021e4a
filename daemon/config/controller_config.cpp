#include "daemon/config/controller_config.hpp"

#include <array>
#include <string>

#include "control/contact_limits.hpp"
#include "daemon/config/cell_config.hpp"
#include "daemon/config/task_config.hpp"

namespace cellguard::config {
namespace {

using control::JointVector;
using control::kNumJoints;
using control::TaskRows;

constexpr std::array<const char*, 6> kRowNames{"x", "y", "z", "rx", "ry", "rz"};

double read_positive(const YamlNode& node) {
  const double value = node.as_double();
  if (!(value > 0.0)) node.fail("must be > 0, got " + node.as_string());
  return value;
}

// A number for every joint, or a list of six.
JointVector read_per_joint_positive(const YamlNode& node) {
  JointVector values;
  if (node.is_sequence()) {
    if (node.size() != static_cast<std::size_t>(kNumJoints)) {
      node.fail("must be a number or a list of " + std::to_string(kNumJoints) + " numbers, has " +
                std::to_string(node.size()));
    }
    for (int j = 0; j < kNumJoints; ++j) values[j] = read_positive(node.at(static_cast<std::size_t>(j)));
  } else {
    values.setConstant(read_positive(node));
  }
  return values;
}

double read_open_unit(const YamlNode& node) {
  const double value = node.as_double();
  if (!(value > 0.0 && value < 1.0)) node.fail("must be in (0, 1), got " + node.as_string());
  return value;
}

TaskRows read_rows(const YamlNode& node) {
  TaskRows rows{};
  if (!node.is_sequence()) node.fail("must be a list of row names (x, y, z, rx, ry, rz)");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YamlNode entry = node.at(i);
    const std::string name = entry.as_string();
    int row = -1;
    for (int r = 0; r < 6; ++r) {
      if (name == kRowNames[static_cast<std::size_t>(r)]) row = r;
    }
    if (row < 0) entry.fail("unknown row '" + name + "' (expected one of: x, y, z, rx, ry, rz)");
    if (rows[static_cast<std::size_t>(row)]) entry.fail("row '" + name + "' is given twice");
    rows[static_cast<std::size_t>(row)] = true;
  }
  return rows;
}

// The node that a cross-check's message should point at: the key when given, else the section.
YamlNode key_or_section(const YamlNode& section, const std::string& key) {
  return section.has(key) ? section[key] : section;
}

// The four keys of the task release (19)(21); inline in `controller:` or in the file `controller.thresholds`.
constexpr std::array<const char*, 4> kThresholdKeys{"delta_th", "epsilon", "delta_th_f", "epsilon_f"};

// `controller.thresholds: FILE`, relative to the file that names it (like robot.urdf and spots).
YamlNode load_thresholds_file(const YamlNode& c) {
  const YamlNode key = c["thresholds"];
  for (const char* name : kThresholdKeys) {
    if (c.has(name)) {
      c[name].fail("is also given by controller.thresholds (" + key.as_string() +
                   "); give the task-release thresholds either inline or in the file, not both");
    }
  }
  const YamlNode root = YamlNode::load_file(resolve_file(key, c.file()));
  if (!root.is_map())
    root.fail("the thresholds file must be a map of delta_th, epsilon, delta_th_f, epsilon_f");
  root.expect_keys({"delta_th", "epsilon", "delta_th_f", "epsilon_f"});
  // All four: a file that left one at the built-in (paper) default would not be the derivation it names.
  for (const char* name : kThresholdKeys) (void)root[name];
  return root;
}

void check_not_shorter_than_period(const YamlNode& section, const char* key, double value, double period) {
  if (value >= period) return;
  const std::string limit = "must be >= the period (" + std::to_string(period) + " s)";
  if (section.has(key)) section[key].fail(limit + ", got " + std::to_string(value));
  section.fail(std::string(key) + " (default " + std::to_string(value) + " s) " + limit);
}

}  // namespace

const char* task_row_name(int row) {
  return row >= 0 && row < 6 ? kRowNames[static_cast<std::size_t>(row)] : "?";
}

control::ControllerParams read_controller_params(const YamlNode& c) {
  c.expect_keys({"period",
                 "mass",
                 "damping",
                 "evasion_joint_margin",
                 "evasion_max_offset",
                 "cdf_release",
                 "level_hysteresis",
                 "thresholds",
                 "delta_th",
                 "epsilon",
                 "delta_th_f",
                 "epsilon_f",
                 "high_rows",
                 "low_rows",
                 "k_high",
                 "k_low",
                 "damping_lambda",
                 "singular_threshold",
                 "recovery",
                 "recovery_wait",
                 "max_acceleration",
                 "velocity_scale",
                 "position_margin",
                 "sensor_stale",
                 "robot_stale",
                 "max_consecutive_overruns",
                 "stop_clear",
                 "ready_frames"});
  control::ControllerParams p;
  if (c.has("period")) p.period_s = c["period"].as_double_in(0.0005, 0.1);

  if (c.has("mass")) p.mass = read_per_joint_positive(c["mass"]);
  if (c.has("damping")) p.damping = read_per_joint_positive(c["damping"]);

  if (c.has("evasion_joint_margin"))
    p.evasion_joint_margin = c["evasion_joint_margin"].as_double_in(0.0, 1.0);
  if (c.has("evasion_max_offset")) p.evasion_max_offset = read_per_joint_positive(c["evasion_max_offset"]);

  if (c.has("cdf_release")) p.cdf_release_s = c["cdf_release"].as_double_in(0.0, 10.0);
  if (c.has("level_hysteresis")) p.level_hysteresis = c["level_hysteresis"].as_double_in(0.0, 1.0);
  // The thresholds come from the section itself or from the thresholds file; errors name that file.
  const YamlNode t = c.has("thresholds") ? load_thresholds_file(c) : c;
  if (t.has("delta_th")) p.delta_th = read_positive(t["delta_th"]);
  if (t.has("epsilon")) p.epsilon = read_open_unit(t["epsilon"]);
  if (t.has("delta_th_f")) p.delta_th_f = read_positive(t["delta_th_f"]);
  if (t.has("epsilon_f")) p.epsilon_f = read_open_unit(t["epsilon_f"]);
  // Table I: m < 1 with f > 0 would release the position task while the orientation task is still held,
  // and "m < 1, f = 1" is the impossible case. So f must have reached 0 before m starts to fall.
  const double f_zero_at = p.delta_th_f * (1.0 + p.epsilon_f);
  const double m_falls_at = p.delta_th * (1.0 - p.epsilon);
  if (f_zero_at > m_falls_at) {
    key_or_section(t, t.has("delta_th_f") ? "delta_th_f" : "delta_th")
        .fail(
            "the orientation release must end before the position release begins: delta_th_f * (1 + "
            "epsilon_f) = " +
            std::to_string(f_zero_at) +
            " must be <= delta_th * (1 - epsilon) = " + std::to_string(m_falls_at));
  }

  if (c.has("high_rows")) p.high_rows = read_rows(c["high_rows"]);
  if (c.has("low_rows")) p.low_rows = read_rows(c["low_rows"]);
  bool any_high = false;
  for (int r = 0; r < 6; ++r) {
    const auto k = static_cast<std::size_t>(r);
    any_high = any_high || p.high_rows[k];
    if (p.high_rows[k] && p.low_rows[k]) {
      key_or_section(c, c.has("low_rows") ? "low_rows" : "high_rows")
          .fail(std::string("row '") + kRowNames[k] + "' is in both high_rows and low_rows");
    }
  }
  if (!any_high) key_or_section(c, "high_rows").fail("the high-priority task needs at least one row");

  if (c.has("k_high")) p.k_high = read_positive(c["k_high"]);
  if (c.has("k_low")) p.k_low = read_positive(c["k_low"]);
  if (c.has("damping_lambda")) p.damping_lambda = c["damping_lambda"].as_double_in(0.0, 1.0);
  if (c.has("singular_threshold")) p.singular_threshold = c["singular_threshold"].as_double_in(0.0, 1.0);

  if (c.has("recovery")) p.recovery = read_motion_limits(c["recovery"], p.recovery);
  if (c.has("recovery_wait")) p.recovery_wait = c["recovery_wait"].as_bool();

  if (c.has("max_acceleration")) p.max_acceleration = read_per_joint_positive(c["max_acceleration"]);
  if (c.has("velocity_scale")) {
    const YamlNode node = c["velocity_scale"];
    p.velocity_scale = node.as_double_in(0.0, 1.0);
    if (!(p.velocity_scale > 0.0)) node.fail("must be in (0, 1], got " + node.as_string());
  }
  if (c.has("position_margin")) p.position_margin = c["position_margin"].as_double_in(0.0, 0.5);

  // Staleness limits shorter than a period would stop the robot every cycle.
  if (c.has("sensor_stale")) p.sensor_stale_s = read_positive(c["sensor_stale"]);
  if (c.has("robot_stale")) p.robot_stale_s = read_positive(c["robot_stale"]);
  check_not_shorter_than_period(c, "sensor_stale", p.sensor_stale_s, p.period_s);
  check_not_shorter_than_period(c, "robot_stale", p.robot_stale_s, p.period_s);
  if (c.has("max_consecutive_overruns")) {
    p.max_consecutive_overruns = c["max_consecutive_overruns"].as_int_in(1, 1000);
  }
  if (c.has("stop_clear")) p.stop_clear_s = c["stop_clear"].as_double_in(0.0, 60.0);
  if (c.has("ready_frames")) p.ready_frames = c["ready_frames"].as_int_in(1, 1000);
  return p;
}

control::PresenceLimitParams read_presence_limit(const YamlNode& node) {
  node.expect_keys(
      {"enabled", "reach", "hold", "confirm", "moving_mass", "payload", "stature", "floor_height"});
  control::PresenceLimitParams p;
  p.enabled = node.has("enabled") ? node["enabled"].as_bool() : true;
  if (node.has("reach")) p.reach_m = node["reach"].as_double_in(0.0, 5.0);
  if (node.has("hold")) p.hold_s = node["hold"].as_double_in(0.0, 60.0);
  if (node.has("confirm")) p.confirm_s = node["confirm"].as_double_in(0.0, 0.5);
  // m_R = M/2 + m_L (ISO/TS 15066 Annex A); defaults: the IRB 140's datasheet (docs/safety-case.md).
  const double moving_mass = node.has("moving_mass") ? node["moving_mass"].as_double_in(1.0, 2000.0) : 98.0;
  const double payload = node.has("payload") ? node["payload"].as_double_in(0.0, 500.0) : 6.0;
  p.robot_mass_kg = control::robot_effective_mass(moving_mass, payload);
  if (node.has("stature")) {
    const YamlNode stature = node["stature"];
    if (!stature.is_sequence() || stature.size() != 2) {
      stature.fail("must be [shortest, tallest] in metres");
    }
    p.shortest_m = stature.at(0).as_double_in(0.5, 2.5);
    p.tallest_m = stature.at(1).as_double_in(0.5, 2.5);
    if (!(p.tallest_m >= p.shortest_m)) stature.fail("the tallest must not be shorter than the shortest");
  }
  if (node.has("floor_height")) p.floor_z_m = node["floor_height"].as_double_in(-5.0, 5.0);
  return p;
}

control::ControllerParams load_controller_params(const std::string& cell_config_path) {
  const YamlNode root = YamlNode::load_file(cell_config_path);
  if (!root.is_map()) root.fail("the configuration must be a map");
  control::ControllerParams params =
      root.has("controller") ? read_controller_params(root["controller"]) : control::ControllerParams{};
  if (root.has("safety")) {
    const YamlNode safety = root["safety"];
    safety.expect_keys({"presence_limit"});
    if (safety.has("presence_limit")) params.presence = read_presence_limit(safety["presence_limit"]);
  }
  return params;
}

control::ControllerConfig load_controller_config(const std::string& cell_config_path,
                                                 const std::string& scenario_path) {
  control::ControllerConfig config;
  config.cell = load_cell_config(cell_config_path).cell;
  config.params = load_controller_params(cell_config_path);
  config.task = control::TaskTrajectory(load_task_spec(scenario_path));
  return config;
}

}  // namespace cellguard::config
