#include "control/beam_model.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::control {
namespace {

struct Hit {
  double range = kNoHit;
  BeamTarget target = BeamTarget::kNothing;
};

// What the rays of one beam share: their origin's relation to every capsule and every obstacle plane.
// Obstacles with more planes than fit are cast plane by plane from the origin instead.
constexpr std::size_t kMaxBeamPlanes = 256;

struct BeamOrigin {
  Vector3 origin;
  std::array<CapsuleOrigin, kMaxEnvelopeCapsules> capsule;
  std::array<double, kMaxBeamPlanes> plane_distance;
};

void prepare_origin(const RobotEnvelope& envelope, std::span<const ConvexPolytope> obstacles,
                    std::uint32_t skipped, const Vector3& origin, BeamOrigin& out) noexcept {
  out.origin = origin;
  for (int c = 0; c < envelope.count; ++c) {
    if ((skipped & (1u << c)) != 0) continue;
    out.capsule[c] =
        capsule_origin(origin, envelope.a[c], envelope.b[c], envelope.axis[c], envelope.radius[c]);
  }
  std::size_t k = 0;
  for (const ConvexPolytope& obstacle : obstacles) {
    if (k + obstacle.planes.size() > kMaxBeamPlanes) break;
    for (const Eigen::Vector4d& plane : obstacle.planes)
      out.plane_distance[k++] = plane.head<3>().dot(origin) + plane[3];
  }
}

Hit cast_ray(const RobotEnvelope& envelope, std::span<const ConvexPolytope> obstacles, std::uint32_t skipped,
             const BeamOrigin& from, const Vector3& direction, double max_range) noexcept {
  Hit best;
  best.range = max_range;
  for (int c = 0; c < envelope.count; ++c) {
    if ((skipped & (1u << c)) != 0) continue;
    const double t = ray_capsule(from.capsule[c], envelope.axis[c], envelope.radius[c], direction);
    // The link capsules are a conservative envelope: a spot near a joint can lie inside a neighbouring
    // link's capsule without touching the link, and a ray starting inside one does not see it.
    if (t > 0.0 && t < best.range) best = {t, BeamTarget::kRobot};
  }
  std::size_t k = 0;
  for (const ConvexPolytope& obstacle : obstacles) {
    const std::size_t planes = obstacle.planes.size();
    double t = 0.0;
    if (k + planes <= kMaxBeamPlanes) {
      t = ray_halfspaces(direction, obstacle.planes,
                         std::span<const double>(&from.plane_distance[k], planes));
      k += planes;
    } else {
      k = kMaxBeamPlanes;
      t = ray_halfspaces(Ray{from.origin, direction}, obstacle.planes);
    }
    if (t < best.range) best = {t, BeamTarget::kObstacle};
  }
  if (best.target == BeamTarget::kNothing) best.range = kNoHit;
  return best;
}

}  // namespace

// Capsules past the mask's 32 bits are never host capsules (see kMaxEnvelopeCapsules).
std::uint32_t host_capsules(const RobotModel& robot, const Spot& spot) noexcept {
  const Vector3 position = spot.frame_to_spot.translation();
  std::uint32_t mask = 0;
  for (std::size_t c = 0; c < robot.capsules.size() && c < kMaxEnvelopeCapsules; ++c) {
    const Capsule& capsule = robot.capsules[c];
    if (capsule.frame == spot.frame &&
        distance_to_segment(position, capsule.a, capsule.b) <= capsule.radius + kHostCapsuleTolerance) {
      mask |= 1u << c;
    }
  }
  return mask;
}

BeamTarget ExpectedBeam::target_near(double distance) const noexcept {
  BeamTarget best = BeamTarget::kNothing;
  double best_gap = kNoHit;
  for (int r = 0; r < kBeamRays; ++r) {
    if (target[r] == BeamTarget::kNothing) continue;
    const double gap = std::abs(range[r] - distance);
    if (gap < best_gap) {
      best_gap = gap;
      best = target[r];
    }
  }
  return best;
}

namespace {

// Clearance below which a capsule counts as touching the beam (far above the rounding of the test).
constexpr double kBeamClearance = 1e-6;  // m

// The envelope's capsules that no ray of the beam can meet within the cast range. Up to that range every
// ray of the cone lies within the capsule of radius range * sin(half angle) around the beam's axis; a
// capsule whose bounding sphere keeps clear of it would give each ray nothing in range, so its casts are
// skipped (bit c: envelope capsule c). Wide cones (half angle beyond 90 degrees) skip nothing.
std::uint32_t out_of_beam(const RobotEnvelope& envelope, const Vector3& origin, const Vector3& axis,
                          const BeamParams& params) noexcept {
  const double reach = params.cast_range_m;
  if (!(std::cos(params.half_angle_rad) >= 0.0) || !std::isfinite(reach) || !(reach >= 0.0)) return 0;
  const double beam_radius = reach * std::abs(std::sin(params.half_angle_rad));
  std::uint32_t mask = 0;
  for (int c = 0; c < envelope.count; ++c) {
    const Vector3 to_centre = 0.5 * (envelope.a[c] + envelope.b[c]) - origin;
    const double bound = 0.5 * envelope.axis[c].length + envelope.radius[c];
    const double along = std::clamp(to_centre.dot(axis), 0.0, reach);
    const double gap = (to_centre - along * axis).norm() - beam_radius - bound;
    if (gap > kBeamClearance) mask |= 1u << c;
  }
  return mask;
}

}  // namespace

void place_envelope(const RobotModel& robot, const KinematicsData& data, RobotEnvelope& out) noexcept {
  out.count = static_cast<int>(std::min<std::size_t>(robot.capsules.size(), kMaxEnvelopeCapsules));
  for (int c = 0; c < out.count; ++c) {
    const Capsule& capsule = robot.capsules[static_cast<std::size_t>(c)];
    const Transform& frame = data.frame[capsule.frame];
    out.a[c] = frame * capsule.a;
    out.b[c] = frame * capsule.b;
    out.radius[c] = capsule.radius;
    out.axis[c] = capsule_axis(out.a[c], out.b[c]);
  }
}

ExpectedBeam expect_beam(const RobotModel& robot, std::span<const ConvexPolytope> obstacles,
                         const KinematicsData& data, const Spot& spot, const BeamParams& params) noexcept {
  RobotEnvelope envelope;
  place_envelope(robot, data, envelope);
  return expect_beam(robot, envelope, obstacles, data, spot, params);
}

ExpectedBeam expect_beam(const RobotModel& robot, const RobotEnvelope& envelope,
                         std::span<const ConvexPolytope> obstacles, const KinematicsData& data,
                         const Spot& spot, const BeamParams& params) noexcept {
  const Matrix3 axes = data.frame[spot.frame].linear() * spot.frame_to_spot.linear();
  const double s = std::sin(params.half_angle_rad);
  const double c = std::cos(params.half_angle_rad);
  const std::array<Vector3, kBeamRays> local{Vector3(0.0, 0.0, 1.0), Vector3(s, 0.0, c), Vector3(-s, 0.0, c),
                                             Vector3(0.0, s, c), Vector3(0.0, -s, c)};
  const Vector3 origin = spot_origin(data, spot);
  const std::uint32_t skipped =
      host_capsules(robot, spot) | out_of_beam(envelope, origin, axes * local[0], params);
  BeamOrigin from;
  prepare_origin(envelope, obstacles, skipped, origin, from);

  ExpectedBeam beam;
  beam.farthest_m = 0.0;
  for (int r = 0; r < kBeamRays; ++r) {
    const Hit hit = cast_ray(envelope, obstacles, skipped, from, axes * local[r], params.cast_range_m);
    beam.range[r] = hit.range;
    beam.target[r] = hit.target;
    if (hit.range < beam.nearest_m) {
      beam.nearest_m = hit.range;
      beam.nearest_target = hit.target;
    }
    beam.farthest_m = std::max(beam.farthest_m, hit.range);
  }
  return beam;
}

}  // namespace cellguard::control
