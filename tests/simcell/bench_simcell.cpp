// Ray casting of the 20 spots against two people and a table (target: well under 10 us), and a whole
// SimulatedCell::step (people moved, rays cast, sensors sampled).

#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "control/kinematics.hpp"
#include "daemon/config/cell_config.hpp"
#include "drivers/simcell/sharp_curve.hpp"
#include "drivers/simcell/simulated_cell.hpp"

namespace cellguard::simcell {
namespace {

struct BenchCell {
  config::CellConfig config =
      config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
  control::KinematicsData kinematics;
  std::unique_ptr<SimulatedCell> cell;

  BenchCell() {
    Scenario scenario;
    // Two people close to the arm from both sides (many rays hit them) and one table.
    for (const auto& [name, xy] :
         {std::pair{"left", Eigen::Vector2d(0.1, 0.75)}, std::pair{"right", Eigen::Vector2d(0.2, -0.8)}}) {
      PersonSpec person;
      person.name = name;
      person.facing = Facing::kRobot;
      person.path.waypoints = {{xy, 0.0, 0.0}};
      person.reaches.push_back({Arm::kRight, 0.0, 1e9, 0.5, Vector3(0.3, 0.0, 0.8)});
      scenario.people.push_back(person);
    }
    for (const control::ConvexPolytope& obstacle : config.cell.obstacles) {
      if (obstacle.name == "pick_table") {
        scenario.objects.push_back({obstacle.name, hull_from_polytope(obstacle)});
      }
    }
    control::JointVector q;
    q << 0.3, 0.4, -0.3, 0.5, 0.6, 0.0;
    control::update_kinematics(config.cell.robot, q, control::JointVector::Zero(), kinematics);
    cell = std::make_unique<SimulatedCell>(scenario, config.cell.spots, config.cell.robot, 1);
    cell->step(1.0, kinematics);  // people placed
  }
};

void BM_CastTwentySpots(benchmark::State& state) {
  BenchCell bench;
  const auto& spots = bench.config.cell.spots.spots;
  int hits = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < spots.size(); ++i) {
      const Ray ray{control::spot_origin(bench.kinematics, spots[i]),
                    control::spot_direction(bench.kinematics, spots[i])};
      const RayHit hit = bench.cell->cast(ray, bench.cell->host_capsules(i), kSharpMaxRange);
      hits += hit.kind != HitKind::kNone;
    }
    benchmark::DoNotOptimize(hits);
  }
  state.counters["hits_per_scan"] = static_cast<double>(hits) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_CastTwentySpots)->Unit(benchmark::kMicrosecond);

void BM_Step(benchmark::State& state) {
  BenchCell bench;
  double t = 1.0;
  for (auto _ : state) {
    t += 0.004;
    benchmark::DoNotOptimize(bench.cell->step(t, bench.kinematics).counts[0]);
  }
}
BENCHMARK(BM_Step)->Unit(benchmark::kMicrosecond);

void BM_TrueMinSeparation(benchmark::State& state) {
  BenchCell bench;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bench.cell->true_min_separation());
  }
}
BENCHMARK(BM_TrueMinSeparation)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cellguard::simcell
