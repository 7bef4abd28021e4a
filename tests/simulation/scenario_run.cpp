#include "tests/simulation/scenario_run.hpp"

#include "daemon/config/controller_config.hpp"
#include "drivers/simcell/scenario_yaml.hpp"
#include "tools/simulation/closed_loop.hpp"

namespace cellguard::test {

const ScenarioRun& run_scenario(const std::string& name) {
  static std::map<std::string, ScenarioRun> runs;
  if (const auto it = runs.find(name); it != runs.end()) return it->second;

  const std::string root = CELLGUARD_SOURCE_DIR;
  const std::string cell_path = root + "/config/cellguard.yaml";
  const std::string scenario_path = root + "/config/scenarios/" + name + ".yaml";
  auto config = std::make_shared<const control::ControllerConfig>(
      config::load_controller_config(cell_path, scenario_path));
  simcell::Scenario scenario = simcell::load_scenario(scenario_path);
  simcell::add_fixtures(scenario, config->cell.obstacles);

  ScenarioRun run;
  run.name = name;
  run.config = config;
  sim::ClosedLoop loop(*config, scenario);
  const auto cycles = static_cast<std::size_t>(scenario.duration_s / config->params.period_s);
  run.rows.reserve(cycles);
  for (std::size_t i = 0; i < cycles; ++i) {
    const sim::CycleTrace& trace = loop.step();
    const control::CycleOutput& out = *trace.output;
    CycleRow row;
    row.t = trace.time_s;
    row.level = out.level;
    row.phase = out.phase;
    row.override_reason = out.override_reason;
    row.m = out.m;
    row.f = out.f;
    row.cdf_n = out.cdf_n;
    row.e_pos = out.e_pos.norm();
    row.e_ori = out.e_ori.norm();
    row.limit_reasons = out.limit_reasons;
    row.min_sep = trace.min_separation_m;
    row.q_ref = out.q_ref;
    row.qd_ref = out.qd_ref;
    row.q_measured = trace.input->q;
    run.rows.push_back(row);
  }
  return runs.emplace(name, std::move(run)).first->second;
}

}  // namespace cellguard::test
