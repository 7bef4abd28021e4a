#include "control/detection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cellguard::control {
namespace {

ReadingVerdict counted(double distance, bool forced) noexcept {
  return {PointFate::kCounted, distance, forced};
}

bool is_usable_distance(double distance) noexcept { return std::isfinite(distance) && distance >= 0.0; }

PointFate fate_of(BeamTarget target) noexcept {
  switch (target) {
    case BeamTarget::kRobot:
      return PointFate::kSelf;
    case BeamTarget::kObstacle:
      return PointFate::kKnownObstacle;
    case BeamTarget::kNothing:
      break;
  }
  return PointFate::kCounted;
}

// A distance at or beyond d_min against the expected beam.
ReadingVerdict classify_distance(const ExpectedBeam& beam, double distance, double margin) noexcept {
  if (distance < beam.nearest_m - margin) return counted(distance, false);  // in front of the cell: a person
  if (distance <= beam.farthest_m + margin) return {fate_of(beam.target_near(distance)), distance, false};
  // Farther than anything the model expects. Behind the robot's own body the beam cannot see: that
  // reading is an alias (fold-back of a link close by). Behind a fixture it is unexplained: a person.
  if (beam.nearest_target == BeamTarget::kRobot) return {PointFate::kOccluded, distance, false};
  return counted(distance, false);
}

// The paper's point filter (detection.mode: paper): the reconstructed point against the known obstacles'
// hulls and the robot's capsules; readings below d_min, fold-back and jumps always count at d_min.
ReadingVerdict paper_verdict(const CellModel& cell, const KinematicsData& data, const Spot& spot,
                             const SpotDistance& reading) noexcept {
  const DetectionParams& params = cell.detection;
  switch (reading.kind) {
    case ReadingKind::kFault:
      return {PointFate::kFault, 0.0, false};
    case ReadingKind::kNothingInRange:
      return {PointFate::kNoReading, 0.0, false};
    case ReadingKind::kMinimumRange:
    case ReadingKind::kImplausibleJump:
      return counted(params.d_min, true);
    case ReadingKind::kValid:
      break;
  }
  if (!is_usable_distance(reading.distance)) return {PointFate::kFault, 0.0, false};
  if (reading.distance < params.d_min) return counted(params.d_min, true);
  const Vector3 position = reconstruct_point(data, spot, reading.distance);
  const bool on_obstacle = std::any_of(cell.obstacles.begin(), cell.obstacles.end(), [&](const auto& o) {
    return contains(o, position, params.obstacle_tolerance);
  });
  if (on_obstacle) return {PointFate::kKnownObstacle, reading.distance, false};
  if (on_robot(cell.robot, data, position, params.self_margin))
    return {PointFate::kSelf, reading.distance, false};
  return counted(reading.distance, false);
}

// Records this cycle's expected beam of spot `i` in the memory's ring.
void remember(SpotMemory& memory, int i, const ExpectedBeam& beam) noexcept {
  memory.nearest_m[i][memory.newest] = beam.nearest_m;
  memory.nearest_target[i][memory.newest] = beam.nearest_target;
}

// The nearest range the model expected over the past cycles of the reading lag, and what it was.
RecentNearest recent_nearest(const SpotMemory& memory, int lag_cycles, int i) noexcept {
  RecentNearest recent;
  const int past = std::min(lag_cycles, memory.held - 1);
  for (int k = 1; k <= past; ++k) {
    const int at = (memory.newest - k + kExpectationHistory) % kExpectationHistory;
    if (memory.nearest_m[i][at] < recent.range_m) {
      recent.range_m = memory.nearest_m[i][at];
      recent.target = memory.nearest_target[i][at];
    }
  }
  return recent;
}

}  // namespace

int reading_lag_cycles(double reading_lag_s, double period_s) noexcept {
  if (!(reading_lag_s > 0.0) || !(period_s > 0.0)) return 0;
  const double cycles = std::ceil(reading_lag_s / period_s - 1e-9);
  return static_cast<int>(std::min<double>(cycles, kExpectationHistory - 1));
}

double explained_margin(const DetectionParams& params, double sigma) noexcept {
  const double s = std::isfinite(sigma) && sigma > 0.0 ? sigma : 0.0;
  return params.k_sigma * std::sqrt(s * s + params.model_sigma * params.model_sigma);
}

ReadingVerdict classify_reading(const DetectionParams& params, const SpotDistance& reading,
                                const ExpectedBeam& beam, PointFate steady_fate,
                                RecentNearest recent) noexcept {
  const double margin = explained_margin(params, reading.sigma);
  // The model expects the robot or a fixture within the minimum range, now or within the reading's lag
  // (the value may show the arm where it was): whatever the sensor reads is that blocker (a fold-back alias
  // reads like 0.3-0.6 m). Nothing behind it can be seen this cycle.
  const bool recent_is_nearer = recent.range_m < beam.nearest_m;
  const double blocker_m = recent_is_nearer ? recent.range_m : beam.nearest_m;
  const BeamTarget blocker_target = recent_is_nearer ? recent.target : beam.nearest_target;
  const bool blocked = blocker_m <= params.d_min + margin;
  const PointFate blocker =
      blocker_target == BeamTarget::kRobot ? PointFate::kOccluded : PointFate::kKnownObstacle;
  switch (reading.kind) {
    case ReadingKind::kFault:
      return {PointFate::kFault, 0.0, false};
    case ReadingKind::kNothingInRange:
      return {PointFate::kNoReading, 0.0, false};
    case ReadingKind::kMinimumRange:
      return blocked ? ReadingVerdict{blocker, params.d_min, false} : counted(params.d_min, true);
    case ReadingKind::kValid:
      if (!is_usable_distance(reading.distance)) return {PointFate::kFault, 0.0, false};
      if (blocked) return {blocker, reading.distance, false};
      if (reading.distance < params.d_min) return counted(params.d_min, true);
      return classify_distance(beam, reading.distance, margin);
    case ReadingKind::kImplausibleJump: {
      if (blocked) return {blocker, params.d_min, false};
      // A jump the model explains on both sides (from a reading of the cell to a reading of the cell, e.g.
      // a beam sliding off a table edge onto the floor) is the cell's own edge. Any other may be a body
      // that came inside the fold-back zone: it counts at d_min.
      if (is_usable_distance(reading.distance) && reading.distance >= params.d_min &&
          steady_fate != PointFate::kCounted) {
        // A jump to beyond the range ("nothing in range") is explained when a ray of the beam expects
        // nothing within the range either, e.g. a link of the robot that moved out of the beam.
        if (reading.distance > params.max_range) {
          if (beam.farthest_m > params.max_range - margin) return {PointFate::kNoReading, 0.0, false};
        } else {
          const ReadingVerdict verdict = classify_distance(beam, reading.distance, margin);
          if (verdict.fate != PointFate::kCounted) return verdict;
        }
      }
      return counted(params.d_min, true);
    }
  }
  return {PointFate::kFault, 0.0, false};  // an unknown kind is never "no obstacle"
}

ReadingVerdict follow_fold_back(const DetectionParams& params, const ReadingVerdict& verdict,
                                bool& suspect) noexcept {
  const bool on = params.fold_back_range > 0.0;
  // A person at d_min sets it; so does a fault, during which a body may have come in unseen.
  if ((verdict.fate == PointFate::kCounted && verdict.forced) || verdict.fate == PointFate::kFault) {
    suspect = on;
    return verdict;
  }
  if (!on) suspect = false;
  // Occluded: the spot has no view this cycle (or reads farther than the robot it expects, as a body in
  // front of that link within the fold-back zone would), which rules nothing out.
  if (!suspect || verdict.fate == PointFate::kOccluded) return verdict;
  if (verdict.fate == PointFate::kCounted && verdict.distance <= params.fold_back_range) {
    // Counted at d_min but not forced: the level rises and evasion acts; a new stop needs a new cause.
    return counted(params.d_min, false);
  }
  suspect = false;
  return verdict;
}

// On the fold-back branch a suspect spot's person reading from kCoveredFrom to the fold-back range may be a
// body within a few centimetres; while such readings rise, it may be closing in: if nothing in range
// follows, a hand may be on the sensor (covered_spot_rule).
void follow_cover_band(const DetectionParams& params, const ReadingVerdict& verdict,
                       const SpotDistance& reading, bool robot_still, int cover_window_cycles, int i,
                       SpotMemory& memory) noexcept {
  const bool suspect = memory.fold_back_suspect[i];
  // Only while the robot stands still do the readings move with the person alone: a moving arm changes
  // them by itself (its own motion past an arm or a torso at 0.3-0.6 m).
  const bool in_band = robot_still && suspect && verdict.fate == PointFate::kCounted && !verdict.forced &&
                       reading.kind == ReadingKind::kValid && reading.distance >= kCoveredFrom &&
                       reading.distance <= params.fold_back_range;
  if (in_band) {
    // The first reading in the band after anything but a forced one is where the body stands, not a rise.
    if (memory.near_reading[i] == 0.0) memory.near_reading[i] = reading.distance;
    const bool rose = reading.distance >= memory.near_reading[i] + kCoverRise;
    memory.since_rise[i] = rose ? 0 : std::min(memory.since_rise[i] + 1, kNeverRose);
    if (rose || reading.distance < memory.near_reading[i]) memory.near_reading[i] = reading.distance;
  } else if (verdict.fate == PointFate::kCounted && verdict.forced) {
    memory.near_reading[i] = params.d_min;  // the first reading in the band is a rise from here
    memory.since_rise[i] = kNeverRose;
  } else if (!memory.covered[i]) {
    memory.near_reading[i] = 0.0;
    memory.since_rise[i] = kNeverRose;
  }
  memory.last_near[i] = in_band && memory.since_rise[i] <= cover_window_cycles;
}

bool covered_spot_rule(const DetectionParams& params, const ReadingVerdict& verdict, bool suspect,
                       bool near_before, bool& covered) noexcept {
  // A reading that is not "nothing in range" ends it (and so does the fold-back range 0: off).
  if (!params.covered_hold || !(params.fold_back_range > 0.0) || verdict.fate != PointFate::kNoReading) {
    covered = false;
    return false;
  }
  covered = covered || (suspect && near_before);
  return covered;
}

void evaluate_detections(const CellModel& cell, const KinematicsData& data, const WireSegments& segments,
                         std::span<const SpotDistance> readings, const DetectionWindows& windows,
                         SpotMemory& memory, DetectionResult& out) {
  const DetectionParams& params = cell.detection;
  out.count = 0;
  out.cdf_n = 0.0;
  out.cdf_n_spot = -1;
  out.faults = 0;
  out.occluded = 0;
  out.forced_spot = -1;
  for (Vector3& v : out.link_vector) v.setZero();

  const int n = std::min<int>(static_cast<int>(readings.size()), static_cast<int>(cell.spots.spots.size()));
  RobotEnvelope envelope;
  if (params.mode == DetectionMode::kModel) {
    place_envelope(cell.robot, data, envelope);
    memory.newest = (memory.newest + 1) % kExpectationHistory;
    memory.held = std::min(memory.held + 1, kExpectationHistory);
  }
  // The segments' invariants once for every point of the cycle.
  std::array<PreparedSegment, kMaxWireSegments> prepared;
  const int segment_count = std::min(segments.count, kMaxWireSegments);
  for (int s = 0; s < segment_count; ++s) prepared[s] = prepare_segment(segments.segment[s]);
  const std::span<const PreparedSegment> field_segments(prepared.data(),
                                                        static_cast<std::size_t>(segment_count));
  const auto add_point = [&](int i, const ReadingVerdict& verdict) {
    const Spot& spot = cell.spots.spots[i];
    DetectedPoint& p = out.point[out.count++];
    p.spot = i;
    p.frame = spot.frame;
    p.position = reconstruct_point(data, spot, verdict.distance);
    p.forced = verdict.forced;
    if (verdict.forced && (out.forced_spot < 0 || i < out.forced_spot)) out.forced_spot = i;
    p.field = danger_field(field_segments, p.position, params.gains);
    out.link_vector[spot.frame] += p.field.vector;
    const double magnitude = p.field.vector.norm();
    if (magnitude > out.cdf_n) {
      out.cdf_n = magnitude;
      out.cdf_n_spot = i;
    }
  };
  std::array<bool, kMaxSpots> covered_now{};
  const bool robot_still = data.qd.cwiseAbs().maxCoeff() <= kCoverStill;
  for (int i = 0; i < n; ++i) {
    const Spot& spot = cell.spots.spots[i];
    const SpotDistance& reading = readings[i];
    ReadingVerdict verdict;
    if (params.mode == DetectionMode::kPaper) {
      verdict = paper_verdict(cell, data, spot, reading);
      out.expected_m[i] = std::numeric_limits<double>::quiet_NaN();
    } else {
      const ExpectedBeam beam = expect_beam(cell.robot, envelope, cell.obstacles, data, spot, params.beam);
      remember(memory, i, beam);
      verdict = classify_reading(params, reading, beam, memory.steady_fate[i],
                                 recent_nearest(memory, windows.reading_lag_cycles, i));
      covered_now[i] = covered_spot_rule(params, verdict, memory.fold_back_suspect[i],
                                         robot_still && memory.last_near[i], memory.covered[i]);
      follow_cover_band(params, verdict, reading, robot_still, windows.cover_window_cycles, i, memory);
      // A covered spot stays suspect; what it becomes is decided once the other spots are known (below).
      if (!covered_now[i]) verdict = follow_fold_back(params, verdict, memory.fold_back_suspect[i]);
      out.expected_m[i] = beam.range[0];
    }
    if (reading.kind != ReadingKind::kImplausibleJump) {
      // A fault leaves nothing known about the spot: what follows it counts as after a person.
      memory.steady_fate[i] = verdict.fate == PointFate::kFault ? PointFate::kCounted : verdict.fate;
    }
    out.fate[i] = verdict.fate;
    if (verdict.fate == PointFate::kFault) {
      ++out.faults;
      continue;
    }
    if (verdict.fate == PointFate::kOccluded) ++out.occluded;
    if (verdict.fate != PointFate::kCounted) continue;
    add_point(i, verdict);
  }
  // Covered spots: a person at d_min on each while someone is still counted within kCoveredReach of it, or
  // a spot is faulty (the hand on the sensor belongs to a person the other spots see, and a faulty spot may
  // be seeing him). Only once that has lasted cover_window_cycles in a row is the spot clear: one cycle in
  // which the other spots lose the person does not end it.
  const int others = out.count;
  for (int i = 0; i < n; ++i) {
    if (!covered_now[i]) continue;
    const Vector3 origin = spot_origin(data, cell.spots.spots[i]);
    bool someone = out.faults > 0;
    for (int k = 0; k < others && !someone; ++k) {
      someone = (out.point[k].position - origin).norm() <= kCoveredReach;
    }
    memory.covered_quiet[i] = someone ? 0 : memory.covered_quiet[i] + 1;
    if (memory.covered_quiet[i] <= windows.cover_window_cycles) {
      out.fate[i] = PointFate::kCounted;
      memory.steady_fate[i] = PointFate::kCounted;
      add_point(i, {PointFate::kCounted, params.d_min, true});
    } else {
      memory.covered[i] = false;
      memory.covered_quiet[i] = 0;
      memory.fold_back_suspect[i] = false;
      memory.last_near[i] = false;
    }
  }
  // Spots without a reading this cycle (table longer than the frame) are faults, never "no obstacle".
  for (int i = n; i < static_cast<int>(cell.spots.spots.size()); ++i) {
    out.fate[i] = PointFate::kFault;
    out.expected_m[i] = std::numeric_limits<double>::quiet_NaN();
    ++out.faults;
  }
}

void evaluate_detections(const CellModel& cell, const KinematicsData& data, const WireSegments& segments,
                         std::span<const SpotDistance> readings, DetectionResult& out) {
  SpotMemory memory;
  evaluate_detections(cell, data, segments, readings, DetectionWindows{}, memory, out);
}

}  // namespace cellguard::control
