#include "daemon/view/view_frames.hpp"

#include <cmath>
#include <limits>

#include "drivers/cyclelog/log_codes.hpp"
#include "drivers/sensing/reading.hpp"

namespace cellguard::view {
namespace {

// A distance is a reading only for a valid one and one inside the minimum range (as `cellguard export`):
// nothing in range and a fault draw the full beam.
double reading(const std::string& status, double distance_m) {
  return status == sensing::to_string(sensing::SpotStatus::kValid) ||
                 status == sensing::to_string(sensing::SpotStatus::kMinRange)
             ? distance_m
             : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

ViewFrame frame_from_status(const supervisor::DaemonStatus& status, const std::array<double, 6>& q,
                            const std::string& phase, double time_s) {
  ViewFrame f;
  f.time_s = time_s;
  f.q = q;
  f.level = status.danger_level;
  f.phase = phase;
  f.cdf_n = status.cdf_n;
  f.m = status.m;
  f.f = status.f;
  f.override_reason = status.override_reason;
  f.override_spot = status.override_spot;
  f.limited = status.limited;
  f.link_state = status.link.state;
  f.link_quality = status.link.quality;
  f.link_success_rate = status.link.success_rate;
  if (status.state == supervisor::DaemonState::fault) f.faults.push_back(status.state_detail);
  if (status.link.fault != "none" && !status.link.fault.empty())
    f.faults.push_back("link: " + status.link.fault);
  for (const supervisor::SpotHealth& h : status.spots) {
    if (h.status == "fault") f.faults.push_back("spot " + std::to_string(h.id) + ": " + h.reason);
    f.spots.push_back(
        {h.id, h.link, h.volts, reading(h.status, h.distance_m), h.fate, h.expected_m, h.status});
  }
  return f;
}

ViewFrame frame_from_record(const cyclelog::CycleRecord& r, const control::CellModel& cell) {
  ViewFrame f;
  f.time_s = r.t_s;
  for (std::size_t i = 0; i < f.q.size(); ++i) f.q[i] = r.q[i];
  f.level = cyclelog::level_name(r.level);
  f.phase = cyclelog::phase_name(r.phase);
  f.cdf_n = r.cdf_n;
  f.m = r.m;
  f.f = r.f;
  const std::string override_reason = cyclelog::override_name(r.override_reason);
  f.override_reason = override_reason.empty() ? "none" : override_reason;
  f.override_spot = cell.spots.id_at(r.override_spot);
  f.limited = r.limited ? "yes" : "";
  f.link_state = r.robot_fresh ? "fresh state" : "no fresh state";
  f.link_quality = "recorded";
  f.link_success_rate = std::numeric_limits<double>::quiet_NaN();
  if (!override_reason.empty()) {
    f.faults.push_back("override: " + override_reason +
                       (f.override_spot >= 0 ? " (spot " + std::to_string(f.override_spot) + ")" : ""));
  }
  const auto& spots = cell.spots.spots;
  for (std::size_t i = 0; i < spots.size() && i < r.distance_m.size(); ++i) {
    ViewSpot s;
    s.id = spots[i].id;
    s.link = cell.robot.frame_names[static_cast<std::size_t>(spots[i].frame)];
    s.volts = i < r.volts.size() ? static_cast<double>(r.volts[i]) : std::nan("");
    s.fate = i < r.fate.size() ? cyclelog::fate_name(r.fate[i]) : "fault";
    s.expected_m = std::nan("");
    s.status = i < r.spot_status.size()
                   ? sensing::to_string(static_cast<sensing::SpotStatus>(r.spot_status[i]))
                   : sensing::to_string(sensing::SpotStatus::kFault);
    s.distance_m = reading(s.status, r.distance_m[i]);
    if (s.status == "fault") f.faults.push_back("spot " + std::to_string(s.id) + ": fault");
    f.spots.push_back(std::move(s));
  }
  return f;
}

}  // namespace cellguard::view
