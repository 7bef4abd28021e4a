#pragma once
// Replay of a cycle log: the safety controller runs again over the recorded inputs of each cycle, in
// order, single-threaded, and every cycle's outputs are compared with the recorded ones. The same build
// with the same inputs and configuration reproduces them bit for bit (control::SafetyController::step is
// a pure function of configuration, input and state).

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/cyclelog/log_samples.hpp"
#include "tools/replay/output_comparison.hpp"

namespace cellguard::control {
struct ControllerConfig;
}

namespace cellguard::replay {

struct Divergence {
  std::int64_t cycle = 0;
  double t_s = 0.0;
  FieldDifference difference;
};

// Seconds at each control::DangerLevel (low, medium, high, stop, waiting).
using LevelSeconds = std::array<double, 5>;

struct ReplaySummary {
  std::uint64_t records = 0;           // records read
  std::uint64_t checked = 0;           // records whose outputs were compared
  std::uint64_t divergent_cycles = 0;  // checked records with at least one differing field
  std::uint64_t reloads_followed = 0;  // reloads replayed through the configuration the log recorded
  std::optional<Divergence> first;     // the first differing field of the first divergent cycle
  std::optional<Divergence> last;      // the first differing field of the last divergent cycle
  std::map<std::string, std::uint64_t> cycles_by_field;  // divergent cycles per field name (no index)
  std::vector<std::string> unchecked;  // what could not be checked, and why (gaps, reloads, ...)
  std::vector<std::string> lacks;      // what an older format's records do not hold (may diverge there)
  LevelSeconds recorded_levels{};
  LevelSeconds replayed_levels{};
  double max_q_ref_change = 0.0;  // rad, largest |q_ref replayed - recorded| over joints and cycles
  double max_m_change = 0.0;
  double max_f_change = 0.0;
  double max_cdf_n_change = 0.0;
};

class LogReplay {
 public:
  // `config` must outlive the replay. `period_s` is the log's control period (for the level times).
  LogReplay(const control::ControllerConfig& config, Match match, double period_s);
  ~LogReplay();
  LogReplay(const LogReplay&) = delete;
  LogReplay& operator=(const LogReplay&) = delete;

  // Replays one record; returns the record with the replayed outputs in place of the recorded ones (the
  // recorded ones when the cycle could not be replayed). Valid until the next call.
  const cyclelog::CycleRecord& replay(const cyclelog::CycleRecord& recorded);

  // An event of the log, in file order. A reload changes the configuration at a cycle the log does not
  // hold: the cycles after it are not checked.
  void event(const cyclelog::LogEvent& event);

  // Nothing is checked from here on; `why` goes into the summary.
  void stop_checking(const std::string& why);

  // The log's format version (log_header.format_version): what an older one lacks goes into the summary.
  void set_format_version(std::int32_t version);

  // Where the configuration of a reload comes from: given the version a record names, the configuration
  // (it must outlive the replay), or nullptr with `why` set. Without a source a reload ends the checking.
  using ConfigSource =
      std::function<const control::ControllerConfig*(std::int64_t version, std::string& why)>;
  void set_config_source(ConfigSource source) { config_source_ = std::move(source); }

  // The differences of the last replayed record (empty when it matched or was not checked).
  [[nodiscard]] const std::vector<FieldDifference>& last_differences() const noexcept { return differences_; }
  // The largest |q_ref replayed - recorded| over the joints of the last record (rad; 0 when not checked).
  [[nodiscard]] double last_q_ref_change() const noexcept { return q_ref_change_; }
  [[nodiscard]] bool checking() const noexcept { return checking_; }
  [[nodiscard]] const ReplaySummary& summary() const noexcept { return summary_; }

 private:
  struct Controller;
  std::unique_ptr<Controller> controller_;
  Match match_;
  double period_s_;
  bool checking_ = true;
  bool warned_no_sigma_ = false;
  std::int64_t last_cycle_ = -1;
  std::int32_t format_version_ = cyclelog::kFormatVersion;
  std::optional<std::int64_t> config_version_;  // the configuration version replayed with
  ConfigSource config_source_;
  std::unique_ptr<cyclelog::CycleRecord> replayed_;
  std::vector<FieldDifference> differences_;
  double q_ref_change_ = 0.0;
  ReplaySummary summary_;
};

}  // namespace cellguard::replay
