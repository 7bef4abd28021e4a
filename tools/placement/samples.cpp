#include "tools/placement/samples.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>

#include "control/beam_model.hpp"
#include "control/kinematics.hpp"
#include "drivers/simcell/distance.hpp"
#include "drivers/simcell/random.hpp"

namespace cellguard::placement {

namespace {

constexpr int kMaxDraws = 10000;

// The std:: distributions differ between standard libraries; the top 53 bits of the engine do not.
double uniform(std::mt19937_64& engine, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(engine() >> 11) * 0x1.0p-53);
}

void draw_joints(const control::RobotModel& robot, std::mt19937_64& engine, Sample& sample) {
  for (int j = 0; j < control::kNumJoints; ++j) {
    sample.q[j] = uniform(engine, robot.joints[j].lower, robot.joints[j].upper);
  }
}

// A close approach: a target at a gap from a random point of a random capsule on a link beyond the column
// (those are what moves near people's hands), the person standing 0.3-0.7 m from it horizontally, facing
// it, and one hand on it. Targets below kLowestHand, or that the arm does not reach, are drawn again.
constexpr double kLowestHand = 0.20;                  // m above the floor
constexpr double kHandOnTarget = 0.01;                // m
constexpr double kStanceFromTarget[] = {0.30, 0.70};  // m, horizontally

// The capsules a close target may be near: those of close_links, or of every link beyond the column.
std::vector<std::size_t> close_capsules(const control::RobotModel& robot, const PersonRegion& region) {
  std::vector<int> frames;
  for (const std::string& link : region.close_links) {
    const int frame = robot.frame_index(link);
    if (frame < 0) throw std::invalid_argument("placement: person.close_links: no link named " + link);
    frames.push_back(frame);
  }
  std::vector<std::size_t> eligible;
  for (std::size_t c = 0; c < robot.capsules.size(); ++c) {
    const int frame = robot.capsules[c].frame;
    if (frames.empty() ? frame >= 2 : std::find(frames.begin(), frames.end(), frame) != frames.end())
      eligible.push_back(c);
  }
  if (region.close_reach > 0.0 && eligible.empty()) {
    throw std::invalid_argument("placement: person.close_links: those links have no collision capsule");
  }
  return eligible;
}

Sample draw_close(const control::RobotModel& robot, const PersonRegion& region,
                  const std::vector<std::size_t>& eligible, std::span<const control::JointVector> poses,
                  std::mt19937_64& engine) {
  Sample sample;
  sample.close = true;
  for (int attempt = 0; attempt < kMaxDraws; ++attempt) {
    if (poses.empty()) {
      draw_joints(robot, engine, sample);
    } else {
      sample.q =
          poses[std::min(poses.size() - 1, static_cast<std::size_t>(uniform(engine, 0.0, 1.0) *
                                                                    static_cast<double>(poses.size())))];
    }
    control::KinematicsData data;
    control::update_kinematics(robot, sample.q, control::JointVector::Zero(), data);
    const auto pick =
        std::min(eligible.size() - 1, static_cast<std::size_t>(uniform(engine, 0.0, 1.0) * eligible.size()));
    const control::Capsule& capsule = robot.capsules[eligible[pick]];
    const control::Transform& frame = data.frame[static_cast<std::size_t>(capsule.frame)];
    const control::Vector3 a = frame * capsule.a;
    const control::Vector3 b = frame * capsule.b;
    const control::Vector3 on_axis = a + uniform(engine, 0.0, 1.0) * (b - a);
    // A direction uniform on the sphere (z uniform, azimuth uniform).
    const double z = uniform(engine, -1.0, 1.0);
    const double phi = uniform(engine, -3.141592653589793, 3.141592653589793);
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const control::Vector3 direction(rho * std::cos(phi), rho * std::sin(phi), z);
    const double gap = uniform(engine, region.close_gap_min_m, region.close_gap_max_m);
    const control::Vector3 target = on_axis + (capsule.radius + gap) * direction;
    const double stance_angle = uniform(engine, -3.141592653589793, 3.141592653589793);
    const double stance = uniform(engine, kStanceFromTarget[0], kStanceFromTarget[1]);
    sample.pose.position =
        target.head<2>() + stance * Eigen::Vector2d(std::cos(stance_angle), std::sin(stance_angle));
    sample.pose.heading = (target.head<2>() - sample.pose.position).normalized();
    sample.dimensions.stature_m = uniform(engine, region.stature_min_m, region.stature_max_m);
    const auto arm = uniform(engine, 0.0, 1.0) < 0.5 ? simcell::Arm::kLeft : simcell::Arm::kRight;
    if (target.z() < kLowestHand) continue;
    const auto side = static_cast<std::size_t>(arm);
    sample.pose.hand = {control::Vector3::Zero(), control::Vector3::Zero()};
    sample.pose.hand_set = {false, false};
    sample.pose.hand[side] = simcell::reaching_hand(sample.dimensions, sample.pose, arm, target);
    sample.pose.hand_set[side] = true;
    if ((sample.pose.hand[side] - target).norm() <= kHandOnTarget) return sample;
  }
  throw std::invalid_argument("placement: no close approach found whose hand reaches its target");
}

// `kind`: whether the sample is a close approach, or empty to draw that too (the first draw of a sample;
// a sample drawn again keeps its kind, so that redraws do not change the close share).
Sample draw(const control::RobotModel& robot, const PersonRegion& region,
            const std::vector<std::size_t>& close_eligible, std::span<const control::JointVector> close_poses,
            std::mt19937_64& engine, std::optional<bool> kind) {
  // Drawn first and only with a close share, so that the samples of a set-up without it stay as they were
  // (and drawn on a redraw too, so that a set-up of close approaches only keeps its stream).
  if (region.close_reach > 0.0) {
    const bool close = uniform(engine, 0.0, 1.0) < region.close_reach;
    if (kind.value_or(close)) return draw_close(robot, region, close_eligible, close_poses, engine);
  }
  Sample sample;
  draw_joints(robot, engine, sample);
  // Uniform over the annulus' area: the radius goes with the square root.
  const double r2 =
      uniform(engine, region.radius_min_m * region.radius_min_m, region.radius_max_m * region.radius_max_m);
  const double radius = std::sqrt(r2);
  const double azimuth = uniform(engine, region.azimuth_min_rad, region.azimuth_max_rad);
  const double heading = uniform(engine, -3.141592653589793, 3.141592653589793);
  sample.pose.position = {radius * std::cos(azimuth), radius * std::sin(azimuth)};
  sample.pose.heading = {std::cos(heading), std::sin(heading)};
  sample.dimensions.stature_m = uniform(engine, region.stature_min_m, region.stature_max_m);
  // Drawn last and only with a reach share, so that the dummy's samples stay those of a set-up without it.
  if (region.reach > 0.0 && uniform(engine, 0.0, 1.0) < region.reach) {
    const auto arm = uniform(engine, 0.0, 1.0) < 0.5 ? simcell::Arm::kLeft : simcell::Arm::kRight;
    control::KinematicsData data;
    control::update_kinematics(robot, sample.q, control::JointVector::Zero(), data);
    const control::Vector3 tool = data.frame[control::kTcpFrame].translation();
    const Eigen::Vector2d towards = tool.head<2>() - sample.pose.position;
    if (towards.norm() > 1e-6) sample.pose.heading = towards.normalized();
    const auto side = static_cast<std::size_t>(arm);
    sample.pose.hand[side] = simcell::reaching_hand(sample.dimensions, sample.pose, arm, tool);
    sample.pose.hand_set[side] = true;
  }
  return sample;
}

// The robot's capsules at the sample's joints and the person's, both in the base frame.
struct PlacedSample {
  control::RobotEnvelope envelope;
  simcell::PersonCapsules person;
};

PlacedSample place(const control::RobotModel& robot, const Sample& sample) {
  control::KinematicsData data;
  control::update_kinematics(robot, sample.q, control::JointVector::Zero(), data);
  PlacedSample placed;
  control::place_envelope(robot, data, placed.envelope);
  simcell::person_capsules(sample.dimensions, sample.pose, placed.person);
  return placed;
}

bool admissible(const control::RobotModel& robot, const Sample& sample) {
  const auto [envelope, person] = place(robot, sample);
  for (int c = 0; c < envelope.count; ++c) {
    // The base and the first link stand on the floor; the links beyond may not reach below it.
    const bool on_floor = robot.capsules[static_cast<std::size_t>(c)].frame <= 1;
    if (!on_floor && std::min(envelope.a[c].z(), envelope.b[c].z()) < envelope.radius[c]) return false;
    const simcell::CapsuleShape link{envelope.a[c], envelope.b[c], envelope.radius[c]};
    for (const simcell::CapsuleShape& body : person) {
      if (simcell::capsule_capsule_distance(link, body) <= 0.0) return false;
    }
  }
  return true;
}

}  // namespace

double person_link_distance(const control::RobotModel& robot, const Sample& sample) {
  const auto [envelope, person] = place(robot, sample);
  double nearest = std::numeric_limits<double>::infinity();
  for (int c = 0; c < envelope.count; ++c) {
    if (robot.capsules[static_cast<std::size_t>(c)].frame == control::kBaseFrame) continue;
    const simcell::CapsuleShape link{envelope.a[c], envelope.b[c], envelope.radius[c]};
    for (const simcell::CapsuleShape& body : person) {
      nearest = std::min(nearest, simcell::capsule_capsule_distance(link, body));
    }
  }
  return nearest;
}

std::vector<Sample> generate_samples(const control::RobotModel& robot, const PersonRegion& region, int count,
                                     std::uint64_t seed, SampleSet set,
                                     std::span<const control::JointVector> close_poses) {
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(std::max(count, 0)));
  const std::uint64_t set_seed = simcell::derive_seed(seed, static_cast<std::uint64_t>(set));
  const std::vector<std::size_t> close_eligible = close_capsules(robot, region);
  for (int i = 0; i < count; ++i) {
    std::mt19937_64 engine(simcell::derive_seed(set_seed, static_cast<std::uint64_t>(i)));
    int draws = 0;
    Sample sample = draw(robot, region, close_eligible, close_poses, engine, std::nullopt);
    const bool close = sample.close;
    while (!admissible(robot, sample)) {
      if (++draws == kMaxDraws) {
        throw std::invalid_argument("placement: the person region leaves no room next to the robot");
      }
      sample = draw(robot, region, close_eligible, close_poses, engine, close);
    }
    samples.push_back(sample);
  }
  return samples;
}

}  // namespace cellguard::placement
