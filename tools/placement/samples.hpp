#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "control/robot_model.hpp"
#include "drivers/simcell/person_model.hpp"
#include "tools/placement/placement_setup.hpp"

// Monte Carlo samples of the placement problem: a robot configuration and a person standing near it.
namespace cellguard::placement {

struct Sample {
  control::JointVector q = control::JointVector::Zero();
  simcell::PersonPose pose;
  simcell::PersonDimensions dimensions;
  bool close = false;  // a hand held near a link (PersonRegion::close_reach)
};

// The optimisation set and the validation set draw from independent streams of the same seed.
enum class SampleSet : std::uint64_t { kOptimisation = 0, kValidation = 1 };

// `count` samples: joints uniform within their limits, the person uniform over the region (or, in a share
// close_reach, standing where one hand reaches a point near a link). Each sample has
// its own seed (derived from seed, set and index), so a sample does not depend on how many are drawn or in
// which order. Draws that put a link below the floor or the person into the robot are drawn again.
// With `close_poses`, the close approaches take the robot's configuration from them (one uniformly at
// random, e.g. the task poses of the cell's scenarios) instead of uniform joints.
std::vector<Sample> generate_samples(const control::RobotModel& robot, const PersonRegion& region, int count,
                                     std::uint64_t seed, SampleSet set,
                                     std::span<const control::JointVector> close_poses = {});

// The shortest distance between the person's surface and the surface of a link that can carry spots (all
// but the base): beyond the sensor's range no spot anywhere on the robot can see the person.
double person_link_distance(const control::RobotModel& robot, const Sample& sample);

}  // namespace cellguard::placement
