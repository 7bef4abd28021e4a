#include "tools/simulation/closed_loop.hpp"

#include "daemon/config/sensing_setup.hpp"
#include "drivers/orca/joint_conversion.hpp"
#include "drivers/sensing/spot_distances.hpp"
#include "drivers/sensing/spot_processor.hpp"
#include "tools/simulation/start_pose.hpp"

namespace cellguard::sim {

ClosedLoop::ClosedLoop(const control::ControllerConfig& config, const simcell::Scenario& scenario,
                       const ClosedLoopOptions& options)
    : config_(config),
      q_start_(options.q_start ? *options.q_start : solve_start_pose(config, default_seed()).q),
      period_s_(config.params.period_s),
      cell_(scenario, config.cell.spots, config.cell.robot, options.seed, options.sensor),
      processor_(config::make_spot_processor(config.cell)),
      servo_(
          [&] {
            ServoParameters servo = options.servo;
            servo.period_s = config.params.period_s;
            return servo;
          }(),
          orca::to_wire(q_start_)) {
  control::SafetyController::reset(state_, q_start_);
  warm_up_sensing();
  trace_.cell = &cell_.last();
  trace_.sensing = &processor_->frame();
  trace_.input = &input_;
  trace_.output = &output_;
}

ClosedLoop::~ClosedLoop() = default;

// The sensor thread of the daemon runs before the control loop starts, so the median filter is full by
// the first cycle; here the scans before t = 0 do the same.
void ClosedLoop::warm_up_sensing() noexcept {
  control::update_kinematics(config_.cell.robot, q_start_, control::JointVector::Zero(), kinematics_);
  for (std::uint64_t i = 0; i < kWarmUpScans; ++i) {
    const double t = -static_cast<double>(kWarmUpScans - i) * period_s_;
    const simcell::CellSample& sample = cell_.step(t, kinematics_);
    processor_->process_counts(i, t, {sample.counts.data(), sample.count});
  }
}

const CycleTrace& ClosedLoop::step() noexcept {
  const double t = time_s();

  // The robot as the controller reports it at the start of the cycle.
  input_.time_s = t;
  input_.q = orca::to_control(servo_.q());
  input_.qd = orca::to_control(servo_.qd());
  input_.robot_state_fresh = true;
  input_.robot_state_age_s = 0.0;

  // The scene seen by the spots at that pose, through the real conversion chain.
  control::update_kinematics(config_.cell.robot, input_.q, input_.qd, kinematics_);
  const simcell::CellSample& sample = cell_.step(t, kinematics_);
  const sensing::SensingFrame& frame =
      processor_->process_counts(cycle_ + kWarmUpScans, t, {sample.counts.data(), sample.count});
  input_.sensor_sequence = frame.scan_number;
  input_.sensor_age_s = 0.0;
  input_.spot_count = sensing::to_spot_distances(frame, input_.spots);
  input_.consecutive_overruns = 0;

  controller_.step(config_, input_, state_, output_);

  // The command reaches the servo (a hold repeats the kept reference).
  servo_.step(orca::to_wire(output_.q_ref));

  trace_.cycle = cycle_;
  trace_.time_s = t;
  trace_.closest = cell_.closest_approach();
  trace_.min_separation_m = trace_.closest.distance_m;
  ++cycle_;
  return trace_;
}

CycleFigures figures_of(const CycleTrace& trace, double period_s) noexcept {
  const control::CycleOutput& out = *trace.output;
  CycleFigures figures;
  figures.period_s = period_s;
  figures.level = out.level;
  figures.phase = out.phase;
  figures.e_pos_m = out.e_pos.norm();
  figures.e_ori_rad = out.e_ori.norm();
  figures.min_separation_m = trace.min_separation_m;
  figures.task_time_s = out.task_time_s;
  figures.override_reason = out.override_reason;
  figures.limited = out.limited;
  return figures;
}

}  // namespace cellguard::sim
