#pragma once

// The whole cell in one thread, cycle by cycle at the control period: the simulated scene and sensors
// produce DAQ counts, the real sensing chain converts and classifies them, the safety controller computes
// the command, and a servo model of the IRC5 (a few cycles of delay plus a first-order lag, the robot's
// speed limits) moves the robot. No clock and no randomness beyond the seed: the same setup gives the same
// cycles, bit for bit.
#include <cstdint>
#include <memory>
#include <optional>

#include "control/cycle.hpp"
#include "control/safety_controller.hpp"
#include "drivers/sensing/reading.hpp"
#include "drivers/simcell/scenario.hpp"
#include "drivers/simcell/simulated_cell.hpp"
#include "tools/sim_controller/servo_model.hpp"
#include "tools/simulation/run_summary.hpp"

namespace cellguard::sensing {
class SpotProcessor;
}

namespace cellguard::sim {

struct ClosedLoopOptions {
  std::uint64_t seed = 1;
  ServoParameters servo;
  // Where the robot stands when the run starts; the controller's approach phase takes it to the task's
  // first pose. Empty: on the task's first pose already (solve_start_pose from default_seed()).
  std::optional<control::JointVector> q_start;
  // The sensor model and the board's noise (simdaq::sensor_params of the configured wiring).
  simcell::SensorParams sensor{};
};

// One cycle, as the log records it. Pointers stay valid until the next step().
struct CycleTrace {
  std::uint64_t cycle = 0;
  double time_s = 0.0;
  const simcell::CellSample* cell = nullptr;
  const sensing::SensingFrame* sensing = nullptr;
  const control::CycleInput* input = nullptr;
  const control::CycleOutput* output = nullptr;
  double min_separation_m = 0.0;     // the simulator's true person-robot distance (+inf without people)
  simcell::ClosestApproach closest;  // what of whom was that near to which part of the robot
};

// The figures of one traced cycle, for RunSummary.
CycleFigures figures_of(const CycleTrace& trace, double period_s) noexcept;

class ClosedLoop {
 public:
  // `config` must outlive the loop. The scenario should already hold the cell's fixtures
  // (simcell::add_fixtures). Throws std::invalid_argument / config::ConfigError on an inconsistent set-up.
  ClosedLoop(const control::ControllerConfig& config, const simcell::Scenario& scenario,
             const ClosedLoopOptions& options = {});
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  // Runs one control period. Does not allocate.
  const CycleTrace& step() noexcept;

  const control::JointVector& q_start() const noexcept { return q_start_; }
  double time_s() const noexcept { return static_cast<double>(cycle_) * period_s_; }
  const control::ControllerState& controller_state() const noexcept { return state_; }
  const ServoModel& servo() const noexcept { return servo_; }

 private:
  static constexpr std::uint64_t kWarmUpScans = 3;
  void warm_up_sensing() noexcept;

  const control::ControllerConfig& config_;
  control::JointVector q_start_;
  double period_s_;
  simcell::SimulatedCell cell_;
  std::unique_ptr<sensing::SpotProcessor> processor_;
  control::SafetyController controller_;
  control::ControllerState state_;
  ServoModel servo_;
  control::KinematicsData kinematics_;
  control::CycleInput input_;
  control::CycleOutput output_;
  CycleTrace trace_;
  std::uint64_t cycle_ = 0;
};

}  // namespace cellguard::sim
