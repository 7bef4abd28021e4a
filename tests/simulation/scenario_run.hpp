#pragma once

// Runs a scenario of config/scenarios/ in closed loop once per test binary and keeps every cycle's
// figures, so that several acceptance tests can look at the same run.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "control/cycle.hpp"
#include "control/safety_controller.hpp"

namespace cellguard::test {

struct CycleRow {
  double t = 0.0;
  control::DangerLevel level = control::DangerLevel::kLow;
  control::TaskPhase phase = control::TaskPhase::kApproach;
  control::OverrideReason override_reason = control::OverrideReason::kNone;
  double m = 1.0;
  double f = 1.0;
  double cdf_n = 0.0;
  double e_pos = 0.0;
  double e_ori = 0.0;
  std::uint8_t limit_reasons = 0;  // control::LimitReason bits
  double min_sep = 0.0;
  control::JointVector q_ref = control::JointVector::Zero();
  control::JointVector qd_ref = control::JointVector::Zero();
  control::JointVector q_measured = control::JointVector::Zero();
};

struct ScenarioRun {
  std::string name;
  std::shared_ptr<const control::ControllerConfig> config;
  std::vector<CycleRow> rows;
};

// config/scenarios/<name>.yaml with config/cellguard.yaml, for the scenario's whole duration. Cached.
const ScenarioRun& run_scenario(const std::string& name);

}  // namespace cellguard::test
