#pragma once
// Filling a CycleRecord from what the control thread has at the end of a cycle. Allocation-free and
// noexcept: it runs on the real-time thread before the record goes into the recorder's ring.

#include <array>
#include <cstdint>
#include <limits>
#include <span>

#include "control/cycle.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/sensing/reading.hpp"

namespace cellguard::cyclelog {

// The inputs that neither control::CycleInput nor the sensing frame carries.
struct RawInputs {
  std::int64_t cycle = 0;
  std::span<const std::uint16_t> counts;  // the scan's raw ADC codes, table order; empty when unknown
  std::int64_t robot_seq = 0;
  double robot_time_s = 0.0;
  std::int32_t robot_status = 0;
  double min_separation_m = std::numeric_limits<double>::quiet_NaN();  // simulator ground truth
  // The simulator's truth (docs/log-format.md); a real cell leaves them empty and NaN (absent, not zero).
  std::span<const TruthHit> truth;  // what each spot's beam hits first, table order
  // Per spot, the distance from the robot's surface of the point where its beam meets a person (NaN: none);
  // empty with `truth`.
  std::span<const double> truth_separation_m;
  std::array<double, kBodyParts> sep_region{std::numeric_limits<double>::quiet_NaN(),
                                            std::numeric_limits<double>::quiet_NaN(),
                                            std::numeric_limits<double>::quiet_NaN(),
                                            std::numeric_limits<double>::quiet_NaN()};  // BodyPart order, m
  double approach_speed_mps = std::numeric_limits<double>::quiet_NaN();  // positive towards the person
  std::int64_t compute_ns = 0;
  std::int64_t wakeup_latency_ns = 0;
  // What the control thread did to the controller outside the step (CycleRecord, version 4): the
  // configuration snapshot's version, a reset at the measured pose, the link's own reference it continued
  // from (link_reference: q_ref and qd_ref hold it).
  std::int64_t config_version = 0;
  bool controller_reset = false;
  bool link_reference = false;
  Joints link_q_ref{};
  Joints link_qd_ref{};
};

// Overwrites every field of `out`. The per-spot arrays take the frame's spot count (at most kMaxSpots);
// counts and truth beyond it, and input spots beyond it, are ignored.
void fill_record(const RawInputs& raw, const control::CycleInput& input, const control::CycleOutput& output,
                 const sensing::SensingFrame& frame, CycleRecord& out) noexcept;

// Overwrites only the outputs (q_ref ... limited, limit_reasons) of `out`; `inputs` is the number of spots
// the controller received (the length of `fate`). Replay uses it to write a log of the replayed outputs.
void fill_outputs(const control::CycleOutput& output, std::size_t inputs, CycleRecord& out) noexcept;

}  // namespace cellguard::cyclelog
