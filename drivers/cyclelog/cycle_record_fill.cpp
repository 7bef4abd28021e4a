#include "drivers/cyclelog/cycle_record_fill.hpp"

#include <algorithm>
#include <cstddef>

namespace cellguard::cyclelog {
namespace {

template <class Eigenish>
Joints joints(const Eigenish& v) noexcept {
  Joints j{};
  for (std::size_t i = 0; i < kJoints; ++i) j[i] = v(static_cast<Eigen::Index>(i));
  return j;
}

Vector3 vector3(const control::Vector3& v) noexcept { return {v.x(), v.y(), v.z()}; }

}  // namespace

void fill_record(const RawInputs& raw, const control::CycleInput& input, const control::CycleOutput& output,
                 const sensing::SensingFrame& frame, CycleRecord& out) noexcept {
  const std::size_t spots = std::min(frame.spot_count, kMaxSpots);

  out.cycle = raw.cycle;
  out.t_s = input.time_s;

  out.scan_number = static_cast<std::int64_t>(frame.scan_number);
  out.scan_time_s = frame.time_s;
  out.sensor_age_s = input.sensor_age_s;
  const std::size_t counted = std::min(raw.counts.size(), spots);
  out.counts.resize(counted);
  for (std::size_t i = 0; i < counted; ++i) out.counts[i] = static_cast<std::int16_t>(raw.counts[i]);
  out.volts.resize(spots);
  out.distance_m.resize(spots);
  out.spot_status.resize(spots);
  out.spot_reason.resize(spots);
  for (std::size_t i = 0; i < spots; ++i) {
    const sensing::SpotReading& r = frame.spots[i];
    out.volts[i] = static_cast<float>(r.volts);
    out.distance_m[i] = r.distance_m;
    out.spot_status[i] = static_cast<std::uint8_t>(r.status);
    out.spot_reason[i] = static_cast<std::uint8_t>(r.reason);
  }
  const std::size_t inputs = std::min(static_cast<std::size_t>(std::max(input.spot_count, 0)), kMaxSpots);
  out.spot_kind.resize(inputs);
  out.spot_input_m.resize(inputs);
  out.spot_sigma_m.resize(inputs);
  for (std::size_t i = 0; i < inputs; ++i) {
    out.spot_kind[i] = static_cast<std::uint8_t>(input.spots[i].kind);
    out.spot_input_m[i] = input.spots[i].distance;
    out.spot_sigma_m[i] = input.spots[i].sigma;
  }

  out.robot_seq = raw.robot_seq;
  out.robot_time_s = raw.robot_time_s;
  out.robot_status = raw.robot_status;
  out.robot_fresh = input.robot_state_fresh;
  out.robot_age_s = input.robot_state_age_s;
  out.q = joints(input.q);
  out.qd = joints(input.qd);
  out.consecutive_overruns = input.consecutive_overruns;
  out.config_version = raw.config_version;
  out.controller_reset = raw.controller_reset;
  out.link_q_ref.resize(raw.link_reference ? kJoints : 0);
  out.link_qd_ref.resize(raw.link_reference ? kJoints : 0);
  for (std::size_t j = 0; j < out.link_q_ref.size(); ++j) {
    out.link_q_ref[j] = raw.link_q_ref[j];
    out.link_qd_ref[j] = raw.link_qd_ref[j];
  }

  fill_outputs(output, inputs, out);

  out.min_separation_m = raw.min_separation_m;
  const std::size_t truths = std::min(raw.truth.size(), spots);
  out.truth.resize(truths);
  for (std::size_t i = 0; i < truths; ++i) out.truth[i] = static_cast<std::uint8_t>(raw.truth[i]);
  const std::size_t separations = std::min(raw.truth_separation_m.size(), truths);
  out.truth_separation_m.resize(separations);
  for (std::size_t i = 0; i < separations; ++i) out.truth_separation_m[i] = raw.truth_separation_m[i];
  out.sep_region = raw.sep_region;
  out.approach_speed_mps = raw.approach_speed_mps;
  out.compute_ns = raw.compute_ns;
  out.wakeup_latency_ns = raw.wakeup_latency_ns;
}

void fill_outputs(const control::CycleOutput& output, std::size_t inputs, CycleRecord& out) noexcept {
  inputs = std::min(inputs, kMaxSpots);
  out.q_ref = joints(output.q_ref);
  out.qd_ref = joints(output.qd_ref);
  out.hold = output.hold;
  out.cdf_n = output.cdf_n;
  out.cdf_n_spot = output.cdf_n_spot;
  out.m = output.m;
  out.f = output.f;
  out.level = static_cast<std::uint8_t>(output.level);
  out.detected_points = output.detected_points;
  out.fate.resize(inputs);
  for (std::size_t i = 0; i < inputs; ++i) out.fate[i] = static_cast<std::uint8_t>(output.fate[i]);
  out.qd_evasion = joints(output.qd_evasion);
  out.phase = static_cast<std::uint8_t>(output.phase);
  out.task_time_s = output.task_time_s;
  out.e_pos = vector3(output.e_pos);
  out.e_ori = vector3(output.e_ori);
  out.x_pos = vector3(output.x_pos);
  out.x_pos_desired = vector3(output.x_pos_desired);
  out.override_reason = static_cast<std::uint8_t>(output.override_reason);
  out.override_spot = output.override_spot;
  out.limited = output.limited;
  out.limit_reasons = output.limit_reasons;
  static_assert(control::SpotMask::kWords == 1 + std::tuple_size_v<decltype(out.forced_spots_high)>);
  out.forced_spots = static_cast<std::int32_t>(output.forced_spots.words[0]);
  for (std::size_t k = 0; k < out.forced_spots_high.size(); ++k) {
    out.forced_spots_high[k] = static_cast<std::int32_t>(output.forced_spots.words[k + 1]);
  }
}

}  // namespace cellguard::cyclelog
