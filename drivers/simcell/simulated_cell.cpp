#include "drivers/simcell/simulated_cell.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "control/point_filters.hpp"
#include "drivers/simcell/distance.hpp"
#include "drivers/simcell/random.hpp"
#include "drivers/simcell/sharp_curve.hpp"

namespace cellguard::simcell {
namespace {

// True when the ray passes within the sphere closer than max_t (a cheap cull before the exact tests).
bool may_hit(const Ray& ray, const Vector3& centre, double radius, double max_t) noexcept {
  const double t = ray_sphere(ray, centre, radius);
  return t < max_t;
}

}  // namespace

cyclelog::BodyPart body_part(std::size_t part) noexcept {
  switch (static_cast<PersonCapsule>(part)) {
    case PersonCapsule::kHead:
      return cyclelog::BodyPart::kHead;
    case PersonCapsule::kTorsoCentre:
    case PersonCapsule::kTorsoLeft:
    case PersonCapsule::kTorsoRight:
      return cyclelog::BodyPart::kTorso;
    case PersonCapsule::kLegLeft:
    case PersonCapsule::kLegRight:
      return cyclelog::BodyPart::kLeg;
    case PersonCapsule::kArmLeft:
    case PersonCapsule::kArmRight:
      return cyclelog::BodyPart::kArm;
  }
  return cyclelog::BodyPart::kArm;  // the carried board (kPersonCapsules)
}

cyclelog::TruthHit truth_of(const RayHit& hit) noexcept {
  switch (hit.kind) {
    case HitKind::kNone:
      return cyclelog::TruthHit::kNone;
    case HitKind::kRobot:
      return cyclelog::TruthHit::kRobot;
    case HitKind::kObject:
      return cyclelog::TruthHit::kCell;
    case HitKind::kBoard:
      return cyclelog::TruthHit::kPersonArm;
    case HitKind::kPerson:
      break;
  }
  switch (body_part(hit.part)) {
    case cyclelog::BodyPart::kHead:
      return cyclelog::TruthHit::kPersonHead;
    case cyclelog::BodyPart::kTorso:
      return cyclelog::TruthHit::kPersonTorso;
    case cyclelog::BodyPart::kArm:
      return cyclelog::TruthHit::kPersonArm;
    case cyclelog::BodyPart::kLeg:
      return cyclelog::TruthHit::kPersonLeg;
  }
  return cyclelog::TruthHit::kPersonArm;
}

SimulatedCell::SimulatedCell(const Scenario& scenario, const control::SpotTable& spots,
                             const control::RobotModel& robot, std::uint64_t seed, const SensorParams& sensor)
    : spots_(spots.spots) {
  if (spots_.size() > control::kMaxSpots) {
    throw std::invalid_argument("more than " + std::to_string(control::kMaxSpots) + " spots");
  }
  if (robot.capsules.size() > kMaxRobotCapsules) {
    throw std::invalid_argument("robot model has more than " + std::to_string(kMaxRobotCapsules) +
                                " capsules");
  }
  if (scenario.people.size() > kMaxPeople || scenario.objects.size() > kMaxObjects) {
    throw std::invalid_argument("scenario has more people or objects than the simulator holds");
  }
  robot_count_ = robot.capsules.size();
  std::copy(robot.capsules.begin(), robot.capsules.end(), robot_local_.begin());

  sensors_.reserve(spots_.size());
  for (std::size_t i = 0; i < spots_.size(); ++i) {
    const control::Spot& spot = spots_[i];
    if (spot.frame < 0 || spot.frame >= control::kNumFrames) {
      throw std::invalid_argument("spot " + std::to_string(spot.id) + ": frame index out of range");
    }
    // Each spot draws from its own stream, keyed by its position in the table.
    sensors_.emplace_back(sensor, derive_seed(seed, i));
    host_mask_[i] = control::host_capsules(robot, spot);
  }
  for (const FaultSpec& fault : scenario.faults) {
    const auto it = std::find_if(spots_.begin(), spots_.end(),
                                 [&](const control::Spot& s) { return s.id == fault.spot_id; });
    if (it == spots_.end()) {
      throw std::invalid_argument(fault.where + ": spot: " + std::to_string(fault.spot_id) +
                                  " is not in the spot table");
    }
    try {
      sensors_[static_cast<std::size_t>(it - spots_.begin())].add_fault(fault.window);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fault.where + ": spot: " + e.what());
    }
  }
  tracks_.reserve(scenario.people.size());
  for (const PersonSpec& person : scenario.people) {
    tracks_.emplace_back(person);
  }
  objects_.reserve(scenario.objects.size());
  for (const ObjectSpec& object : scenario.objects) {
    objects_.push_back(object.hull);
  }
  sample_.count = spots_.size();
  sample_.true_distance_m.fill(kNoHit);
}

RayHit SimulatedCell::cast(const Ray& ray, std::uint32_t ignored_robot_capsules,
                           double max_distance_m) const noexcept {
  RayHit best;
  best.distance_m = max_distance_m;  // nearer hits only: lets the bounds cull whole people
  const auto consider = [&](double t, HitKind kind, std::size_t index, std::size_t part = 0) {
    if (t < best.distance_m) {
      best = {t, kind, index, part};
    }
  };
  for (std::size_t p = 0; p < tracks_.size(); ++p) {
    if (!may_hit(ray, person_bounds_[p].centre, person_bounds_[p].radius, best.distance_m)) {
      continue;
    }
    for (std::size_t part = 0; part < kPersonCapsules; ++part) {
      consider(ray_capsule(ray, person_capsules_[p][part]), HitKind::kPerson, p, part);
    }
    if (has_board_[p]) {
      consider(ray_box(ray, boards_[p]), HitKind::kBoard, p, kPersonCapsules);
    }
  }
  for (std::size_t c = 0; c < robot_count_; ++c) {
    if ((ignored_robot_capsules & (1u << c)) == 0) {
      // The link capsules are a conservative envelope: a spot near a joint can lie inside a neighbouring
      // link's capsule without touching the link itself, so a ray starting inside one does not see it.
      const double t = ray_capsule(ray, robot_capsules_[c]);
      if (t > 0.0) {
        consider(t, HitKind::kRobot, c);
      }
    }
  }
  for (std::size_t o = 0; o < objects_.size(); ++o) {
    consider(ray_hull(ray, objects_[o]), HitKind::kObject, o);
  }
  if (best.kind == HitKind::kNone) {
    best.distance_m = kNoHit;
  }
  return best;
}

const CellSample& SimulatedCell::step(double t, const control::KinematicsData& kinematics) noexcept {
  for (std::size_t p = 0; p < tracks_.size(); ++p) {
    const PersonPose pose = tracks_[p].pose(t);
    tracks_[p].capsules(pose, person_capsules_[p]);
    has_board_[p] = tracks_[p].has_board();
    if (has_board_[p]) {
      boards_[p] = tracks_[p].board(pose);
    }
    // Bounding sphere around the body's mid-height: covers head, feet, reaching arms and a held board.
    const PersonDimensions& dims = tracks_[p].dimensions();
    Bound& bound = person_bounds_[p];
    bound.centre = Vector3(pose.position.x(), pose.position.y(), 0.5 * dims.stature_m);
    double radius = 0.0;
    for (const CapsuleShape& capsule : person_capsules_[p]) {
      radius = std::max({radius, (capsule.a - bound.centre).norm() + capsule.radius,
                         (capsule.b - bound.centre).norm() + capsule.radius});
    }
    if (has_board_[p]) {
      radius = std::max(
          radius, (boards_[p].pose.translation() - bound.centre).norm() + boards_[p].half_extents.norm());
    }
    bound.radius = radius;
  }
  for (std::size_t c = 0; c < robot_count_; ++c) {
    const control::Capsule& local = robot_local_[c];
    const control::Transform& frame = kinematics.frame[static_cast<std::size_t>(local.frame)];
    robot_capsules_[c] = {frame * local.a, frame * local.b, local.radius};
  }

  sample_.time_s = t;
  for (std::size_t i = 0; i < spots_.size(); ++i) {
    Ray ray;
    ray.origin = control::spot_origin(kinematics, spots_[i]);
    ray.direction = control::spot_direction(kinematics, spots_[i]);
    const RayHit hit = cast(ray, host_mask_[i], kSharpMaxRange);
    sample_.true_distance_m[i] = hit.distance_m;
    sample_.hit[i] = hit.kind;
    sample_.truth[i] = truth_of(hit);
    sample_.truth_separation_m[i] = is_person(sample_.truth[i])
                                        ? separation_from_robot(ray.origin + hit.distance_m * ray.direction)
                                        : std::numeric_limits<double>::quiet_NaN();
    sample_.counts[i] = sensors_[i].sample(t, hit.distance_m);
  }
  find_separations(kinematics);
  return sample_;
}

double SimulatedCell::separation_from_robot(const Vector3& point) const noexcept {
  const CapsuleShape at_point{point, point, 0.0};
  double nearest = kNoHit;
  for (std::size_t c = 0; c < robot_count_; ++c) {
    nearest = std::min(nearest, capsule_capsule_distance(at_point, robot_capsules_[c]));
  }
  return nearest;
}

void SimulatedCell::find_separations(const control::KinematicsData& kinematics) noexcept {
  ClosestApproach best;
  sample_.separation_by_region.fill(kNoHit);
  for (std::size_t p = 0; p < tracks_.size(); ++p) approach_of(p, best, &sample_.separation_by_region);
  sample_.approach_speed_mps = std::numeric_limits<double>::quiet_NaN();
  if (best.distance_m < kNoHit) {
    best.robot_frame = robot_local_[best.robot_capsule].frame;
    // The nearest pair's closest points: the robot's surface point and the direction from it to the
    // person's (a direction the cores leave undefined, where they meet, counts the point's whole speed).
    const CapsuleShape& link = robot_capsules_[best.robot_capsule];
    Vector3 robot_point;
    Vector3 towards_person;
    if (best.part == ClosestApproach::kBoardPart) {
      const ClosestPoints points = capsule_box_closest(link, boards_[best.person]);
      robot_point = points.on_first;
      towards_person = points.direction;
    } else {
      const ClosestPoints points = capsule_capsule_closest(person_capsules_[best.person][best.part], link);
      robot_point = points.on_second;
      towards_person = -points.direction;
    }
    const Vector3 velocity = control::point_velocity(kinematics, best.robot_frame, robot_point);
    sample_.approach_speed_mps =
        towards_person.squaredNorm() == 0.0 ? velocity.norm() : velocity.dot(towards_person);
  }
  closest_ = best;
}

void SimulatedCell::approach_of(std::size_t p, ClosestApproach& best,
                                std::array<double, cyclelog::kBodyParts>* regions) const noexcept {
  const auto consider = [&best, p, regions](double d, std::size_t part, std::size_t capsule) {
    if (regions != nullptr) {
      double& region = (*regions)[static_cast<std::size_t>(body_part(part))];
      region = std::min(region, d);
    }
    if (d < best.distance_m) {
      best.distance_m = d;
      best.person = p;
      best.part = part;
      best.robot_capsule = capsule;
      best.robot_frame = -1;  // filled in by the caller
    }
  };
  for (std::size_t c = 0; c < robot_count_; ++c) {
    const CapsuleShape& link = robot_capsules_[c];
    for (std::size_t part = 0; part < kPersonCapsules; ++part) {
      consider(capsule_capsule_distance(person_capsules_[p][part], link), part, c);
    }
    if (has_board_[p]) consider(capsule_box_distance(link, boards_[p]), ClosestApproach::kBoardPart, c);
  }
}

ClosestApproach SimulatedCell::closest_approach() const noexcept { return closest_; }

double SimulatedCell::person_separation(std::size_t p) const noexcept {
  ClosestApproach best;
  approach_of(p, best);
  return best.distance_m;
}

double SimulatedCell::true_min_separation() const noexcept { return closest_approach().distance_m; }

}  // namespace cellguard::simcell
