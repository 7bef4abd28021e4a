#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "control/beam_model.hpp"
#include "control/cell_model.hpp"

// Steps 2-3 of the control cycle (docs/architecture.md section 4): from spot readings to detected points,
// the danger field at each of them, the per-link sums of eq. (8) and CDF_n of eq. (19).
namespace cellguard::control {

// Codes are part of the log format (cycle_record.spot_kind): never renumber, only add.
enum class ReadingKind : std::uint8_t {
  kValid,           // a distance in range
  kNothingInRange,  // beyond the sensor's maximum: no obstacle seen by this spot
  kMinimumRange,    // too close to measure (fold-back zone): counts as a detection at d_min
  kFault,           // not usable; handled by the safety override, never read as "nothing in range"
  // A near-to-far step faster than a person moves (a fold-back or a fault, or a beam sliding off an edge):
  // counts as a detection at d_min unless the cell model explains it. `distance` is the measured one.
  kImplausibleJump,
};

struct SpotDistance {
  ReadingKind kind = ReadingKind::kFault;
  double distance = 0.0;  // m, meaningful for kValid and kImplausibleJump
  double sigma = 0.0;     // m, one standard deviation of `distance` (sensor noise and calibration)
};

// Codes are part of the log format (cycle_record.fate): never renumber, only add.
enum class PointFate : std::uint8_t {
  kCounted,        // a person (an intruder): enters the danger field
  kKnownObstacle,  // the cell: a known obstacle explains the reading
  kSelf,           // the robot itself explains the reading
  kNoReading,      // nothing in range
  kFault,          // faulty reading (no point)
  kOccluded,       // the robot itself blocks the beam before the reading: no coverage this cycle
};

// How many cycles of expected beams the detection keeps per spot (128 ms at 250 Hz): enough for
// detection.reading_lag at control periods down to 2 ms.
inline constexpr int kExpectationHistory = 32;

// A body coming onto a sensor at 0.1 m/s or faster crosses the last 3 cm (where the fold-back branch reads
// 0.30 m and more) within this time; a reading that has stood still longer is a body that stays put.
inline constexpr double kCoverWindow = 0.30;  // s
// A rise of a fold-back reading by at least this counts as a body closing in (above the sensor's noise).
inline constexpr double kCoverRise = 0.05;  // m
inline constexpr int kNeverRose = 1 << 20;
// The covered-spot rule looks at a spot only while every joint is slower than this (the robot holds a stop
// or stands): then a reading changes with the person alone.
inline constexpr double kCoverStill = 0.01;  // rad/s
// A covered spot's hand belongs to a person seen by another spot within this distance of it (an arm's reach
// from the shoulder, 0.85 m, and half a torso): a person farther away, or an unmodelled object, does not
// keep it covered.
inline constexpr double kCoveredReach = 1.0;  // m

// What the detection remembers of each spot between cycles (part of the controller's state).
struct SpotMemory {
  // The fate of the spot's last reading that was not a latched jump. A jump from a reading the cell
  // explained to one it explains is the cell's own edge, not a fold-back. Unknown counts as a person.
  std::array<PointFate, kMaxSpots> steady_fate = filled(PointFate::kCounted);
  // A person was counted at d_min on the spot (or it was faulty, or nothing is known yet) and no reading
  // since has ruled out that a body is inside the fold-back zone (see DetectionParams::fold_back_range).
  // Starts set, like steady_fate: after a start or a reset nothing has been ruled out.
  std::array<bool, kMaxSpots> fold_back_suspect = filled(true);
  // The spot's last reading, while fold-back suspect, counted a person from kCoveredFrom to the fold-back
  // range, and such readings rose (the apparent distance grows as a body closes in on the fold-back branch)
  // within the last cover_window_cycles: a body may be coming onto the sensor.
  std::array<bool, kMaxSpots> last_near = filled(false);
  // m: the last such reading (d_min after a forced one, 0 when none)
  std::array<double, kMaxSpots> near_reading = filled(0.0);
  std::array<int, kMaxSpots> since_rise = filled(kNeverRose);  // cycles since such a reading rose
  // The spot went from a person within the fold-back range straight to "nothing in range" and has read
  // nothing since: a hand on the sensor reads like that (at contact a Sharp spot's output falls to what an
  // empty beam gives), and so does an arm drawn away sideways. See covered_spot_rule().
  std::array<bool, kMaxSpots> covered = filled(false);
  std::array<int, kMaxSpots> covered_quiet = filled(0);  // cycles in a row with nobody near a covered spot

  // The expected beams' nearest ranges of the last cycles, per spot (a ring; `newest` is the index of this
  // cycle's). A reading's value is up to detection.reading_lag old when the controller gets it: a spot
  // moving away from a table it nearly touched still reads "minimum range" for that long, which this
  // cycle's kinematics alone would take for a person at d_min (a protective stop for nothing).
  std::array<std::array<double, kExpectationHistory>, kMaxSpots> nearest_m{};
  std::array<std::array<BeamTarget, kExpectationHistory>, kMaxSpots> nearest_target{};
  int newest = 0;
  int held = 0;  // cycles in the ring (at most kExpectationHistory)

 private:
  template <typename T>
  static constexpr std::array<T, kMaxSpots> filled(T value) {
    std::array<T, kMaxSpots> a{};
    a.fill(value);
    return a;
  }
};

// The past cycles that a reading lag of `reading_lag_s` spans at control period `period_s`, at most
// kExpectationHistory - 1.
int reading_lag_cycles(double reading_lag_s, double period_s) noexcept;

// The detection's time windows in control cycles: constants of the configuration (its control period and
// detection.reading_lag), which the controller derives once per snapshot (ControllerModel).
struct DetectionWindows {
  int reading_lag_cycles = 0;    // past cycles that reading_lag spans (0: this cycle only)
  int cover_window_cycles = 75;  // cycles that kCoverWindow spans (75 at 250 Hz)
};

struct DetectedPoint {
  int spot = 0;   // index into the spot table
  int frame = 0;  // link carrying the spot
  Vector3 position = Vector3::Zero();
  FieldSample field;
  bool forced = false;  // below d_min or in the fold-back zone
};

struct DetectionResult {
  std::array<DetectedPoint, kMaxSpots> point{};  // the counted points, [0, count)
  int count = 0;
  std::array<PointFate, kMaxSpots> fate{};  // per spot
  // Per spot, the range the cell model expects along the beam's axis ray (kNoHit: nothing within range;
  // NaN in paper mode, which has no model): what `cellguard spots` shows beside the reading.
  std::array<double, kMaxSpots> expected_m{};
  std::array<Vector3, kNumFrames> link_vector{};  // eq. (8): sum of CDF vectors of the points per link
  double cdf_n = 0.0;                             // eq. (19): max over points of |CDF vector|
  int cdf_n_spot = -1;                            // spot index attaining cdf_n (-1: none)
  int faults = 0;
  int occluded = 0;      // spots whose beam the robot itself blocks this cycle (coverage lost)
  int forced_spot = -1;  // first spot counted at d_min (minimum range, fold-back, unexplained jump), -1: none
};

// Allocation-free. `readings` has one entry per spot of the cell's table; `memory` is carried from cycle to
// cycle (a fresh SpotMemory for the first).
void evaluate_detections(const CellModel& cell, const KinematicsData& data, const WireSegments& segments,
                         std::span<const SpotDistance> readings, const DetectionWindows& windows,
                         SpotMemory& memory, DetectionResult& out);

// The same without memory (and so without a reading lag): every jump is unexplained.
void evaluate_detections(const CellModel& cell, const KinematicsData& data, const WireSegments& segments,
                         std::span<const SpotDistance> readings, DetectionResult& out);

// The margin, in metres, by which a reading of `distance` with standard deviation `sigma` may differ from
// the model's expected range and still be explained by it.
double explained_margin(const DetectionParams& params, double sigma) noexcept;

// The fate of one reading against the expected beam (model mode), and the distance at which a counted
// reading enters the field (d_min for forced ones). `steady_fate` is the spot's SpotMemory entry.
struct ReadingVerdict {
  PointFate fate = PointFate::kFault;
  double distance = 0.0;
  bool forced = false;  // counted at d_min: below d_min, fold-back or unexplained jump
};
// The nearest range the model expected along a beam over the past cycles of the reading lag (kNoHit:
// nothing, or no past cycle kept), and what it met there.
struct RecentNearest {
  double range_m = kNoHit;
  BeamTarget target = BeamTarget::kNothing;
};
// `recent` only widens the "blocked" rule: a reading whose value may be from a cycle in which the robot or a
// fixture was expected within d_min is that blocker. The other rules compare with this cycle's beam, so
// that a person in front of the cell is never taken for a range the cell had earlier.
ReadingVerdict classify_reading(const DetectionParams& params, const SpotDistance& reading,
                                const ExpectedBeam& beam, PointFate steady_fate,
                                RecentNearest recent = {}) noexcept;

// The shortest reading after which "nothing in range" may be a hand on the sensor: on the fold-back branch
// of a Sharp GP2Y0A21 a body 3-6 cm away reads 0.30-0.60 m and one at contact reads like an empty beam, while
// a body at 8-14 cm reads 0.14-0.25 m (docs/sensing.md, "Covered spots").
inline constexpr double kCoveredFrom = 0.30;  // m

// The covered-spot rule (model mode, DetectionParams::covered_hold with fold_back_range): a fold-back suspect
// spot whose reading rose within the band from kCoveredFrom to the fold-back range and then goes straight to
// "nothing in range", while the robot stands still, may have a hand on it. While it keeps reading nothing,
// evaluate_detections counts a person at d_min on it, forced (the protective stop holds), as long as another
// spot counts a person within kCoveredReach of it or a spot is faulty; it is clear once neither has been so
// for kCoverWindow, or once it reads anything else. Returns whether the spot is covered this cycle;
// `covered` is its SpotMemory entry, `near_before` its last_near.
bool covered_spot_rule(const DetectionParams& params, const ReadingVerdict& verdict, bool suspect,
                       bool near_before, bool& covered) noexcept;

// The fold-back suspicion of a spot (DetectionParams::fold_back_range, model mode) after this cycle's
// verdict: set by a person counted at d_min or by a fault; while set, a person reading within the range
// counts at d_min too (not forced: it keeps the level high and the evasion acting, but a new stop needs a new
// cause); cleared by nothing in range, a reading beyond the range or one the model explains as the cell or
// the robot; an occluded spot rules nothing out. Off (range 0): never set. Returns the verdict to use.
ReadingVerdict follow_fold_back(const DetectionParams& params, const ReadingVerdict& verdict,
                                bool& suspect) noexcept;

}  // namespace cellguard::control
