#include "tools/replay/log_replay.hpp"

#include <algorithm>
#include <cmath>

#include "control/safety_controller.hpp"
#include "drivers/cyclelog/cycle_record_fill.hpp"
#include "tools/replay/record_input.hpp"

namespace cellguard::replay {
namespace {

std::string base_name(const std::string& field) { return field.substr(0, field.find('[')); }

void add_level(LevelSeconds& levels, std::uint8_t level, double period_s) {
  if (level < levels.size()) levels[level] += period_s;
}

}  // namespace

struct LogReplay::Controller {
  explicit Controller(const control::ControllerConfig& c) : config(&c) {}
  const control::ControllerConfig* config;
  control::SafetyController controller;
  control::ControllerState state;
  control::CycleInput input;
  control::CycleOutput output;
};

LogReplay::LogReplay(const control::ControllerConfig& config, Match match, double period_s)
    : controller_(std::make_unique<Controller>(config)),
      match_(match),
      period_s_(period_s),
      replayed_(std::make_unique<cyclelog::CycleRecord>()) {}

LogReplay::~LogReplay() = default;

void LogReplay::stop_checking(const std::string& why) {
  if (checking_) summary_.unchecked.push_back(why);
  checking_ = false;
}

void LogReplay::set_format_version(std::int32_t version) {
  format_version_ = version;
  if (version < 4) {
    summary_.lacks.push_back(
        "the records of format version " + std::to_string(version) +
        " do not say what the daemon's control thread did to the controller outside its step (a reset at a "
        "new session, the link's braking reference it continued from, the configuration version): cycles "
        "after a link fault, a late answer or a reload may diverge");
  }
}

void LogReplay::event(const cyclelog::LogEvent& event) {
  // From format version 4 on every record names its configuration version, which says exactly where a
  // reload took effect (see replay()).
  if (format_version_ < 4 && event.kind == static_cast<std::int32_t>(cyclelog::EventKind::kReloadApplied)) {
    stop_checking("a reload (" + std::string(event.text.view()) +
                  ") was applied at t = " + std::to_string(event.t_s) +
                  " s: the log does not hold the new configuration, so the cycles after it are not checked");
  }
}

const cyclelog::CycleRecord& LogReplay::replay(const cyclelog::CycleRecord& recorded) {
  ++summary_.records;
  differences_.clear();
  q_ref_change_ = 0.0;
  *replayed_ = recorded;
  if (last_cycle_ >= 0 && recorded.cycle != last_cycle_ + 1 && checking_) {
    stop_checking("records " + std::to_string(last_cycle_ + 1) + " to " + std::to_string(recorded.cycle - 1) +
                  " are missing (dropped): the controller's state after the gap is not in the log");
  }
  last_cycle_ = recorded.cycle;
  if (!config_version_) config_version_ = recorded.config_version;
  if (recorded.config_version != *config_version_ && checking_) {
    // A reload took effect at this cycle: on through the configuration the log recorded for it.
    std::string why = "the log does not hold the new configuration";
    const control::ControllerConfig* reloaded =
        config_source_ ? config_source_(recorded.config_version, why) : nullptr;
    if (reloaded != nullptr) {
      controller_->config = reloaded;
      config_version_ = recorded.config_version;
      ++summary_.reloads_followed;
    } else {
      stop_checking("configuration version " + std::to_string(recorded.config_version) +
                    " (a reload) took effect at cycle " + std::to_string(recorded.cycle) +
                    ", t = " + std::to_string(recorded.t_s) + " s: " + why +
                    ", so the cycles from it on are not checked");
    }
  }
  add_level(summary_.recorded_levels, recorded.level, period_s_);
  if (!checking_) {
    add_level(summary_.replayed_levels, recorded.level, period_s_);
    return *replayed_;
  }

  Controller& c = *controller_;
  const bool exact_input = input_of(recorded, c.input);
  if (!exact_input && !warned_no_sigma_) {
    warned_no_sigma_ = true;
    summary_.unchecked.push_back(
        "the records hold no spot_sigma_m (format version 1): the cell model runs with sigma 0, so the "
        "fates and everything after them may differ");
  }
  // What the daemon's control thread did before the step (format version 4): a reset at the measured pose
  // (a new session). The link's own reference, which the step continues from, is part of the input.
  if (recorded.controller_reset) control::SafetyController::reset(c.state, c.input.q);
  if (before_first_robot_state(recorded) && !c.state.initialised) {
    c.output = output_without_robot_state();
  } else {
    c.controller.step(*c.config, c.input, c.state, c.output);
  }
  cyclelog::fill_outputs(c.output, static_cast<std::size_t>(c.input.spot_count), *replayed_);

  ++summary_.checked;
  add_level(summary_.replayed_levels, replayed_->level, period_s_);
  for (std::size_t j = 0; j < cyclelog::kJoints; ++j) {
    q_ref_change_ = std::max(q_ref_change_, std::fabs(replayed_->q_ref[j] - recorded.q_ref[j]));
  }
  summary_.max_q_ref_change = std::max(summary_.max_q_ref_change, q_ref_change_);
  summary_.max_m_change = std::max(summary_.max_m_change, std::fabs(replayed_->m - recorded.m));
  summary_.max_f_change = std::max(summary_.max_f_change, std::fabs(replayed_->f - recorded.f));
  summary_.max_cdf_n_change =
      std::max(summary_.max_cdf_n_change, std::fabs(replayed_->cdf_n - recorded.cdf_n));

  differences_ = compare_outputs(recorded, *replayed_, match_);
  if (!differences_.empty()) {
    ++summary_.divergent_cycles;
    const Divergence divergence{recorded.cycle, recorded.t_s, differences_.front()};
    if (!summary_.first) summary_.first = divergence;
    summary_.last = divergence;
    std::string previous;
    for (const FieldDifference& d : differences_) {
      const std::string name = base_name(d.field);
      if (name != previous) ++summary_.cycles_by_field[name];
      previous = name;
    }
  }
  return *replayed_;
}

}  // namespace cellguard::replay
