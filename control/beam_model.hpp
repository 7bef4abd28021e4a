#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "control/kinematics.hpp"
#include "control/point_filters.hpp"
#include "control/ray_cast.hpp"
#include "control/robot_model.hpp"
#include "control/spot_geometry.hpp"

// The cell model's expectation of what each spot sees (docs/architecture.md section 5): every cycle each
// spot's beam is cast, from the current kinematics, against the robot's own envelopes (all but the spot's
// host) and the known obstacles. A reading about the expected range is the cell; a shorter one is an
// intruder.
namespace cellguard::control {

// A spot sitting on (or within this of) a capsule of its own link does not see that capsule: its beam
// starts on the surface and leaves it, and a convex solid cannot be hit again from there.
inline constexpr double kHostCapsuleTolerance = 0.02;

// The beam is cast as a cone of rays: the axis and four rays tilted by the half angle around the spot's
// x and y axes. The cone covers the width of the Sharp's beam and the tolerance of the spot's mounting, so
// that a beam straddling a table edge expects both the edge and what lies beyond it.
inline constexpr int kBeamRays = 5;

enum class BeamTarget : std::uint8_t { kNothing, kRobot, kObstacle };

struct BeamParams {
  double half_angle_rad = 0.03;  // cone half angle (beam width plus mounting tolerance)
  double cast_range_m = 1.5;     // beyond this nothing is expected (the sensor's own limit)
};

struct ExpectedBeam {
  std::array<double, kBeamRays> range{};       // first hit of each ray (kNoHit: nothing within range)
  std::array<BeamTarget, kBeamRays> target{};  // what that ray meets
  double nearest_m = kNoHit;                   // min over the rays
  BeamTarget nearest_target = BeamTarget::kNothing;
  double farthest_m = kNoHit;  // max over the rays; kNoHit when any ray meets nothing

  // The target of the ray whose expected range is nearest to `distance` (kNothing when no ray hits).
  BeamTarget target_near(double distance) const noexcept;
};

// The robot's capsules in the base frame at one state: placed once per cycle, then cast against by every
// ray of every beam. Capsules past kMaxEnvelopeCapsules are left out (a beam then sees no robot there and
// a reading reads as a person: the safe side); the simulated cell holds no more either.
inline constexpr int kMaxEnvelopeCapsules = 32;

struct RobotEnvelope {
  std::array<Vector3, kMaxEnvelopeCapsules> a{};
  std::array<Vector3, kMaxEnvelopeCapsules> b{};
  std::array<double, kMaxEnvelopeCapsules> radius{};
  std::array<CapsuleAxis, kMaxEnvelopeCapsules> axis{};  // of a -> b, for casting many rays
  int count = 0;
};

void place_envelope(const RobotModel& robot, const KinematicsData& data, RobotEnvelope& out) noexcept;

// The capsules of the spot's own link that it sits on (bit c: robot.capsules[c]); its beam never meets them.
// The simulated cell applies the same rule.
std::uint32_t host_capsules(const RobotModel& robot, const Spot& spot) noexcept;

// Casts spot `spot`'s beam at the state in `data`, `envelope` placed at that state. Allocation-free.
ExpectedBeam expect_beam(const RobotModel& robot, const RobotEnvelope& envelope,
                         std::span<const ConvexPolytope> obstacles, const KinematicsData& data,
                         const Spot& spot, const BeamParams& params) noexcept;

// The same, placing the envelope itself (one beam at a time, e.g. in tests and tools).
ExpectedBeam expect_beam(const RobotModel& robot, std::span<const ConvexPolytope> obstacles,
                         const KinematicsData& data, const Spot& spot, const BeamParams& params) noexcept;

}  // namespace cellguard::control
