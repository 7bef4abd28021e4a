// One SafetyController::step with 0, 5 and 20 spots detecting (valid distances around 0.4 m; the others
// read nothing in range), against the detection part alone (evaluate_detections for the same readings) and
// the prioritised CLIK alone, measured in the same run. Prints the medians, the 99th percentile of single
// steps and the ratios.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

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

// The first `detecting` spots read a person at about 0.4 m, the others nothing in range.
StepCase make_step_case(int detecting) {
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
  for (int i = 0; i < in.spot_count; ++i) {
    in.spots[i] = i < detecting ? control::SpotDistance{control::ReadingKind::kValid, 0.38 + 0.002 * i}
                                : control::SpotDistance{control::ReadingKind::kNothingInRange, 0.0};
  }
  control::SafetyController controller;
  control::CycleOutput out;
  for (int k = 0; k < 5; ++k) {
    in.time_s = 0.004 * k;
    controller.step(sc.config, in, sc.state, out);
  }
  return sc;
}

const StepCase& step_case(int detecting) {
  static const std::map<int, StepCase> cases = [] {
    std::map<int, StepCase> m;
    for (int n : {0, 5, 20}) m.emplace(n, make_step_case(n));
    return m;
  }();
  return cases.at(detecting);
}

// Each step is also timed on its own for the 99th percentile (the clock reads add ~50 ns to each sample).
void BM_ControllerStep(benchmark::State& state) {
  const StepCase& c = step_case(static_cast<int>(state.range(0)));
  control::SafetyController controller;
  control::CycleOutput out;
  std::vector<double> samples_ns;
  samples_ns.reserve(1 << 20);
  int detected = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    control::ControllerState s = c.state;  // the same cycle every time (a copy of about 40 kB, timed too)
    controller.step(c.config, c.input, s, out);
    benchmark::DoNotOptimize(out);
    const auto stop = std::chrono::steady_clock::now();
    if (samples_ns.size() < samples_ns.capacity())
      samples_ns.push_back(std::chrono::duration<double, std::nano>(stop - start).count());
    detected = out.detected_points;
  }
  if (!samples_ns.empty()) {
    const std::size_t p99 = samples_ns.size() * 99 / 100;
    std::nth_element(samples_ns.begin(), samples_ns.begin() + static_cast<std::ptrdiff_t>(p99),
                     samples_ns.end());
    state.counters["p99_us"] = samples_ns[p99] / 1000.0;
  }
  state.counters["detected"] = detected;
  state.counters["cdf_n"] = out.cdf_n;
}

void BM_DetectionsOnly(benchmark::State& state) {
  const StepCase& c = step_case(20);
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

// The prioritised CLIK alone (three damped pseudo-inverses).
void BM_ClikOnly(benchmark::State& state) {
  const StepCase& c = step_case(20);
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

BENCHMARK(BM_ControllerStep)->Arg(0)->Arg(5)->Arg(20)->Repetitions(7)->ReportAggregatesOnly(true);
BENCHMARK(BM_DetectionsOnly)->Repetitions(7)->ReportAggregatesOnly(true);
BENCHMARK(BM_ClikOnly)->Repetitions(7)->ReportAggregatesOnly(true);

class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.aggregate_name != "median") continue;
      const std::string name =
          run.run_name.function_name + (run.run_name.args.empty() ? "" : "/" + run.run_name.args);
      medians_[name] = run.GetAdjustedRealTime();
      const auto p99 = run.counters.find("p99_us");
      if (p99 != run.counters.end()) p99_us_[name] = p99->second;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double median(const std::string& name) const {
    const auto it = medians_.find(name);
    return it == medians_.end() ? 0.0 : it->second;
  }
  double p99_us(const std::string& name) const {
    const auto it = p99_us_.find(name);
    return it == p99_us_.end() ? 0.0 : it->second;
  }

 private:
  std::map<std::string, double> medians_;
  std::map<std::string, double> p99_us_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double step = reporter.median("BM_ControllerStep/20");
  const double detections = reporter.median("BM_DetectionsOnly");
  const double clik = reporter.median("BM_ClikOnly");
  std::printf("\nstep() by spots detecting (median / p99 of single steps):");
  for (const char* n : {"0", "5", "20"}) {
    const std::string name = std::string("BM_ControllerStep/") + n;
    std::printf(" %s: %.1f / %.1f us;", n, reporter.median(name) / 1000.0, reporter.p99_us(name));
  }
  std::printf("\nmedians: step() %.1f us, evaluate_detections alone %.1f us (20 spots detecting)\n",
              step / 1000.0, detections / 1000.0);
  if (detections > 0) std::printf("ratio step / detections: %.2f\n", step / detections);
  std::printf("of which the prioritised CLIK: %.1f us\n", clik / 1000.0);
  if (step > 0) std::printf("step: %.1f us median (target <= 25 us)\n", step / 1000.0);
  benchmark::Shutdown();
  return 0;
}
