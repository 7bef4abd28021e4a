#pragma once

// What the real-time threads hand each other (daemon/README.md, "Threads"). Trivially copyable values of
// fixed size, passed through handoff::LatestValue (which adds a sequence number and a timestamp).
#include <array>
#include <cstdint>
#include <limits>

#include "control/cycle.hpp"
#include "daemon/runtime/state_path_timing.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/orca/link_quality.hpp"
#include "drivers/orca/link_status.hpp"
#include "drivers/orca/samples.hpp"
#include "drivers/sensing/reading.hpp"

namespace cellguard::runtime {

// How long the link thread waits for the control thread's answer to a state before it brakes on its own.
// The controller expects the answer within its period; the control step takes tens of microseconds. The
// control thread's overrun rule uses the same deadline: an answer after it was not used.
inline constexpr std::int64_t kAnswerDeadlineNs = 1'500'000;

// Sensor thread -> control thread: the converted and classified scan, with its raw codes for the log.
struct SensorSample {
  sensing::SensingFrame frame;
  std::array<std::uint16_t, sensing::kMaxSpots> counts{};
  std::uint32_t count = 0;
  std::int64_t scan_time_ns = 0;                                       // CLOCK_MONOTONIC time the scan began
  double min_separation_m = std::numeric_limits<double>::quiet_NaN();  // simulated cell only
  // The simulated cell's truth of the scan (simcell::CellSample), spot table order; truth_count 0 and NaN
  // for a real DAQ and for a placeholder scan.
  std::array<cyclelog::TruthHit, sensing::kMaxSpots> truth{};
  std::array<double, sensing::kMaxSpots> truth_separation_m{};  // per spot: where its beam meets a person
  std::uint32_t truth_count = 0;
  std::array<double, cyclelog::kBodyParts> sep_region{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double approach_speed_mps = std::numeric_limits<double>::quiet_NaN();
};

// Link thread -> control thread: a fresh robot state of the current session.
struct RobotSample {
  orca::RobotState state;
  std::int32_t session_id = 0;
  std::int64_t received_ns = 0;
  std::uint64_t link_rearms = 0;  // faults acknowledged so far (`cellguard reset`): a change goes in the log
  // The reference the link sent last, when it was not the control thread's answer (the answer was late or
  // said hold, or the link is in a controlled stop: it braked on its own). The control thread takes it over
  // so that its next command continues from where the robot was sent, not from its own older reference.
  bool sent_substituted = false;
  orca::JointVector sent_q_ref{};   // rad
  orca::JointVector sent_qd_ref{};  // rad/s
};

// Control thread -> link thread: the command answering a robot state.
struct CommandSample {
  orca::JointVector q_ref{};
  orca::JointVector qd_ref{};
  bool hold = true;
  std::int32_t answers_seq = 0;  // robot_state.seq this command answers
  std::int32_t session_id = 0;
  std::int64_t woke_ns = 0;  // when the control thread woke for the state (the link's stage timing)
};

// Control thread -> supervisor: the figures `cellguard status` shows, published every few cycles.
struct ControlStatus {
  std::uint64_t cycles = 0;
  double cdf_n = 0.0;
  double m = 1.0;
  double f = 1.0;
  control::DangerLevel level = control::DangerLevel::kStop;
  control::TaskPhase phase = control::TaskPhase::kStopped;
  control::OverrideReason override_reason = control::OverrideReason::kNone;
  int override_spot = -1;          // table position, -1: none
  std::uint8_t limit_reasons = 0;  // control::LimitReason bits: why the reference was slowed
  int cdf_n_spot = -1;             // table position of the spot attaining CDF_n, -1: none
  double e_pos_m = 0.0;
  double e_ori_rad = 0.0;
  bool robot_state_seen = false;
  std::uint64_t config_version = 0;
  std::array<sensing::SpotReading, sensing::kMaxSpots> spots{};
  std::array<control::PointFate, sensing::kMaxSpots> fate{};  // what the cell model made of each reading
  std::array<double, sensing::kMaxSpots> expected_m{};        // its expected range per spot (inf: none)
  std::uint32_t spot_count = 0;
};

// Link thread -> supervisor.
struct LinkStatusSample {
  orca::LinkState state = orca::LinkState::idle;
  orca::LinkFault fault = orca::LinkFault::none;
  std::int32_t session_id = 0;
  orca::LinkCounters counters;
  orca::QualityReport quality;
  std::uint64_t late_answers = 0;   // states the control thread did not answer within the wait (braked)
  std::uint64_t held_answers = 0;   // answers that said hold (braked)
  std::uint64_t send_failures = 0;  // datagrams the socket refused to send
  std::uint64_t peer_filter_failures = 0;  // connect()/disconnect() to follow the session's peer refused
  std::uint32_t rearm_answered = 0;        // the latest reset request the link thread took ...
  orca::RearmOutcome rearm_outcome = orca::RearmOutcome::not_in_fault;  // ... and what became of it
  StatePathTiming path;  // since the start, the states answered on time
};

}  // namespace cellguard::runtime
