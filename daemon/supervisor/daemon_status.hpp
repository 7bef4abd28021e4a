#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

// What `cellguard status` shows: a plain snapshot the supervisor assembles from the real-time threads'
// published values. Enumerations of other layers (danger level, link state, spot status ...) travel as
// their text names, so this model and its JSON do not depend on the control or driver layers.
// Durations are seconds; quantities that are unknown are NaN (null in JSON).
namespace cellguard::supervisor {

enum class DaemonState : std::uint8_t { starting, running, stopping, fault };

const char* to_string(DaemonState state) noexcept;
std::optional<DaemonState> daemon_state_from_string(const std::string& text);

struct SpotHealth {
  int id = 0;
  std::string link;            // the robot link carrying the spot
  int channel = -1;            // DAQ analog input channel
  std::string status;          // sensing::to_string(SpotStatus): "valid", "fault" ...
  std::string reason;          // sensing::to_string(SpotReason): "none", "open wire" ...
  double volts = 0.0;          // filtered voltage; NaN when unknown
  double distance_m = 0.0;     // NaN for a fault
  double age_s = 0.0;          // NaN when unknown (a fault)
  std::string fate = "fault";  // what the cell model made of the reading: person, cell, self, none, fault
  double expected_m = 0.0;     // the range the cell model expects; +inf: nothing within range; NaN: no model
};

// min / mean / max / 99th percentile / median of a duration over the statistics window.
struct DurationStats {
  double min_s = 0.0;
  double mean_s = 0.0;
  double max_s = 0.0;
  double p99_s = 0.0;
  double p50_s = 0.0;  // NaN from an older daemon's document, which did not publish it
};

// The daemon's share of the path from a robot state to the command answering it, by stage, over the
// states answered on time since the start (runtime::StatePathTiming, docs/performance.md).
struct StatePath {
  std::uint64_t count = 0;
  DurationStats receive;     // link thread awake on its socket -> state handed to the control thread
  DurationStats to_control;  // -> the control thread running
  DurationStats step;        // -> its answer published
  DurationStats to_link;     // -> the link thread running again
  DurationStats send;        // -> the command sent
  DurationStats total;       // link thread awake -> command sent
};

// The stages by the names the status JSON and the metrics give them, in the path's order.
struct StatePathStage {
  const char* name;
  DurationStats StatePath::*member;
};
inline constexpr std::array<StatePathStage, 6> kStatePathStages{{
    {"receive", &StatePath::receive},
    {"to_control", &StatePath::to_control},
    {"step", &StatePath::step},
    {"to_link", &StatePath::to_link},
    {"send", &StatePath::send},
    {"total", &StatePath::total},
}};

struct LinkSummary {
  std::string protocol;       // "orca", "egm", "sim" ...
  std::string state;          // orca::to_text(LinkState): idle, monitoring, commanding, fault
  std::string fault;          // orca::to_text(LinkFault): none, comm timeout, bad datagrams
  std::string quality;        // orca::to_text(LinkGrade): poor, fair, good, excellent
  double success_rate = 0.0;  // fresh states over the quality window, 0..1
  double rtt_mean_s = 0.0;    // NaN when no round trip was measured
  std::uint64_t missed_periods = 0;
  std::uint64_t dropped_datagrams = 0;
  // The link thread's own counters.
  std::uint64_t late_answers = 0;          // states the control step did not answer in time (braked)
  std::uint64_t held_answers = 0;          // answers that said hold (braked)
  std::uint64_t send_failures = 0;         // datagrams the socket refused to send
  std::uint64_t peer_filter_failures = 0;  // the kernel refused to pin or release the session's peer
  StatePath path;
};

struct ThreadTiming {
  std::string name;  // sensor, link, control, recorder ...
  std::uint64_t cycles = 0;
  DurationStats wakeup_latency;  // actual wake-up minus the intended one
  DurationStats compute;         // from wake-up to the end of the cycle's work
  std::uint64_t overruns = 0;
  std::uint64_t missed_messages = 0;
  std::uint64_t dropped_records = 0;
  // Switches to Xenomai Cobalt's secondary mode (SIGDEBUG); nullopt where they are not counted (the POSIX
  // platform, threads that are not real-time such as the recorder).
  std::optional<std::uint64_t> mode_switches;
  std::string last_mode_switch;  // reason of the last one: "signal", "syscall", "fault"; "none"; empty: n/a
};

struct DaemonStatus {
  DaemonState state = DaemonState::starting;
  std::string state_detail;  // why a fault or a stop, free text; empty otherwise
  int pid = 0;
  double uptime_s = 0.0;
  std::string version;                      // of the daemon's build
  std::string realtime_platform = "posix";  // "posix" or "xenomai" (rt::realtime_platform_name)

  std::string config_path;
  std::string config_hash;  // fingerprint of every file the configuration was read from

  LinkSummary link;

  std::string danger_level = "low";  // control::to_string(DangerLevel): low, medium, high, stop
  double cdf_n = 0.0;
  int cdf_n_spot = -1;  // id (the spot table's) of the spot attaining cdf_n, -1: none
  double m = 1.0;
  double f = 1.0;
  std::string override_reason = "none";  // control::to_string(OverrideReason)
  int override_spot = -1;                // id of the spot of a spot fault or minimum-range stop, -1: none
  std::string limited;  // why the reference is slowed: "joints", "presence", "joints,presence"; "": not

  std::vector<SpotHealth> spots;
  std::vector<ThreadTiming> threads;
};

// Several lines for a person, ending in a newline.
std::string format_status(const DaemonStatus& status);

// One line for sd_notify STATUS=: state, link and danger.
std::string format_notify_status(const DaemonStatus& status);

}  // namespace cellguard::supervisor
