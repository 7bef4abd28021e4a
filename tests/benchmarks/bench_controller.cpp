// One SafetyController::step with all 20 spots detecting (valid distances around 0.4 m), against the danger
// field part alone (evaluate_detections for the same readings) measured in the same run. Prints the medians
// and their ratio.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

#include "control/safety_controller.hpp"
#include "daemon/config/cell_config.hpp"

namespace {

using namespace cellguard;
using control::JointVector;

const config::CellConfig& cell_config() {
  static const config::CellConfig config =
      config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
  return config;
}

JointVector sample_q() {
  JointVector q;
  q << 0.2, 0.3, -0.4, 0.3, 0.9, -0.2;
  return q;
}

JointVector sample_qd() {
  JointVector qd;
  qd << 0.3, -0.2, 0.25, 0.4, -0.3, 0.5;
  return qd;
}

struct StepCase {
  control::ControllerConfig config;
  control::CycleInput input;
  control::ControllerState state;  // after a few cycles, so that step() runs its normal path
};

const StepCase& step_case() {
  static const StepCase c = [] {
    StepCase sc;
    sc.config.cell = cell_config().cell;
    sc.config.params.mass << 2.0, 2.0, 2.0, 0.2, 0.2, 0.2;
    sc.config.params.damping << 20.0, 20.0, 20.0, 2.0, 2.0, 2.0;
    control::KinematicsData data;
    control::update_kinematics(sc.config.cell.robot, sample_q(), JointVector::Zero(), data);
    control::TaskSpec spec;
    spec.waypoints[0].pose.position = data.frame[control::kTcpFrame].translation();
    spec.waypoints[0].pose.orientation = control::Quaternion(data.frame[control::kTcpFrame].linear());
    spec.waypoints[0].pose.orientation.normalize();
    spec.count = 1;
    sc.config.task = control::TaskTrajectory(spec);
    control::CycleInput& in = sc.input;
    in.q = sample_q();
    in.qd = sample_qd();
    in.robot_state_fresh = true;
    in.spot_count = static_cast<int>(sc.config.cell.spots.spots.size());
    for (int i = 0; i < in.spot_count; ++i) in.spots[i] = {control::ReadingKind::kValid, 0.38 + 0.002 * i};
    control::SafetyController controller;
    control::CycleOutput out;
    for (int k = 0; k < 5; ++k) {
      in.time_s = 0.004 * k;
      controller.step(sc.config, in, sc.state, out);
    }
    return sc;
  }();
  return c;
}

void BM_ControllerStep(benchmark::State& state) {
  const StepCase& c = step_case();
  control::SafetyController controller;
  control::CycleOutput out;
  int detected = 0;
  for (auto _ : state) {
    control::ControllerState s = c.state;  // the same cycle every time (a copy of ~1 kB)
    controller.step(c.config, c.input, s, out);
    benchmark::DoNotOptimize(out);
    detected = out.detected_points;
  }
  state.counters["detected"] = detected;
  state.counters["cdf_n"] = out.cdf_n;
}

void BM_DetectionsOnly(benchmark::State& state) {
  const StepCase& c = step_case();
  const control::CellModel& cell = c.config.cell;
  control::KinematicsData data;
  control::WireSegments segments;
  control::DetectionResult result;
  control::update_kinematics(cell.robot, c.input.q, c.input.qd, data);
  control::update_wire_segments(cell.wire, data, segments);
  const std::span<const control::SpotDistance> readings(c.input.spots.data(),
                                                        static_cast<std::size_t>(c.input.spot_count));
  for (auto _ : state) {
    control::evaluate_detections(cell, data, segments, readings, result);
    benchmark::DoNotOptimize(result);
  }
  state.counters["detected"] = result.count;
}

// The prioritised CLIK alone (three 6x6 SVDs): the controller's own largest cost after the field.
void BM_ClikOnly(benchmark::State& state) {
  const StepCase& c = step_case();
  control::KinematicsData data;
  control::update_kinematics(c.config.cell.robot, c.input.q, JointVector::Zero(), data);
  control::ClikInput input;
  input.jacobian = control::frame_jacobian(data, control::kTcpFrame);
  input.error.setConstant(1e-3);
  input.evasion.setConstant(0.1);
  input.f = 0.5;
  control::PrioritizedClik clik;
  control::ClikOutput out;
  for (auto _ : state) {
    clik.compute(control::ClikParams{}, input, out);
    benchmark::DoNotOptimize(out);
  }
}

BENCHMARK(BM_ControllerStep)->Repetitions(7)->ReportAggregatesOnly(true);
BENCHMARK(BM_DetectionsOnly)->Repetitions(7)->ReportAggregatesOnly(true);
BENCHMARK(BM_ClikOnly)->Repetitions(7)->ReportAggregatesOnly(true);

class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.aggregate_name == "median") medians_[run.run_name.function_name] = run.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double median(const std::string& name) const {
    const auto it = medians_.find(name);
    return it == medians_.end() ? 0.0 : it->second;
  }

 private:
  std::map<std::string, double> medians_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double step = reporter.median("BM_ControllerStep");
  const double detections = reporter.median("BM_DetectionsOnly");
  const double clik = reporter.median("BM_ClikOnly");
  std::printf("\nmedians: step() %.1f us, evaluate_detections alone %.1f us (20 spots detecting)\n",
              step / 1000.0, detections / 1000.0);
  if (detections > 0) std::printf("ratio step / detections: %.2f\n", step / detections);
  std::printf("of which the prioritised CLIK: %.1f us\n", clik / 1000.0);
  if (step > 0) std::printf("step: %.1f us median (target <= 50 us)\n", step / 1000.0);
  benchmark::Shutdown();
  return 0;
}
