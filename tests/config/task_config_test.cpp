#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "daemon/config/controller_config.hpp"
#include "daemon/config/task_config.hpp"
#include "tests/config/yaml_file_fixture.hpp"

namespace cellguard::config {
namespace {

using control::TaskKind;
using control::TaskSpec;
using control::Vector3;
using testing::config_error_of;
using testing::line_of;
using testing::write_yaml;

const std::string kSourceDir = CELLGUARD_SOURCE_DIR;
const std::string kCellConfig = kSourceDir + "/config/cellguard.yaml";

std::string scenario(const std::string& name) { return kSourceDir + "/config/scenarios/" + name + ".yaml"; }

void expect_same_spec(const TaskSpec& a, const TaskSpec& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.cyclic, b.cyclic);
  EXPECT_EQ(a.limits.linear_speed, b.limits.linear_speed);
  EXPECT_EQ(a.limits.linear_accel, b.limits.linear_accel);
  EXPECT_EQ(a.limits.angular_speed, b.limits.angular_speed);
  EXPECT_EQ(a.limits.angular_accel, b.limits.angular_accel);
  for (int i = 0; i < std::min(a.count, b.count); ++i) {
    const auto& wa = a.waypoints[static_cast<std::size_t>(i)];
    const auto& wb = b.waypoints[static_cast<std::size_t>(i)];
    EXPECT_EQ(wa.pose.position, wb.pose.position) << "waypoint " << i;
    EXPECT_LT((wa.pose.orientation.coeffs() - wb.pose.orientation.coeffs()).norm(), 1e-15)
        << "waypoint " << i;
    EXPECT_EQ(wa.dwell_s, wb.dwell_s) << "waypoint " << i;
  }
}

TaskSpec task_from(const std::string& name, const std::string& text) {
  return load_task_spec(write_yaml(name, text));
}

class ShippedScenario : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedScenario, TaskRoundTrips) {
  const TaskSpec spec = load_task_spec(scenario(GetParam()));
  const std::string yaml = "task:\n  " + [&] {
    std::string text = task_spec_yaml(spec);
    std::string indented;
    for (const char ch : text) {
      indented += ch;
      if (ch == '\n') indented += "  ";
    }
    return indented;
  }() + "\n";
  const TaskSpec again = task_from(std::string("round-trip-") + GetParam() + ".yaml", yaml);
  expect_same_spec(spec, again);
}

TEST_P(ShippedScenario, WholeControllerConfigLoads) {
  const control::ControllerConfig config = load_controller_config(kCellConfig, scenario(GetParam()));
  EXPECT_GE(config.task.spec().count, 1);
  EXPECT_EQ(config.params.delta_th, load_controller_params(kCellConfig).delta_th);  // the cell file's
  EXPECT_FALSE(config.cell.spots.spots.empty());
  EXPECT_EQ(config.task.sample(0.0).pose.position, config.task.spec().waypoints[0].pose.position);
}

INSTANTIATE_TEST_SUITE_P(Files, ShippedScenario,
                         ::testing::Values("fixed-pose", "linear-path", "pick-and-place"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           return testing::identifier(param_info.param);
                         });

TEST(TaskConfig, ShippedKindsMatchTheExperiments) {
  const TaskSpec fixed = load_task_spec(scenario("fixed-pose"));
  EXPECT_EQ(fixed.kind, TaskKind::kFixedPose);
  EXPECT_EQ(fixed.count, 1);
  const TaskSpec line = load_task_spec(scenario("linear-path"));
  EXPECT_EQ(line.kind, TaskKind::kLinearPath);
  EXPECT_EQ(line.count, 2);
  EXPECT_TRUE(line.cyclic);
  const TaskSpec pick = load_task_spec(scenario("pick-and-place"));
  EXPECT_EQ(pick.kind, TaskKind::kWaypoints);
  EXPECT_GE(pick.count, 6);
  EXPECT_TRUE(pick.cyclic);
}

TEST(TaskConfig, ReadsPosesDwellLimitsAndDefaults) {
  const TaskSpec spec =
      task_from("full.yaml",
                "name: anything      # other scenario keys are not this reader's business\n"
                "task:\n"
                "  kind: waypoints\n"
                "  cyclic: false\n"
                "  limits: {linear_speed: 0.1, angular_accel: 2.0}\n"
                "  waypoints:\n"
                "    - {position: [0.5, -0.1, 0.4], rpy: [0.0, 3.141592653589793, 0.0]}\n"
                "    - {position: [0.5, 0.1, 0.4], quaternion: [0.0, 0.0, 1.0, 0.0], dwell: 2}\n");
  EXPECT_EQ(spec.kind, TaskKind::kWaypoints);
  EXPECT_FALSE(spec.cyclic);
  EXPECT_EQ(spec.count, 2);
  EXPECT_EQ(spec.limits.linear_speed, 0.1);
  EXPECT_EQ(spec.limits.angular_accel, 2.0);
  EXPECT_EQ(spec.limits.linear_accel, control::MotionLimits{}.linear_accel);
  EXPECT_EQ(spec.waypoints[0].pose.position, Vector3(0.5, -0.1, 0.4));
  EXPECT_EQ(spec.waypoints[0].dwell_s, 0.0);
  EXPECT_EQ(spec.waypoints[1].dwell_s, 2.0);
  // rpy [0, pi, 0] points the tool's z axis down; so does the quaternion [w x y z] = [0 0 1 0].
  const Vector3 down(0.0, 0.0, -1.0);
  EXPECT_LT((spec.waypoints[0].pose.orientation * Vector3::UnitZ() - down).norm(), 1e-12);
  EXPECT_LT((spec.waypoints[1].pose.orientation * Vector3::UnitZ() - down).norm(), 1e-12);
  EXPECT_LT((spec.waypoints[0].pose.orientation * Vector3::UnitX() - Vector3(-1.0, 0.0, 0.0)).norm(), 1e-12);
}

TEST(TaskConfig, RpyIsFixedAxisRollPitchYaw) {
  const control::Quaternion q = rpy_quaternion(0.3, -0.2, 1.1);
  const control::Matrix3 expected =
      (Eigen::AngleAxisd(1.1, Vector3::UnitZ()) * Eigen::AngleAxisd(-0.2, Vector3::UnitY()) *
       Eigen::AngleAxisd(0.3, Vector3::UnitX()))
          .toRotationMatrix();
  EXPECT_LT((q.toRotationMatrix() - expected).norm(), 1e-14);
  // Yaw alone turns x towards y.
  EXPECT_LT((rpy_quaternion(0, 0, std::numbers::pi / 2) * Vector3::UnitX() - Vector3::UnitY()).norm(), 1e-14);
}

TEST(TaskConfig, NormalisesRoundedQuaternions) {
  const TaskSpec spec =
      task_from("rounded.yaml",
                "task:\n  kind: fixed-pose\n  waypoints:\n"
                "    - {position: [0.5, 0, 0.5], quaternion: [0.7071, 0.0, 0.7071, 0.0]}\n");
  EXPECT_NEAR(spec.waypoints[0].pose.orientation.norm(), 1.0, 1e-15);
}

TEST(TaskConfig, EmitsWhatItReads) {
  TaskSpec spec;
  spec.kind = TaskKind::kLinearPath;
  spec.count = 2;
  spec.cyclic = false;
  spec.limits.angular_speed = 0.123456789012345;
  spec.waypoints[0] = {{Vector3(0.1, 0.2, 0.3), rpy_quaternion(0.1, 0.2, 0.3)}, 0.25};
  spec.waypoints[1] = {{Vector3(1.0 / 3.0, -0.2, 0.7), rpy_quaternion(-1.0, 2.0, 3.0)}, 0.0};
  // The emitted map, indented, is the value of `task:`.
  const TaskSpec again = task_from(
      "emit.yaml", "task:\n" + [&] {
        std::string out = "  ";
        for (const char ch : task_spec_yaml(spec)) {
          out += ch;
          if (ch == '\n') out += "  ";
        }
        return out;
      }() + "\n");
  expect_same_spec(spec, again);
}

struct BadTask {
  const char* name;
  const char* text;    // the whole scenario file
  const char* marker;  // text on the line the error must name
  const char* key;
  const char* why;
};

class TaskConfigErrors : public ::testing::TestWithParam<BadTask> {};

TEST_P(TaskConfigErrors, NameFileLineAndKey) {
  const BadTask& c = GetParam();
  const std::string file = write_yaml(std::string("bad-task-") + c.name + ".yaml", c.text);
  const std::string message = config_error_of([&] { load_task_spec(file); });
  const std::string where = file + ":" + std::to_string(line_of(c.text, c.marker)) + ": " + c.key + ": ";
  EXPECT_EQ(message.rfind(where, 0), 0u) << message << "\nexpected to start with " << where;
  EXPECT_NE(message.find(c.why), std::string::npos) << message;
}

#define POSE "{position: [0.5, 0.0, 0.5], rpy: [0, 3.14, 0]}"

const BadTask kBadTasks[] = {
    {"missing", "name: x\nduration: 1\n", "name", "task", "missing"},
    {"unknown-key", "task:\n  kind: fixed-pose\n  speed: 1\n  waypoints: [" POSE "]\n", "speed", "task.speed",
     "unknown key"},
    {"unknown-kind", "task:\n  kind: circle\n  waypoints: [" POSE "]\n", "circle", "task.kind",
     "unknown kind 'circle'"},
    {"kind-missing", "task:\n  waypoints: [" POSE "]\n", "waypoints", "task.kind", "missing"},
    {"fixed-two", "task:\n  kind: fixed-pose\n  waypoints:\n    - " POSE "\n    - " POSE "\n", "    - ",
     "task.waypoints", "exactly 1 waypoint"},
    {"line-one", "task:\n  kind: linear-path\n  waypoints:\n    - " POSE "\n", "    - ", "task.waypoints",
     "exactly 2 waypoints"},
    {"no-waypoints", "task:\n  kind: waypoints\n  waypoints: []\n", "waypoints:", "task.waypoints",
     "1 to 32 waypoints"},
    {"waypoints-not-list", "task:\n  kind: waypoints\n  waypoints: 3\n", "waypoints:", "task.waypoints",
     "must be a list"},
    {"cyclic-type", "task:\n  kind: fixed-pose\n  cyclic: sometimes\n  waypoints: [" POSE "]\n", "sometimes",
     "task.cyclic", "true or false"},
    {"waypoint-key",
     "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [0.5, 0, 0.5], rpy: [0, 0, 0], "
     "pause: 1}\n",
     "pause", "task.waypoints[0].pause", "unknown key"},
    {"position-size", "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [0.5, 0], rpy: [0, 0, 0]}\n",
     "position", "task.waypoints[0].position", "must have 3 numbers"},
    {"position-far",
     "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [50, 0, 0], rpy: [0, 0, 0]}\n", "position",
     "task.waypoints[0].position", "more than 5 m"},
    {"position-nan",
     "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [.nan, 0, 0], rpy: [0, 0, 0]}\n", "position",
     "task.waypoints[0].position[0]", "not a finite number"},
    {"no-orientation", "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [0.5, 0, 0.5]}\n",
     "position", "task.waypoints[0]", "exactly one of 'rpy' and 'quaternion'"},
    {"both-orientations",
     "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [0.5, 0, 0.5], rpy: [0, 0, 0], quaternion: "
     "[1, 0, "
     "0, 0]}\n",
     "position", "task.waypoints[0]", "exactly one of"},
    {"quaternion-norm",
     "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [0.5, 0, 0.5], quaternion: [1, 1, 0, 0]}\n",
     "quaternion", "task.waypoints[0].quaternion", "unit quaternion"},
    {"quaternion-size",
     "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [0.5, 0, 0.5], quaternion: [1, 0, 0]}\n",
     "quaternion", "task.waypoints[0].quaternion", "must have 4 numbers"},
    {"rpy-type",
     "task:\n  kind: fixed-pose\n  waypoints:\n    - {position: [0.5, 0, 0.5], rpy: [0, up, 0]}\n", "rpy",
     "task.waypoints[0].rpy[1]", "not a finite number"},
    {"negative-dwell",
     "task:\n  kind: waypoints\n  waypoints:\n    - " POSE
     "\n    - {position: [0.5, 0.1, 0.5], rpy: [0, 3.14, 0], "
     "dwell: -1}\n",
     "dwell", "task.waypoints[1].dwell", "out of range"},
    {"zero-speed", "task:\n  kind: fixed-pose\n  limits: {linear_speed: 0}\n  waypoints: [" POSE "]\n",
     "limits", "task.limits.linear_speed", "> 0"},
    {"limits-key", "task:\n  kind: fixed-pose\n  limits:\n    jerk: 3\n  waypoints: [" POSE "]\n", "jerk",
     "task.limits.jerk", "unknown key"},
    {"task-not-map", "task: [1, 2]\n", "task", "task", "must be a map"},
};

INSTANTIATE_TEST_SUITE_P(All, TaskConfigErrors, ::testing::ValuesIn(kBadTasks),
                         [](const ::testing::TestParamInfo<BadTask>& param_info) {
                           return testing::identifier(param_info.param.name);
                         });

TEST(TaskConfig, TooManyWaypoints) {
  std::string text = "task:\n  kind: waypoints\n  waypoints:\n";
  for (int i = 0; i <= control::kMaxWaypoints; ++i) text += "    - " POSE "\n";
  const std::string file = write_yaml("too-many.yaml", text);
  const std::string message = config_error_of([&] { load_task_spec(file); });
  EXPECT_EQ(message.rfind(file + ":4: task.waypoints: ", 0), 0u) << message;
  EXPECT_NE(message.find("got 33"), std::string::npos) << message;
}

TEST(TaskConfig, MissingFileIsAConfigError) {
  const std::string message = config_error_of([] { load_task_spec("/nonexistent/scenario.yaml"); });
  EXPECT_NE(message.find("/nonexistent/scenario.yaml"), std::string::npos) << message;
}

}  // namespace
}  // namespace cellguard::config
