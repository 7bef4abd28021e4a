#pragma once

#include <string>
#include <utility>

#include "control/safety_controller.hpp"
#include "daemon/config/cell_config.hpp"

// Shared set-up of the controller tests: the cell of config/cellguard.yaml, controller parameters and the
// task set in code (independent of the YAML parsing of those), and inputs that inject danger through valid
// spot readings.
namespace cellguard::control::testing {

inline const config::CellConfig& cell_config() {
  static const config::CellConfig config =
      config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
  return config;
}

// A comfortable working pose of the IRB 140 (elbow up, wrist bent, away from all limits).
inline JointVector working_pose() {
  JointVector q;
  q << 0.2, 0.3, -0.4, 0.3, 0.9, -0.2;
  return q;
}

inline TaskPose tcp_pose_at(const JointVector& q) {
  KinematicsData data;
  update_kinematics(cell_config().cell.robot, q, JointVector::Zero(), data);
  TaskPose pose;
  pose.position = data.frame[kTcpFrame].translation();
  pose.orientation = Quaternion(data.frame[kTcpFrame].linear()).normalized();
  return pose;
}

inline TaskTrajectory fixed_task(const TaskPose& pose) {
  TaskSpec spec;
  spec.kind = TaskKind::kFixedPose;
  spec.waypoints[0].pose = pose;
  spec.count = 1;
  return TaskTrajectory(spec);
}

// Back and forth between two poses.
inline TaskTrajectory linear_task(const TaskPose& a, const TaskPose& b, const MotionLimits& limits = {}) {
  TaskSpec spec;
  spec.kind = TaskKind::kLinearPath;
  spec.waypoints[0].pose = a;
  spec.waypoints[1].pose = b;
  spec.count = 2;
  spec.cyclic = true;
  spec.limits = limits;
  return TaskTrajectory(spec);
}

inline ControllerConfig make_config(const TaskTrajectory& task, const ControllerParams& params = {}) {
  ControllerConfig config;
  config.cell = cell_config().cell;
  config.params = params;
  config.task = task;
  return config;
}

// A cycle with a fresh robot state and a fresh sensor frame in which no spot sees anything.
inline CycleInput quiet_input(const ControllerConfig& config, double time_s, const JointVector& q,
                              const JointVector& qd = JointVector::Zero()) {
  CycleInput input;
  input.time_s = time_s;
  input.q = q;
  input.qd = qd;
  input.robot_state_fresh = true;
  input.robot_state_age_s = 0.0;
  input.sensor_age_s = 0.0;
  input.spot_count = static_cast<int>(config.cell.spots.spots.size());
  for (int i = 0; i < input.spot_count; ++i) input.spots[i] = {ReadingKind::kNothingInRange, 0.0};
  return input;
}

inline void see(CycleInput& input, int spot, double distance) {
  input.spots[spot] = {ReadingKind::kValid, distance};
}

}  // namespace cellguard::control::testing

namespace cellguard::control::testing {

// Parameters for the tests: the recommended evasion dynamics (see the report of the controller part).
inline ControllerParams test_params() {
  ControllerParams params;
  params.mass << 2.0, 2.0, 2.0, 0.2, 0.2, 0.2;
  params.damping << 20.0, 20.0, 20.0, 2.0, 2.0, 2.0;
  return params;
}

// Closed loop with a perfect robot: the measured state of the next cycle is the reference of this one.
struct Loop {
  explicit Loop(ControllerConfig c, const JointVector& q0) : config(std::move(c)), q(q0) {}

  CycleInput input() const { return quiet_input(config, time_s, q, qd); }

  const CycleOutput& step(const CycleInput& in) {
    controller.step(config, in, state, output);
    if (!output.hold) {
      q = output.q_ref;
      qd = output.qd_ref;
    }
    time_s += config.params.period_s;
    return output;
  }
  const CycleOutput& step() { return step(input()); }

  ControllerConfig config;
  SafetyController controller;
  ControllerState state;
  CycleOutput output;
  JointVector q;
  JointVector qd = JointVector::Zero();
  double time_s = 0.0;
};

}  // namespace cellguard::control::testing
