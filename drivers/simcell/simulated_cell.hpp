#pragma once
// The simulated cell: people walking through a scenario, fixed objects, the robot's own links, and the 20
// spots casting their rays into that scene and turning the true distance into the DAQ counts a real board
// would deliver. step() is allocation-free: everything is sized at construction.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "control/beam_model.hpp"
#include "control/kinematics.hpp"
#include "control/robot_model.hpp"
#include "control/spot_geometry.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/simcell/person_track.hpp"
#include "drivers/simcell/ray_cast.hpp"
#include "drivers/simcell/scenario.hpp"
#include "drivers/simcell/spot_sensor.hpp"

namespace cellguard::simcell {

inline constexpr std::size_t kMaxRobotCapsules = 32;

enum class HitKind : std::uint8_t { kNone, kPerson, kBoard, kObject, kRobot };

struct RayHit {
  double distance_m = kNoHit;
  HitKind kind = HitKind::kNone;
  std::size_t index = 0;  // person, object or robot capsule index
  std::size_t part = 0;   // a person hit's PersonCapsule; kPersonCapsules for its carried board (kBoard)
};

// The body region of a person's part (a PersonCapsule, or kPersonCapsules for the carried board, which
// counts as arm: the hands hold it).
cyclelog::BodyPart body_part(std::size_t part) noexcept;
// What a beam's hit is in the log's terms: person:<region>, robot, cell (objects and fixtures) or none.
cyclelog::TruthHit truth_of(const RayHit& hit) noexcept;
// A truth that is a person (any body region).
constexpr bool is_person(cyclelog::TruthHit truth) noexcept {
  return truth >= cyclelog::TruthHit::kPersonHead && truth <= cyclelog::TruthHit::kPersonLeg;
}

// Where a person and the robot are nearest: which person, which part of the body (a PersonCapsule, or
// kBoardPart for a carried board) and which robot capsule (and the frame it is fixed to).
struct ClosestApproach {
  static constexpr std::size_t kBoardPart = kPersonCapsules;
  double distance_m = kNoHit;  // +inf without people
  std::size_t person = 0;
  std::size_t part = 0;
  std::size_t robot_capsule = 0;
  int robot_frame = control::kBaseFrame;
};

// One step's output, in the order of the spot table.
struct CellSample {
  double time_s = 0.0;
  std::size_t count = 0;
  std::array<std::uint16_t, control::kMaxSpots> counts{};    // raw 12-bit codes
  std::array<double, control::kMaxSpots> true_distance_m{};  // +inf: nothing within the sensor's range
  std::array<HitKind, control::kMaxSpots> hit{};
  // The simulator's truth for the log (docs/simcell.md, "Truth"): what each beam hits first, ...
  std::array<cyclelog::TruthHit, control::kMaxSpots> truth{};
  // ... where a beam meets a person, that point's distance from the robot's surface (NaN: the beam meets
  // no person), ...
  std::array<double, control::kMaxSpots> truth_separation_m{};
  // ... the smallest surface distance of each body region (cyclelog::BodyPart order; the board is arm) of
  // any person to any robot capsule (+inf without people), ...
  std::array<double, cyclelog::kBodyParts> separation_by_region{kNoHit, kNoHit, kNoHit, kNoHit};
  // ... and the speed, from the joint speeds step() was given, of the robot surface point nearest to any
  // person along the direction from it to the person's nearest point: positive towards the person (m/s;
  // NaN without people).
  double approach_speed_mps = std::numeric_limits<double>::quiet_NaN();
};

class SimulatedCell {
 public:
  // Throws std::invalid_argument when the spot table, the robot's capsules or the scenario do not fit the
  // fixed capacities, or a fault names a spot id that is not in the table.
  SimulatedCell(const Scenario& scenario, const control::SpotTable& spots, const control::RobotModel& robot,
                std::uint64_t seed, const SensorParams& sensor = {});

  // Moves the scene to time t (non-decreasing between calls) with the robot at `kinematics` (from
  // update_kinematics, whose joint speeds give the approach speed), casts every spot's ray, samples every
  // sensor and finds the separations (CellSample).
  const CellSample& step(double t, const control::KinematicsData& kinematics) noexcept;
  const CellSample& last() const noexcept { return sample_; }

  // Smallest surface distance between any person (body capsules and carried board) and any robot capsule
  // at the last step; 0 when they touch, +inf without people.
  double true_min_separation() const noexcept;
  // The same for one person.
  double person_separation(std::size_t person) const noexcept;
  // The pair behind true_min_separation(): what of whom came nearest to which part of the robot.
  ClosestApproach closest_approach() const noexcept;

  // First hit of a ray in the scene of the last step. Robot capsules whose bit is set in
  // ignored_robot_capsules are left out, and so are robot capsules that contain the ray's origin (their
  // envelope is conservative; see cast()). Hits beyond max_distance_m are not reported.
  RayHit cast(const Ray& ray, std::uint32_t ignored_robot_capsules = 0,
              double max_distance_m = kNoHit) const noexcept;

  std::size_t spot_count() const noexcept { return spots_.size(); }
  std::size_t person_count() const noexcept { return tracks_.size(); }
  const PersonCapsules& person_capsules(std::size_t person) const noexcept {
    return person_capsules_[person];
  }
  const BoxShape& board(std::size_t person) const noexcept { return boards_[person]; }
  std::span<const CapsuleShape> robot_capsules() const noexcept {
    return {robot_capsules_.data(), robot_count_};
  }
  const SpotSensor& sensor(std::size_t spot_index) const noexcept { return sensors_[spot_index]; }
  // The spot's host capsules (control::host_capsules, the cell model's rule): its ray never meets them.
  std::uint32_t host_capsules(std::size_t spot_index) const noexcept { return host_mask_[spot_index]; }

 private:
  // Lowers `best` to person p's nearest pair where it is nearer (robot_frame left to the caller), and each
  // entry of `regions` (when given) to the nearest pair of that body region.
  void approach_of(std::size_t person, ClosestApproach& best,
                   std::array<double, cyclelog::kBodyParts>* regions = nullptr) const noexcept;
  // The separations of the scene just stepped: closest_, the sample's regions and approach speed.
  void find_separations(const control::KinematicsData& kinematics) noexcept;
  // The distance of `point` from the robot's surface (its capsules as step() placed them).
  double separation_from_robot(const Vector3& point) const noexcept;
  struct Bound {
    Vector3 centre = Vector3::Zero();
    double radius = 0.0;
  };

  std::vector<control::Spot> spots_;
  std::vector<SpotSensor> sensors_;
  std::array<std::uint32_t, control::kMaxSpots> host_mask_{};

  std::vector<PersonTrack> tracks_;
  std::array<PersonCapsules, kMaxPeople> person_capsules_{};
  std::array<Bound, kMaxPeople> person_bounds_{};
  std::array<BoxShape, kMaxPeople> boards_{};
  std::array<bool, kMaxPeople> has_board_{};

  std::vector<HullShape> objects_;

  std::array<control::Capsule, kMaxRobotCapsules> robot_local_{};
  std::array<CapsuleShape, kMaxRobotCapsules> robot_capsules_{};
  std::size_t robot_count_ = 0;

  CellSample sample_;
  ClosestApproach closest_;  // of the last step
};

}  // namespace cellguard::simcell
