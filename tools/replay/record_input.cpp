#include "tools/replay/record_input.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::replay {

bool input_of(const cyclelog::CycleRecord& record, control::CycleInput& input) noexcept {
  input.time_s = record.t_s;
  for (int j = 0; j < control::kNumJoints; ++j) {
    input.q(j) = record.q[static_cast<std::size_t>(j)];
    input.qd(j) = record.qd[static_cast<std::size_t>(j)];
  }
  input.robot_state_fresh = record.robot_fresh;
  input.robot_state_age_s = record.robot_age_s;
  input.sensor_sequence = static_cast<std::uint64_t>(record.scan_number);
  input.sensor_age_s = record.sensor_age_s;
  const std::size_t spots = std::min<std::size_t>(record.spot_kind.size(), control::kMaxSpots);
  const bool has_sigma = record.spot_sigma_m.size() == record.spot_kind.size();
  input.spot_count = static_cast<int>(spots);
  for (std::size_t i = 0; i < spots; ++i) {
    control::SpotDistance& spot = input.spots[i];
    spot.kind = static_cast<control::ReadingKind>(record.spot_kind[i]);
    spot.distance = i < record.spot_input_m.size() ? record.spot_input_m[i] : 0.0;
    spot.sigma = has_sigma ? record.spot_sigma_m[i] : 0.0;
  }
  for (std::size_t i = spots; i < input.spots.size(); ++i) input.spots[i] = control::SpotDistance{};
  input.consecutive_overruns = record.consecutive_overruns;
  // Format version 4: the link's own reference that the daemon's step continued from.
  input.link_reference =
      record.link_q_ref.size() == cyclelog::kJoints && record.link_qd_ref.size() == cyclelog::kJoints;
  for (int j = 0; input.link_reference && j < control::kNumJoints; ++j) {
    input.link_q_ref(j) = record.link_q_ref[static_cast<std::size_t>(j)];
    input.link_qd_ref(j) = record.link_qd_ref[static_cast<std::size_t>(j)];
  }
  return has_sigma && record.spot_input_m.size() == record.spot_kind.size();
}

bool before_first_robot_state(const cyclelog::CycleRecord& record) noexcept {
  return !record.robot_fresh && std::isinf(record.robot_age_s);
}

control::CycleOutput output_without_robot_state() noexcept {
  control::CycleOutput output;
  output.hold = true;
  output.level = control::DangerLevel::kStop;
  output.phase = control::TaskPhase::kStopped;
  return output;
}

}  // namespace cellguard::replay
