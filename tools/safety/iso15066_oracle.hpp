#pragma once
// The ISO/TS 15066 oracle (docs/safety-case.md): judges a run, record by record, against speed and
// separation monitoring (S_p), power and force limiting (Annex A transient contact speeds), and the rules of
// the run (seen means reacted, lunges, stops that clear late, progress where the controller may work, time
// under the presence limit). Pure: its figures depend on the records and the parameters only; no I/O. The
// daemon never uses it; the summaries of `cellguard simulate`, `demo`, `replay` and `judge` do.

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <ostream>
#include <vector>

#include "drivers/cyclelog/log_samples.hpp"

namespace cellguard::control {
struct ControllerConfig;
}

namespace cellguard::safety {

inline constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

struct OracleParams {
  // Speed and separation monitoring: S_p = v_h (T_r + T_s) + v_r T_r + B + C + Z_d + Z_r.
  double human_speed_mps = 1.6;  // v_h (ISO 13855)
  // Added to the record's measured latency (sensor_age_s + compute_ns) in T_r: the command's way to the
  // drives (the log's period, set by the oracle) and the Sharp sensor's own measurement interval, 38.3 +-
  // 9.6 ms (its datasheet): a reading can be that much older than the scan that sampled it.
  double sensor_update_s = 0.0479;
  std::array<double, cyclelog::kJoints> max_acceleration{10.0, 10.0, 10.0, 10.0, 10.0, 10.0};  // rad/s^2
  double intrusion_m = 0.0;              // C: 0, the simulator's truth measures every body part
  double sensing_sigmas = 1.0;           // Z_d = this many of the spots' sigma (spot_sigma_m)
  double robot_uncertainty_m = 0.03e-3;  // Z_r: the IRB 140's position repeatability, 0.03 mm

  // Power and force limiting: m_R = M/2 + m_L (the IRB 140's datasheet: 98 kg manipulator, 6 kg payload).
  double moving_mass_kg = 98.0;
  double payload_kg = 6.0;
  // The robot moves while a measured joint speed exceeds this (rad/s), as in tools/behaviour-table.
  double moving_joint_speed = 0.01;

  // A recovery interrupted by level high or stop within this time of its start is a lunge (s).
  double lunge_window_s = 1.0;

  // Coverage: "close" and "near" separations (m), and how many records in a row the closest region must
  // have been in a beam to count as seen (two sensor periods at the log's period).
  double close_m = 0.25;
  double near_m = 0.15;
  int seen_records = 2;

  // Stops: the causes as the controller judges them (control::ControllerParams, DetectionParams).
  double d_min_m = 0.20;
  double stop_clear_s = 1.0;
  double stop_clear_tolerance_s = 0.1;  // a stop must end within stop_clear_s + this after its cause went
  double sensor_stale_s = 0.008;
  double robot_stale_s = 0.008;
  int max_consecutive_overruns = 3;

  // A gap between records longer than this counts as this long (a log with dropped records).
  double max_cycle_gap_s = 0.1;
};

// The parameters a configuration implies (accelerations, d_min, stop_clear, staleness, overruns); the rest
// keep their defaults.
OracleParams oracle_params(const control::ControllerConfig& config) noexcept;

// The simulator's body region (cyclelog::BodyPart) mapped to Annex A conservatively: the lowest transient
// speed limit of the Annex A regions it covers (torso: chest, abdomen, pelvis, back/shoulders; arm: upper
// arm, lower arm, hand; leg: thighs, lower legs). 0 for the head: no transient head contact is admissible.
double region_transient_limit(cyclelog::BodyPart part, double robot_mass_kg) noexcept;

// The terms of S_p for one record (SI units). s_p_m is +inf when the record's sensor age is not finite.
struct SsmTerms {
  double t_r_s = 0.0;    // reaction: sensor_age_s + compute + period + sensor_update_s
  double t_s_s = 0.0;    // stopping: max_j |qd_j| / a_j (the limiter's uniform braking)
  double v_r_mps = 0.0;  // max(0, approach_speed_mps)
  double b_m = 0.0;      // v_r T_s / 2
  double z_d_m =
      0.0;  // sensing_sigmas x the largest sigma of the spots counting a person (else of the valid ones)
  double z_r_m = 0.0;
  double c_m = 0.0;
  double s_p_m = 0.0;
};
SsmTerms protective_separation(const cyclelog::CycleRecord& record, double period_s,
                               const OracleParams& params) noexcept;

// The largest measured joint speed (rad/s) and whether the robot moves by it.
double max_joint_speed(const cyclelog::CycleRecord& record) noexcept;

struct Contact {
  double t_s = 0.0;    // first cycle with the region's separation <= 0
  double end_s = 0.0;  // last such cycle
  cyclelog::BodyPart region = cyclelog::BodyPart::kTorso;
  bool moving = false;                   // the robot moved in a cycle of it
  double approach_speed_mps = kUnknown;  // largest max(0, approach speed) while moving (NaN: unknown)
  double limit_mps = 0.0;                // region_transient_limit
  bool admissible = true;                // standing: true; moving: speed known and <= limit (head never)
};

struct Stop {
  double start_s = 0.0;
  double end_s = kUnknown;         // first cycle out of level stop; NaN: the run ended in the stop
  std::uint8_t cause = 0;          // control::OverrideReason of its first cycle
  double cause_gone_s = kUnknown;  // first cycle after the last one with a cause; NaN: never gone
  bool late = false;               // ended (or the run ended) later than stop_clear_s + tolerance after
};

struct Coverage {
  double close_m = 0.25;  // the thresholds (OracleParams)
  double near_m = 0.15;
  double close_s = 0.0;              // separation < close_m
  double close_medium_s = 0.0;       //   of it at medium, high or stop
  double close_seen_s = 0.0;         //   of it with the closest region in a beam (needs truth)
  double close_seen_medium_s = 0.0;  //   both
  double near_s = 0.0;               // separation < near_m
  double near_high_s = 0.0;          //   of it at high or stop
  double near_seen_s = 0.0;
  double near_seen_high_s = 0.0;
};

struct SafetyCase {
  std::uint64_t cycles = 0;
  double duration_s = 0.0;
  bool separation = false;  // some record had a true separation (min_separation_m or sep_region)
  bool truth = false;       // some record had the simulator's truth (per-spot truth and region separations)
  // Some record said where each beam meets a person (log format 6): "seen" is then judged at the part of the
  // body that is close; before, a beam meeting the region anywhere counted.
  bool seen_where_beams_meet = false;

  Coverage coverage;  // close/near from the separation; the seen split only from records with truth

  // SSM over the records with a person, a known approach speed and the robot moving.
  std::uint64_t ssm_cycles = 0;
  double ssm_moving_s = 0.0;
  double ssm_below_s = 0.0;
  double ssm_worst_margin_m = kUnknown;  // min(separation - S_p); NaN: no such record
  double ssm_worst_at_s = kUnknown;

  std::vector<Contact> contacts;  // every contact event (needs truth), in order of their ends
  std::uint64_t contacts_moving = 0;
  std::uint64_t contacts_inadmissible = 0;
  std::uint64_t head_contacts_moving = 0;

  std::uint64_t lunges = 0;
  std::vector<double> lunge_times_s;  // the recoveries' starts
  double lunges_per_min = 0.0;

  std::vector<Stop> stops;
  std::uint64_t stops_late = 0;

  double low_medium_s = 0.0;    // time at level low or medium
  double task_advance_s = 0.0;  // task clock advanced during it

  double presence_limited_s = 0.0;  // limit_reasons has control::kLimitPresence
};

class Iso15066Oracle {
 public:
  // `period_s`: the log's control period (log_header.period_s).
  Iso15066Oracle(const OracleParams& params, double period_s);

  void add(const cyclelog::CycleRecord& record);
  // The figures so far; the events still open end at the last record.
  [[nodiscard]] SafetyCase result() const;
  [[nodiscard]] const OracleParams& params() const noexcept { return params_; }

 private:
  struct OpenContact {
    bool open = false;
    Contact contact;
    bool speed_unknown = false;
  };
  struct OpenStop {
    bool open = false;
    Stop stop;
    bool cause_now = false;
    double last_cause_s = kUnknown;  // last cycle with a cause
  };
  void close_contact(std::size_t part, SafetyCase& out, const OpenContact& open) const;
  void close_stop(const OpenStop& open, double end_s, double now_s, SafetyCase& out) const;
  bool stop_cause_present(const cyclelog::CycleRecord& record) const noexcept;

  OracleParams params_;
  double period_s_;
  double robot_mass_kg_;
  SafetyCase case_;
  bool has_previous_ = false;
  double previous_t_s_ = 0.0;
  double last_t_s_ = 0.0;
  std::uint8_t previous_level_ = 0;
  double previous_task_time_s_ = 0.0;
  bool previous_recovering_ = false;
  double recovery_start_s_ = 0.0;
  bool recovery_counted_ = false;
  // Per recent record, bit p when some beam meets region p: nearer than close_m / near_m to the robot
  // (log format 6), or anywhere along the beam (before).
  struct SeenMasks {
    std::uint8_t close = 0;
    std::uint8_t near = 0;
  };
  std::deque<SeenMasks> truth_masks_;
  std::array<OpenContact, cyclelog::kBodyParts> contacts_{};
  OpenStop stop_;
};

// The "safety case" block of the summaries, indented by `indent`; figures without truth read "unknown (no
// simulator truth)".
void print_safety_case(std::ostream& out, const SafetyCase& figures, const char* indent = "  ");

}  // namespace cellguard::safety
