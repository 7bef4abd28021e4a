#pragma once
// Synthetic cycle logs for tests: records filled through cyclelog::fill_record from made-up controller
// inputs and outputs, so that tests do not depend on the simulator or the controller.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/cycle.hpp"
#include "drivers/cyclelog/cycle_record_fill.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "drivers/sensing/reading.hpp"

namespace cellguard::cyclelog::testing {

inline constexpr int kSpots = 20;

inline LogHeader synthetic_header(LogSource source = LogSource::kSimulate) {
  LogHeader h;
  h.source = static_cast<std::uint8_t>(source);
  h.start_unix_ns = 1'765'000'000'123'456'789;
  h.start_time_s = 12.5;
  h.period_s = 0.004;
  h.spot_count = kSpots;
  for (int i = 0; i < kSpots; ++i) h.spot_ids.push_back(100 + i);
  h.seed = 42;
  h.delta_th = 11.5;
  h.epsilon = 0.15;
  h.delta_th_f = 7.5;
  h.epsilon_f = 0.25;
  h.build_version.assign("0.1.0");
  h.build_commit.assign("abcdef");
  h.build_compiler.assign("GNU 12.2.0");
  h.build_type.assign("RelWithDebInfo");
  h.build_flags.assign("-O2 -ffp-contract=off");
  h.config_path.assign("config/cellguard.yaml");
  h.config_text.assign("robot:\n  urdf: robots/irb140.urdf\n");
  if (source == LogSource::kSimulate) {
    h.scenario_path.assign("config/scenarios/linear-path.yaml");
    h.scenario_text.assign("people:\n  - path: []\n");
  }
  return h;
}

// Cycle k of a run in which a person approaches and leaves: the danger level walks through low, medium,
// high and stop. Values are deliberately awkward for a text or binary round trip.
inline CycleRecord synthetic_record(std::int64_t k, LogSource source = LogSource::kSimulate) {
  const double t = 12.5 + 0.004 * static_cast<double>(k);
  control::CycleInput in;
  in.time_s = t;
  for (int j = 0; j < control::kNumJoints; ++j) {
    in.q(j) = std::sin(0.01 * static_cast<double>(k) + j) / 3.0;
    in.qd(j) = std::cos(0.02 * static_cast<double>(k) * j) * 1e-3;
  }
  in.robot_state_fresh = (k % 7) != 3;
  in.robot_state_age_s = in.robot_state_fresh ? 0.0 : 0.004;
  in.sensor_sequence = static_cast<std::uint64_t>(k);
  in.sensor_age_s = 0.001 * static_cast<double>(k % 4);
  in.spot_count = kSpots;
  in.consecutive_overruns = static_cast<int>(k % 3);

  sensing::SensingFrame frame;
  frame.scan_number = static_cast<std::uint64_t>(1000 + k);
  frame.time_s = t - 0.001;
  frame.spot_count = kSpots;
  std::array<std::uint16_t, kSpots> counts{};
  for (int i = 0; i < kSpots; ++i) {
    sensing::SpotReading& r = frame.spots[static_cast<std::size_t>(i)];
    counts[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>((k * 37 + i * 211) % 4096);
    r.volts = 0.4 + 0.1 * i + 1e-9 * static_cast<double>(k);
    const int phase = static_cast<int>((k + i) % 5);
    if (phase == 0) {
      r.status = sensing::SpotStatus::kNothingInRange;
      r.reason = sensing::SpotReason::kBeyondMaxRange;
      r.distance_m = 1.5;
    } else if (phase == 1 && i == 3) {
      r.status = sensing::SpotStatus::kFault;
      r.reason = sensing::SpotReason::kOpenWire;
      r.distance_m = std::numeric_limits<double>::quiet_NaN();
    } else {
      r.status = sensing::SpotStatus::kValid;
      r.reason = sensing::SpotReason::kNone;
      r.distance_m = 0.2 + 0.1 / 3.0 * phase + 0.01 * i;
    }
    control::SpotDistance& d = in.spots[static_cast<std::size_t>(i)];
    d.kind = r.status == sensing::SpotStatus::kValid   ? control::ReadingKind::kValid
             : r.status == sensing::SpotStatus::kFault ? control::ReadingKind::kFault
                                                       : control::ReadingKind::kNothingInRange;
    d.distance = r.distance_m;
    d.sigma = 0.005 + 0.02 * r.distance_m / 3.0;
  }

  control::CycleOutput out;
  const int stage = static_cast<int>((k / 10) % 4);
  out.level = static_cast<control::DangerLevel>(stage);
  out.cdf_n = 3.0 * stage + 0.1 / 7.0 * static_cast<double>(k % 10);
  out.cdf_n_spot = stage == 0 ? -1 : static_cast<int>(k % kSpots);
  out.m = stage >= 2 ? 0.5 - 1e-3 * static_cast<double>(k % 10) : 1.0;
  out.f = stage >= 1 ? 0.25 + 1.0 / 3.0 * 1e-3 * static_cast<double>(k % 10) : 1.0;
  for (int j = 0; j < control::kNumJoints; ++j) {
    out.q_ref(j) = in.q(j) + 1e-17 * j + 5e-324;  // includes a subnormal offset
    out.qd_ref(j) = -in.qd(j);
    out.qd_evasion(j) = 0.0 * -1.0;  // negative zero
  }
  out.hold = !in.robot_state_fresh;
  out.detected_points = stage * 2;
  out.phase = stage >= 2 ? control::TaskPhase::kSuspended : control::TaskPhase::kRunning;
  out.task_time_s = 0.004 * static_cast<double>(k) * 0.75;
  out.e_pos = control::Vector3(1e-3, -2e-3, 3e-4) * (stage + 1);
  out.e_ori = control::Vector3(0.01, 0.0, -0.02) * (stage + 1);
  out.x_pos = control::Vector3(0.5, 0.1, 0.7);
  out.x_pos_desired = out.x_pos + out.e_pos;
  if (stage == 3) {
    out.override_reason = control::OverrideReason::kMinimumRange;
    out.override_spot = 5;
  }
  out.limited = (k % 11) == 0 || (k % 17) == 0;
  out.limit_reasons = static_cast<std::uint8_t>(((k % 11) == 0 ? control::kLimitJoints : 0) |
                                                ((k % 17) == 0 ? control::kLimitPresence : 0));

  RawInputs raw;
  raw.cycle = k;
  raw.counts = counts;
  raw.robot_seq = 5000 + k;
  raw.robot_time_s = t - 0.0005;
  raw.robot_status = 0x3;
  raw.min_separation_m = source == LogSource::kSimulate
                             ? (k % 13 == 0 ? std::numeric_limits<double>::infinity() : 0.9 - 0.001 * k)
                             : std::numeric_limits<double>::quiet_NaN();
  // The simulator's truth: every code in turn, the region separations (+inf with nobody in the cell) and
  // an approach speed of either sign; a real log has none.
  std::array<TruthHit, kSpots> truth{};
  for (int i = 0; i < kSpots; ++i) truth[static_cast<std::size_t>(i)] = static_cast<TruthHit>((k + i) % 7);
  // Where a beam meets a person (codes 3 to 6), that point's distance from the robot; NaN elsewhere.
  std::array<double, kSpots> truth_separation{};
  for (int i = 0; i < kSpots; ++i) {
    const auto at = static_cast<std::size_t>(i);
    truth_separation[at] = truth[at] >= TruthHit::kPersonHead
                               ? 0.05 + 0.01 * static_cast<double>(i) + static_cast<double>(k) * 1e-4 / 3.0
                               : std::numeric_limits<double>::quiet_NaN();
  }
  if (source == LogSource::kSimulate) {
    raw.truth = truth;
    raw.truth_separation_m = truth_separation;
    const bool nobody = k % 13 == 0;
    for (std::size_t part = 0; part < kBodyParts; ++part) {
      raw.sep_region[part] = nobody ? std::numeric_limits<double>::infinity()
                                    : 0.9 - 0.001 * static_cast<double>(k) + 0.1 * static_cast<double>(part);
    }
    raw.approach_speed_mps =
        nobody ? std::numeric_limits<double>::quiet_NaN() : 0.25 - 0.01 / 3.0 * static_cast<double>(k % 50);
  }
  raw.compute_ns = source == LogSource::kSimulate ? 0 : 150'000 + k;
  raw.wakeup_latency_ns = source == LogSource::kSimulate ? 0 : 20'000 + k % 100;
  // What the daemon's control thread did outside the step (version 4): a reload at record 25, a reset
  // every 19 records, the link's braking reference every 5.
  raw.config_version = k < 25 ? 1 : 2;
  raw.controller_reset = k % 19 == 0;
  raw.link_reference = k % 5 == 2;
  for (std::size_t j = 0; j < kJoints; ++j) {
    raw.link_q_ref[j] = 0.1 * static_cast<double>(j) - 1.0 / 3.0 * 1e-3 * static_cast<double>(k);
    raw.link_qd_ref[j] = -0.02 * static_cast<double>(j + 1);
  }

  CycleRecord record;
  fill_record(raw, in, out, frame, record);
  return record;
}

inline LogEvent synthetic_event(double t, EventKind kind, const std::string& text) {
  LogEvent e;
  e.t_s = t;
  e.kind = static_cast<std::int32_t>(kind);
  e.value = 7;
  e.spot = 3;
  e.text.assign(text);
  return e;
}

// Writes `records` synthetic cycles (and a session-start event first, an override event at cycle 30)
// to `path`. Throws on any failure: tests need a good file.
inline void write_synthetic_log(const std::string& path, std::int64_t records,
                                LogSource source = LogSource::kSimulate) {
  std::vector<std::uint8_t> buffer(64 * 1024);
  LogWriter writer(buffer);
  if (writer.open(path, synthetic_header(source)) != WriteStatus::kOk) throw std::runtime_error("open");
  writer.write(synthetic_event(12.5, EventKind::kSessionStart, "synthetic run"));
  for (std::int64_t k = 0; k < records; ++k) {
    if (k == 30) writer.write(synthetic_event(12.5 + 0.12, EventKind::kOverrideBegin, "minimum range"));
    if (writer.write(synthetic_record(k, source)) != WriteStatus::kOk) throw std::runtime_error("write");
  }
  if (writer.close() != WriteStatus::kOk) throw std::runtime_error("close");
}

}  // namespace cellguard::cyclelog::testing
