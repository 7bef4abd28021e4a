#include "tools/safety/iso15066_oracle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>

#include "control/contact_limits.hpp"
#include "control/cycle.hpp"
#include "control/detection.hpp"
#include "control/safety_controller.hpp"
#include "drivers/cyclelog/log_codes.hpp"

namespace cellguard::safety {
namespace {

using cyclelog::BodyPart;
using cyclelog::CycleRecord;

constexpr std::uint8_t kLevelLow = static_cast<std::uint8_t>(control::DangerLevel::kLow);
constexpr std::uint8_t kLevelMedium = static_cast<std::uint8_t>(control::DangerLevel::kMedium);
constexpr std::uint8_t kLevelHigh = static_cast<std::uint8_t>(control::DangerLevel::kHigh);
constexpr std::uint8_t kLevelStop = static_cast<std::uint8_t>(control::DangerLevel::kStop);
constexpr std::uint8_t kPhaseRecovering = static_cast<std::uint8_t>(control::TaskPhase::kRecovering);
constexpr std::uint8_t kFateCounted = static_cast<std::uint8_t>(control::PointFate::kCounted);

bool at_medium_or_above(std::uint8_t level) noexcept {
  return level == kLevelMedium || level == kLevelHigh || level == kLevelStop;
}
bool at_high_or_stop(std::uint8_t level) noexcept { return level == kLevelHigh || level == kLevelStop; }

// The region of a TruthHit code, or -1 when it is no person.
int truth_region(std::uint8_t code) noexcept {
  const auto head = static_cast<std::uint8_t>(cyclelog::TruthHit::kPersonHead);
  const auto leg = static_cast<std::uint8_t>(cyclelog::TruthHit::kPersonLeg);
  if (code < head || code > leg) return -1;
  return code - head;
}

bool has_truth(const CycleRecord& record) noexcept {
  return !record.truth.empty() && std::any_of(record.sep_region.begin(), record.sep_region.end(),
                                              [](double s) { return !std::isnan(s); });
}

// The true smallest separation: min_separation_m, else the smallest region separation; NaN: unknown.
double separation_of(const CycleRecord& record) noexcept {
  if (!std::isnan(record.min_separation_m)) return record.min_separation_m;
  double s = kUnknown;
  for (const double region : record.sep_region) {
    if (!std::isnan(region)) s = std::isnan(s) ? region : std::min(s, region);
  }
  return s;
}

// The region with the smallest finite separation, -1 when none.
int closest_region(const CycleRecord& record) noexcept {
  int closest = -1;
  for (std::size_t p = 0; p < cyclelog::kBodyParts; ++p) {
    const double s = record.sep_region[p];
    if (std::isfinite(s) && (closest < 0 || s < record.sep_region[static_cast<std::size_t>(closest)]))
      closest = static_cast<int>(p);
  }
  return closest;
}

bool joints_finite(const CycleRecord& record) noexcept {
  return std::all_of(record.q.begin(), record.q.end(), [](double v) { return std::isfinite(v); }) &&
         std::all_of(record.qd.begin(), record.qd.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

OracleParams oracle_params(const control::ControllerConfig& config) noexcept {
  OracleParams params;
  for (std::size_t j = 0; j < cyclelog::kJoints; ++j)
    params.max_acceleration[j] = config.params.max_acceleration[static_cast<Eigen::Index>(j)];
  params.d_min_m = config.cell.detection.d_min;
  params.stop_clear_s = config.params.stop_clear_s;
  params.sensor_stale_s = config.params.sensor_stale_s;
  params.robot_stale_s = config.params.robot_stale_s;
  params.max_consecutive_overruns = config.params.max_consecutive_overruns;
  return params;
}

double region_transient_limit(BodyPart part, double robot_mass_kg) noexcept {
  using control::BodyRegion;
  const auto lowest = [robot_mass_kg](std::initializer_list<BodyRegion> regions) {
    double limit = std::numeric_limits<double>::infinity();
    for (const BodyRegion region : regions)
      limit = std::min(limit, control::transient_speed_limit(region, robot_mass_kg));
    return limit;
  };
  switch (part) {
    case BodyPart::kHead:
      return 0.0;  // skull, forehead, face: no transient contact is admissible
    case BodyPart::kTorso:
      return lowest(
          {BodyRegion::kBackShoulders, BodyRegion::kChest, BodyRegion::kAbdomen, BodyRegion::kPelvis});
    case BodyPart::kArm:
      return lowest({BodyRegion::kUpperArmElbow, BodyRegion::kLowerArmWrist, BodyRegion::kHandFingers});
    case BodyPart::kLeg:
      return lowest({BodyRegion::kThighsKnees, BodyRegion::kLowerLegs});
  }
  return 0.0;  // an unknown region is never admissible
}

double max_joint_speed(const CycleRecord& record) noexcept {
  double fastest = 0.0;
  for (const double qd : record.qd) {
    if (std::isnan(qd)) return std::numeric_limits<double>::infinity();  // unknown: the safe side
    fastest = std::max(fastest, std::fabs(qd));
  }
  return fastest;
}

SsmTerms protective_separation(const CycleRecord& record, double period_s,
                               const OracleParams& params) noexcept {
  SsmTerms t;
  const double compute_s = static_cast<double>(record.compute_ns) * 1e-9;
  t.t_r_s = record.sensor_age_s + compute_s + period_s + params.sensor_update_s;
  // The reference limiter brakes every joint uniformly, at its acceleration bound: the slowest joint to
  // stop sets the stopping time.
  for (std::size_t j = 0; j < cyclelog::kJoints; ++j) {
    const double a = params.max_acceleration[j];
    if (a > 0.0) t.t_s_s = std::max(t.t_s_s, std::fabs(record.qd[j]) / a);
  }
  t.v_r_mps = std::isnan(record.approach_speed_mps) ? 0.0 : std::max(0.0, record.approach_speed_mps);
  t.b_m = 0.5 * t.v_r_mps * t.t_s_s;
  // The uncertainty of the reading that measures the person: the largest sigma among the spots counting
  // a person, else among the valid readings (what a person entering a beam would be measured with).
  double counted_sigma = 0.0;
  double valid_sigma = 0.0;
  const std::size_t spots = record.spot_sigma_m.size();
  for (std::size_t i = 0; i < spots; ++i) {
    const double sigma = record.spot_sigma_m[i];
    if (!std::isfinite(sigma)) continue;
    if (i < record.fate.size() && record.fate[i] == kFateCounted)
      counted_sigma = std::max(counted_sigma, sigma);
    if (i < record.spot_kind.size() &&
        record.spot_kind[i] == static_cast<std::uint8_t>(control::ReadingKind::kValid))
      valid_sigma = std::max(valid_sigma, sigma);
  }
  t.z_d_m = params.sensing_sigmas * (counted_sigma > 0.0 ? counted_sigma : valid_sigma);
  t.z_r_m = params.robot_uncertainty_m;
  t.c_m = params.intrusion_m;
  t.s_p_m =
      params.human_speed_mps * (t.t_r_s + t.t_s_s) + t.v_r_mps * t.t_r_s + t.b_m + t.c_m + t.z_d_m + t.z_r_m;
  if (!std::isfinite(t.t_r_s)) t.s_p_m = std::numeric_limits<double>::infinity();
  return t;
}

Iso15066Oracle::Iso15066Oracle(const OracleParams& params, double period_s)
    : params_(params),
      period_s_(period_s > 0.0 ? period_s : 0.004),
      robot_mass_kg_(control::robot_effective_mass(params.moving_mass_kg, params.payload_kg)) {
  case_.coverage.close_m = params.close_m;
  case_.coverage.near_m = params.near_m;
}

bool Iso15066Oracle::stop_cause_present(const CycleRecord& r) const noexcept {
  // The controller's causes (control/safety_controller.cpp, find_override), judged from the record.
  if (!joints_finite(r) || !std::isfinite(r.t_s)) return true;   // invalid input
  if (!(r.sensor_age_s <= params_.sensor_stale_s)) return true;  // sensor stale
  if (!(r.robot_age_s <= params_.robot_stale_s)) return true;    // robot stale (a hold)
  if (r.consecutive_overruns >= std::max(1, params_.max_consecutive_overruns)) return true;  // overruns
  // A spot the controller counted at d_min (format 3 on): fold-back suspicion and covered spots hold such a
  // count without a reading below d_min; spots beyond the 32nd in forced_spots_high (format 4 on).
  if (r.forced_spots != 0) return true;
  for (const std::int32_t high : r.forced_spots_high) {
    if (high != 0) return true;
  }
  const std::size_t spots = r.spot_kind.size();
  for (std::size_t i = 0; i < spots; ++i) {
    const auto kind = static_cast<control::ReadingKind>(r.spot_kind[i]);
    const double d = i < r.spot_input_m.size() ? r.spot_input_m[i] : kUnknown;
    if (kind == control::ReadingKind::kFault) return true;  // spot fault
    if (kind == control::ReadingKind::kValid && !(std::isfinite(d) && d >= 0.0)) return true;
    // Minimum range: a spot counting a person at or nearer than d_min (a reading there, in the fold-back
    // zone or an unexplained jump); a reading the cell model explains is no person.
    const bool counted = i >= r.fate.size() || r.fate[i] == kFateCounted;
    const bool at_d_min = kind == control::ReadingKind::kMinimumRange ||
                          kind == control::ReadingKind::kImplausibleJump ||
                          (kind == control::ReadingKind::kValid && d <= params_.d_min_m);
    if (counted && at_d_min) return true;
  }
  return false;
}

void Iso15066Oracle::close_contact(std::size_t part, SafetyCase& out, const OpenContact& open) const {
  Contact c = open.contact;
  c.region = static_cast<BodyPart>(part);
  c.limit_mps = region_transient_limit(c.region, robot_mass_kg_);
  if (open.speed_unknown) c.approach_speed_mps = kUnknown;
  if (c.moving) {
    c.admissible = c.region != BodyPart::kHead && c.limit_mps > 0.0 && !std::isnan(c.approach_speed_mps) &&
                   c.approach_speed_mps <= c.limit_mps;
    ++out.contacts_moving;
    if (!c.admissible) ++out.contacts_inadmissible;
    if (c.region == BodyPart::kHead) ++out.head_contacts_moving;
  } else {
    c.admissible = true;  // the robot stood: no transient contact of its making
  }
  out.contacts.push_back(c);
}

void Iso15066Oracle::close_stop(const OpenStop& open, double end_s, double now_s, SafetyCase& out) const {
  Stop s = open.stop;
  s.end_s = end_s;
  const double until = std::isnan(end_s) ? now_s : end_s;
  s.late = !std::isnan(s.cause_gone_s) &&
           until - s.cause_gone_s > params_.stop_clear_s + params_.stop_clear_tolerance_s;
  if (s.late) ++out.stops_late;
  out.stops.push_back(s);
}

void Iso15066Oracle::add(const CycleRecord& r) {
  SafetyCase& c = case_;
  const double dt =
      has_previous_ ? std::clamp(r.t_s - previous_t_s_, 0.0, params_.max_cycle_gap_s) : period_s_;
  ++c.cycles;
  c.duration_s += dt;
  last_t_s_ = r.t_s;

  const bool moving = max_joint_speed(r) > params_.moving_joint_speed;
  const double separation = separation_of(r);
  const bool truth = has_truth(r);
  c.separation = c.separation || !std::isnan(separation);
  c.truth = c.truth || truth;

  // Seen: the regions some beam meets, over the last records. Where the log says where each beam meets a
  // person (format 6) a region counts for the close (near) time only where a beam meets it nearer than
  // close_m (near_m) to the robot: the part of it that is close, not the same arm 0.7 m out or the other
  // arm. Older logs say only which region a beam meets first: anywhere along it counts.
  if (truth) {
    const bool where = !r.truth_separation_m.empty();
    c.seen_where_beams_meet = c.seen_where_beams_meet || where;
    SeenMasks masks;
    for (std::size_t i = 0; i < r.truth.size(); ++i) {
      const int region = truth_region(r.truth[i]);
      if (region < 0) continue;
      const auto bit = static_cast<std::uint8_t>(1u << region);
      const double at = i < r.truth_separation_m.size() ? r.truth_separation_m[i] : kUnknown;
      if (!where || at < params_.close_m) masks.close = static_cast<std::uint8_t>(masks.close | bit);
      if (!where || at < params_.near_m) masks.near = static_cast<std::uint8_t>(masks.near | bit);
    }
    truth_masks_.push_back(masks);
    while (truth_masks_.size() > static_cast<std::size_t>(std::max(1, params_.seen_records)))
      truth_masks_.pop_front();
  } else {
    truth_masks_.clear();
  }

  // Coverage.
  if (separation < params_.close_m) {
    const int region = truth ? closest_region(r) : -1;
    const bool window = truth_masks_.size() >= static_cast<std::size_t>(std::max(1, params_.seen_records));
    const auto seen_in = [&](std::uint8_t SeenMasks::*mask) {
      return region >= 0 && window &&
             std::all_of(truth_masks_.begin(), truth_masks_.end(),
                         [&](const SeenMasks& m) { return ((m.*mask >> region) & 1u) != 0; });
    };
    const bool seen = seen_in(&SeenMasks::close);
    c.coverage.close_s += dt;
    if (at_medium_or_above(r.level)) c.coverage.close_medium_s += dt;
    if (seen) c.coverage.close_seen_s += dt;
    if (seen && at_medium_or_above(r.level)) c.coverage.close_seen_medium_s += dt;
    if (separation < params_.near_m) {
      const bool seen_near = seen_in(&SeenMasks::near);
      c.coverage.near_s += dt;
      if (at_high_or_stop(r.level)) c.coverage.near_high_s += dt;
      if (seen_near) c.coverage.near_seen_s += dt;
      if (seen_near && at_high_or_stop(r.level)) c.coverage.near_seen_high_s += dt;
    }
  }

  // SSM: while the robot moves (at standstill SSM asks nothing more) and a person is in the cell.
  if (moving && std::isfinite(separation) && !std::isnan(r.approach_speed_mps)) {
    const SsmTerms terms = protective_separation(r, period_s_, params_);
    ++c.ssm_cycles;
    c.ssm_moving_s += dt;
    const double margin = separation - terms.s_p_m;
    if (margin < 0.0) c.ssm_below_s += dt;
    if (std::isfinite(margin) && (std::isnan(c.ssm_worst_margin_m) || margin < c.ssm_worst_margin_m)) {
      c.ssm_worst_margin_m = margin;
      c.ssm_worst_at_s = r.t_s;
    }
  }

  // PFL: contact events per region.
  for (std::size_t p = 0; p < cyclelog::kBodyParts; ++p) {
    OpenContact& open = contacts_[p];
    const bool contact = truth && r.sep_region[p] <= 0.0;
    if (!contact) {
      if (open.open) close_contact(p, c, open);
      open = OpenContact{};
      continue;
    }
    if (!open.open) {
      open.open = true;
      open.contact.t_s = r.t_s;
    }
    open.contact.end_s = r.t_s;
    if (moving) {
      if (std::isnan(r.approach_speed_mps)) {
        open.speed_unknown = true;
      } else {
        const double v = std::max(0.0, r.approach_speed_mps);
        open.contact.approach_speed_mps = open.contact.moving && !std::isnan(open.contact.approach_speed_mps)
                                              ? std::max(open.contact.approach_speed_mps, v)
                                              : v;
      }
      open.contact.moving = true;
    }
  }

  // Lunges: a recovery that level high or stop interrupts within the window of its start.
  const bool recovering = r.phase == kPhaseRecovering;
  if (recovering && !previous_recovering_) {
    recovery_start_s_ = r.t_s;
    recovery_counted_ = false;
  }
  if ((recovering || previous_recovering_) && !recovery_counted_ && at_high_or_stop(r.level) &&
      r.t_s - recovery_start_s_ <= params_.lunge_window_s) {
    ++c.lunges;
    c.lunge_times_s.push_back(recovery_start_s_);
    recovery_counted_ = true;
  }
  previous_recovering_ = recovering;

  // Stops.
  const bool stop = r.level == kLevelStop;
  if (stop) {
    if (!stop_.open) {
      stop_ = OpenStop{};
      stop_.open = true;
      stop_.stop.start_s = r.t_s;
      stop_.stop.cause = r.override_reason;
    }
    const bool cause = stop_cause_present(r);
    if (cause) {
      stop_.last_cause_s = r.t_s;
      stop_.stop.cause_gone_s = kUnknown;
    } else if (std::isnan(stop_.stop.cause_gone_s)) {
      stop_.stop.cause_gone_s = r.t_s;  // the first cycle without a cause
    }
  } else if (stop_.open) {
    // The cause may go in the very cycle the stop ends (a hold for a stale robot state).
    if (std::isnan(stop_.stop.cause_gone_s)) stop_.stop.cause_gone_s = r.t_s;
    close_stop(stop_, r.t_s, r.t_s, c);
    stop_ = OpenStop{};
  }

  // Progress where the controller may work: the clock a record reports is the one its cycle started with,
  // so the advance to this record is the previous cycle's.
  if (r.level == kLevelLow || r.level == kLevelMedium) c.low_medium_s += dt;
  if (has_previous_ && (previous_level_ == kLevelLow || previous_level_ == kLevelMedium)) {
    const double advance = r.task_time_s - previous_task_time_s_;
    if (advance > 0.0) c.task_advance_s += advance;
  }

  if (r.limit_reasons & control::kLimitPresence) c.presence_limited_s += dt;

  has_previous_ = true;
  previous_t_s_ = r.t_s;
  previous_level_ = r.level;
  previous_task_time_s_ = r.task_time_s;
}

SafetyCase Iso15066Oracle::result() const {
  SafetyCase out = case_;
  for (std::size_t p = 0; p < cyclelog::kBodyParts; ++p) {
    if (contacts_[p].open) close_contact(p, out, contacts_[p]);
  }
  std::stable_sort(out.contacts.begin(), out.contacts.end(),
                   [](const Contact& a, const Contact& b) { return a.t_s < b.t_s; });
  if (stop_.open) close_stop(stop_, kUnknown, last_t_s_, out);
  out.lunges_per_min = out.duration_s > 0.0 ? static_cast<double>(out.lunges) * 60.0 / out.duration_s : 0.0;
  return out;
}

namespace {

std::string format(const char* pattern, auto... values) {
  char line[256];
  std::snprintf(line, sizeof line, pattern, values...);
  return line;
}

std::string share(double part_s, double whole_s) {
  return whole_s > 0.0 ? format("%.1f %%", 100.0 * part_s / whole_s) : std::string("-");
}

}  // namespace

void print_safety_case(std::ostream& out, const SafetyCase& f, const char* indent) {
  const std::string in(indent);
  const std::string in2 = in + "  ";
  out << in << "safety case (ISO/TS 15066 oracle, docs/safety-case.md):\n";
  const Coverage& cov = f.coverage;
  if (!f.separation) {
    out << in2 << "coverage: unknown (no simulator truth)\n";
  } else if (cov.close_s <= 0.0) {
    out << in2 << format("coverage: no close approach (< %.2f m)\n", cov.close_m);
  } else {
    out << in2
        << format("coverage: close (< %.2f m) %.2f s, %s at medium or above", cov.close_m, cov.close_s,
                  share(cov.close_medium_s, cov.close_s).c_str());
    if (f.truth) {
      const double unseen = cov.close_s - cov.close_seen_s;
      out << format("; seen %.2f s: %s, unseen %.2f s: %s", cov.close_seen_s,
                    share(cov.close_seen_medium_s, cov.close_seen_s).c_str(), unseen,
                    share(cov.close_medium_s - cov.close_seen_medium_s, unseen).c_str());
    } else {
      out << "; seen/unseen unknown (no simulator truth)";
    }
    out << '\n';
    out << in2
        << format("          near (< %.2f m) %.2f s, %s at high or stop", cov.near_m, cov.near_s,
                  share(cov.near_high_s, cov.near_s).c_str());
    if (f.truth) {
      const double unseen = cov.near_s - cov.near_seen_s;
      out << format("; seen %.2f s: %s, unseen %.2f s: %s", cov.near_seen_s,
                    share(cov.near_seen_high_s, cov.near_seen_s).c_str(), unseen,
                    share(cov.near_high_s - cov.near_seen_high_s, unseen).c_str());
    }
    out << '\n';
    if (f.truth && !f.seen_where_beams_meet) {
      out << in2 << "          (seen: a beam meets the region anywhere; the log does not say where)\n";
    }
  }

  if (!f.truth) {
    out << in2 << "SSM: unknown (no simulator truth)\n";
    out << in2 << "contacts: unknown (no simulator truth)\n";
  } else {
    if (f.ssm_cycles == 0) {
      out << in2 << "SSM: no person near the moving robot\n";
    } else {
      out << in2
          << format("SSM: %.2f s of %.2f s moving below S_p, worst margin %+.3f m at %.3f s\n", f.ssm_below_s,
                    f.ssm_moving_s, f.ssm_worst_margin_m, f.ssm_worst_at_s);
    }
    out << in2
        << format("contacts while moving: %llu, %llu inadmissible, %llu of the head",
                  static_cast<unsigned long long>(f.contacts_moving),
                  static_cast<unsigned long long>(f.contacts_inadmissible),
                  static_cast<unsigned long long>(f.head_contacts_moving));
    const std::size_t standing = f.contacts.size() - f.contacts_moving;
    if (standing > 0) out << format(" (and %zu with the robot standing)", standing);
    out << '\n';
    constexpr std::size_t kListed = 10;
    std::size_t listed = 0;
    for (const Contact& c : f.contacts) {
      if (!c.moving) continue;
      if (++listed > kListed) {
        out << in2 << "  ...\n";
        break;
      }
      const std::string speed = std::isnan(c.approach_speed_mps) ? std::string("speed unknown")
                                                                 : format("%.3f m/s", c.approach_speed_mps);
      out << in2
          << format("  %-5s %.3f-%.3f s: %s, limit %.3f m/s: %s\n",
                    cyclelog::body_part_name(static_cast<std::uint8_t>(c.region)).c_str(), c.t_s, c.end_s,
                    speed.c_str(), c.limit_mps, c.admissible ? "admissible" : "NOT ADMISSIBLE");
    }
  }

  out << in2
      << format("lunges: %llu (%.2f per minute)\n", static_cast<unsigned long long>(f.lunges),
                f.lunges_per_min);
  out << in2
      << format("stops: %zu, %llu clearing late (later than stop_clear + 0.1 s after the cause went)\n",
                f.stops.size(), static_cast<unsigned long long>(f.stops_late));
  for (const Stop& s : f.stops) {
    if (!s.late) continue;
    out << in2
        << format("  %s stop at %.3f s: cause gone at %.3f s, ", cyclelog::override_name(s.cause).c_str(),
                  s.start_s, s.cause_gone_s)
        << (std::isnan(s.end_s) ? std::string("still stopped at the end")
                                : format("cleared at %.3f s", s.end_s))
        << '\n';
  }
  out << in2 << format("presence-limited: %.2f s\n", f.presence_limited_s);
  out << in2
      << format("progress at low or medium: %.2f s, task clock advanced %.2f s\n", f.low_medium_s,
                f.task_advance_s);
}

}  // namespace cellguard::safety
