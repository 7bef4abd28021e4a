// The closed-loop simulation behind `cellguard simulate`: one 4 ms cycle of the whole cell (scene and ray
// casting, sensor model, sensing chain, safety controller, servo model) and the same cycle with its log
// record encoded, against the controller step alone measured in the same run. Prints the real-time factor
// (the issue asks for at least 100x).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "daemon/config/controller_config.hpp"
#include "drivers/cyclelog/cycle_record_fill.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "drivers/simcell/scenario_yaml.hpp"
#include "tools/simulation/closed_loop.hpp"

namespace {

using namespace cellguard;

struct Setup {
  control::ControllerConfig config;
  simcell::Scenario scenario;
};

const Setup& setup() {
  static const Setup s = [] {
    const std::string root = CELLGUARD_SOURCE_DIR;
    const std::string scenario_path = root + "/config/scenarios/pick-and-place.yaml";
    Setup out{config::load_controller_config(root + "/config/cellguard.yaml", scenario_path),
              simcell::load_scenario(scenario_path)};
    simcell::add_fixtures(out.scenario, out.config.cell.obstacles);
    return out;
  }();
  return s;
}

// A whole scenario pass, cycle by cycle: people come and go, so the cost varies along the run.
void BM_ClosedLoopCycle(benchmark::State& state) {
  auto loop = std::make_unique<sim::ClosedLoop>(setup().config, setup().scenario);
  const auto cycles_per_pass = static_cast<std::uint64_t>(setup().scenario.duration_s / 0.004);
  std::uint64_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(loop->step());
    if (++n == cycles_per_pass) {
      state.PauseTiming();
      loop = std::make_unique<sim::ClosedLoop>(setup().config, setup().scenario);
      n = 0;
      state.ResumeTiming();
    }
  }
  state.counters["x_real_time"] = benchmark::Counter(0.004, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ClosedLoopCycle)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// The same, with the log record filled and encoded into a writer on /dev/null, as `cellguard simulate` does.
void BM_ClosedLoopCycleWithLog(benchmark::State& state) {
  auto loop = std::make_unique<sim::ClosedLoop>(setup().config, setup().scenario);
  std::vector<std::uint8_t> buffer(1 << 20);
  cyclelog::LogWriter writer(buffer);
  auto header = std::make_unique<cyclelog::LogHeader>();
  (void)writer.open("/dev/null", *header);
  auto record = std::make_unique<cyclelog::CycleRecord>();
  const auto cycles_per_pass = static_cast<std::uint64_t>(setup().scenario.duration_s / 0.004);
  std::uint64_t n = 0;
  for (auto _ : state) {
    const sim::CycleTrace& trace = loop->step();
    cyclelog::RawInputs raw;
    raw.cycle = static_cast<std::int64_t>(trace.cycle);
    raw.counts = {trace.cell->counts.data(), trace.cell->count};
    raw.min_separation_m = trace.min_separation_m;
    raw.truth = {trace.cell->truth.data(), trace.cell->count};
    raw.sep_region = trace.cell->separation_by_region;
    raw.approach_speed_mps = trace.cell->approach_speed_mps;
    cyclelog::fill_record(raw, *trace.input, *trace.output, *trace.sensing, *record);
    benchmark::DoNotOptimize(writer.write(*record));
    if (++n == cycles_per_pass) {
      state.PauseTiming();
      loop = std::make_unique<sim::ClosedLoop>(setup().config, setup().scenario);
      n = 0;
      state.ResumeTiming();
    }
  }
  state.counters["x_real_time"] = benchmark::Counter(0.004, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ClosedLoopCycleWithLog)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// Baseline: the controller step alone on the inputs of a recorded pass.
void BM_ControllerStepOnRecordedInputs(benchmark::State& state) {
  std::vector<control::CycleInput> inputs;
  {
    sim::ClosedLoop loop(setup().config, setup().scenario);
    const auto cycles = static_cast<std::size_t>(setup().scenario.duration_s / 0.004);
    inputs.reserve(cycles);
    for (std::size_t i = 0; i < cycles; ++i) inputs.push_back(*loop.step().input);
  }
  control::SafetyController controller;
  control::ControllerState controller_state;
  control::CycleOutput output;
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == 0) control::SafetyController::reset(controller_state, inputs[0].q);
    controller.step(setup().config, inputs[i], controller_state, output);
    benchmark::DoNotOptimize(output);
    i = (i + 1) % inputs.size();
  }
}
BENCHMARK(BM_ControllerStepOnRecordedInputs)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf(
      "x_real_time: 4 ms of simulated time per cycle over the cycle's cost (the issue asks >= 100)\n");
  return 0;
}
