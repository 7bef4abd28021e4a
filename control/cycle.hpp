#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "control/detection.hpp"
#include "control/types.hpp"

// What one control cycle takes and gives (docs/architecture.md section 4). Fixed-size value types: they
// are copied into the log record and across thread hand-offs without allocating.
namespace cellguard::control {

// The paper's Table I, plus the protective stop of the safety overrides.
enum class DangerLevel : std::uint8_t {
  kLow,      // m = 1, f = 1: both tasks kept
  kMedium,   // m = 1, f < 1: orientation (low priority) released
  kHigh,     // m < 1: position task released too
  kStop,     // protective stop (an override is active)
  kWaiting,  // start-up: the sensing is not ready yet; nothing moves (not a protective stop)
};

// One bit per spot of the table (kMaxSpots), bit i of words[i / 32]: the spots counted at d_min.
struct SpotMask {
  static constexpr int kWords = (kMaxSpots + 31) / 32;
  std::array<std::uint32_t, kWords> words{};

  constexpr void set(int spot) noexcept {
    words[static_cast<std::size_t>(spot / 32)] |= 1u << static_cast<unsigned>(spot % 32);
  }
  [[nodiscard]] constexpr bool test(int spot) const noexcept {
    return (words[static_cast<std::size_t>(spot / 32)] >> static_cast<unsigned>(spot % 32) & 1u) != 0;
  }
  [[nodiscard]] constexpr bool any() const noexcept {
    for (const std::uint32_t w : words) {
      if (w != 0) return true;
    }
    return false;
  }
  friend constexpr bool operator==(const SpotMask&, const SpotMask&) = default;
};

// Why a protective stop (or a hold) is active. kNone: the controller runs normally.
enum class OverrideReason : std::uint8_t {
  kNone,
  kSpotFault,        // a spot reports a fault (override_spot names it)
  kSensorStale,      // the sensor frame is older than the configured limit (2 sensor periods)
  kMinimumRange,     // a reading inside the minimum range / fold-back zone (override_spot names it)
  kRobotStale,       // no fresh robot state: the last reference is held
  kDeadlineOverrun,  // too many control deadline overruns in a row
  kInvalidInput,     // non-finite joint values, or a spot count that does not match the configuration
  kSensingNotReady,  // start-up: the sensing has not yet delivered enough valid frames; nothing moves
};

// Where the task's reference generator is (paper Sec. IV-C).
enum class TaskPhase : std::uint8_t {
  kApproach,    // from the start-up pose to the task's first reference (a recovery trajectory)
  kRunning,     // following the task trajectory
  kSuspended,   // m < 1: trajectory generation frozen at x_d,s
  kRecovering,  // smooth return from x_d,r to x_d,s before the trajectory restarts
  kStopped,     // protective stop
  kWaiting,     // start-up: holding the start pose until the sensing is ready (not a latched stop)
};

// Why the reference was slowed this cycle: bits of CycleOutput::limit_reasons.
enum LimitReason : std::uint8_t {
  kLimitNone = 0,
  kLimitJoints = 1u << 0,    // the reference limiter: joint position, velocity or acceleration bounds
  kLimitPresence = 1u << 1,  // the presence limit: a person counted near, ISO/TS 15066 contact speeds
};

// "joints,presence" for the bits set, "" for none; `out` holds at least 32 characters.
void limit_reasons_text(std::uint8_t reasons, char* out, std::size_t size) noexcept;

const char* to_string(DangerLevel level) noexcept;
const char* to_string(OverrideReason reason) noexcept;
const char* to_string(TaskPhase phase) noexcept;

struct CycleInput {
  double time_s = 0.0;  // the control cycle's time (monotonic clock, or simulated time)

  // Robot state (measured).
  JointVector q = JointVector::Zero();   // rad
  JointVector qd = JointVector::Zero();  // rad/s
  bool robot_state_fresh = false;        // a new state arrived for this cycle
  double robot_state_age_s = 0.0;        // since the last state arrived (0 when fresh)

  // Sensor frame (converted and classified by the sensing layer).
  std::uint64_t sensor_sequence = 0;
  double sensor_age_s = 0.0;  // age of the frame at this cycle
  int spot_count = 0;         // must equal the configured spot table
  std::array<SpotDistance, kMaxSpots> spots{};

  int consecutive_overruns = 0;  // control deadlines missed in a row (counted by the daemon)

  // The link braked on its own (the answer to the last state came late or said hold): the reference it
  // sent instead, which the step continues from, so that the next command is bumpless and within the
  // reference limiter's acceleration limits. Ignored before the controller has a pose to start from.
  bool link_reference = false;
  JointVector link_q_ref = JointVector::Zero();   // rad
  JointVector link_qd_ref = JointVector::Zero();  // rad/s
};

struct CycleOutput {
  // The command.
  JointVector q_ref = JointVector::Zero();   // rad
  JointVector qd_ref = JointVector::Zero();  // rad/s
  bool hold = false;                         // command "hold the last reference" (robot state stale)

  // Danger and release.
  double cdf_n = 0.0;  // eq. (19) as the release uses it: held on its way down (cdf_release_s, hysteresis)
  double cdf_n_measured = 0.0;  // this cycle's L-infinity norm over the detected points
  int cdf_n_spot = -1;          // spot index attaining cdf_n, -1: no detection
  double m = 1.0;               // eq. (19)
  double f = 1.0;               // eq. (21)
  DangerLevel level = DangerLevel::kLow;
  std::array<Vector3, kNumFrames> link_vector{};  // eq. (8), per frame (link)
  int detected_points = 0;
  // Bit i: spot i counted at d_min this cycle (a reading below it, in the fold-back zone, an unexplained
  // jump, or a covered spot), the cause of a minimum-range stop.
  SpotMask forced_spots{};
  std::array<PointFate, kMaxSpots> fate{};
  std::array<double, kMaxSpots> expected_m{};  // the cell model's expected range per spot (kNoHit: none)

  // Evasion.
  JointVector sigma = JointVector::Zero();       // eq. (15), virtual joint torques
  JointVector qd_evasion = JointVector::Zero();  // eq. (16), admittance filter output

  // Task.
  TaskPhase phase = TaskPhase::kApproach;
  double task_time_s = 0.0;                 // the task trajectory's own clock (frozen while suspended)
  Vector3 e_pos = Vector3::Zero();          // x_d,H - x_H (m), commanded pose, base frame
  Vector3 e_ori = Vector3::Zero();          // orientation error as a rotation vector (rad), base frame
  Vector3 x_pos = Vector3::Zero();          // commanded tool position
  Vector3 x_pos_desired = Vector3::Zero();  // the reference fed to the CLIK (after recovery)

  // Safety override.
  OverrideReason override_reason = OverrideReason::kNone;
  int override_spot = -1;                   // spot index for spot faults / minimum range, -1 otherwise
  bool limited = false;                     // the reference was slowed this cycle (limit_reasons says why)
  std::uint8_t limit_reasons = kLimitNone;  // LimitReason bits
  // The presence limit (ControllerParams::presence): engaged this cycle, and the lowest speed limit it
  // set on a robot point (m/s; +inf when not engaged).
  bool presence_engaged = false;
  double presence_speed_limit = std::numeric_limits<double>::infinity();
};

}  // namespace cellguard::control
