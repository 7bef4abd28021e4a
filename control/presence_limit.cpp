#include "control/presence_limit.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "control/contact_limits.hpp"
#include "control/point_filters.hpp"

namespace cellguard::control {
namespace {

// A capsule end moving slower than this is not scaled against (it cannot decide the factor).
constexpr double kStandingSpeed = 1e-9;  // m/s

}  // namespace

double presence_speed_limit(const PresenceLimitParams& params, double z_m, double half_height_m) noexcept {
  const std::uint32_t present =
      regions_at_height(z_m - params.floor_z_m, half_height_m, params.shortest_m, params.tallest_m);
  double limit = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < kBodyRegions; ++i) {
    if (!((present >> i) & 1u)) continue;
    const auto region = static_cast<BodyRegion>(i);
    const double speed = body_region_limits(region).transient_admissible
                             ? transient_speed_limit(region, params.robot_mass_kg)
                             : quasi_static_speed_limit(region, params.robot_mass_kg);
    limit = std::min(limit, speed);
  }
  return limit;
}

bool person_within_reach(const RobotModel& robot, const KinematicsData& data,
                         const DetectionResult& detection, double reach_m) noexcept {
  for (int p = 0; p < detection.count; ++p) {
    if (on_robot(robot, data, detection.point[static_cast<std::size_t>(p)].position, reach_m)) return true;
  }
  return false;
}

PresenceScale presence_scale(const PresenceLimitParams& params, const RobotModel& robot,
                             const KinematicsData& data, const JointVector& kept,
                             const JointVector& scaled) noexcept {
  PresenceScale result;
  for (const Capsule& capsule : robot.capsules) {
    if (capsule.frame == kBaseFrame) continue;  // the base does not move
    const Transform& frame = data.frame[static_cast<std::size_t>(capsule.frame)];
    for (const Vector3& local : {capsule.a, capsule.b}) {
      const Vector3 point = frame * local;
      const double limit = presence_speed_limit(params, point.z(), capsule.radius);
      result.lowest_limit_mps = std::min(result.lowest_limit_mps, limit);
      // The point's velocity is linear in the joint rate: v = a + s b. |a + s b| <= limit holds on
      // [s_min, s_max] with s_max the larger root of |b|^2 s^2 + 2 (a.b) s + |a|^2 - limit^2 = 0.
      const Jacobian jacobian = point_jacobian(data, capsule.frame, point);
      const Vector3 a = jacobian.topRows<3>() * kept;
      const Vector3 b = jacobian.topRows<3>() * scaled;
      const double bb = b.squaredNorm();
      const double excess = a.squaredNorm() - limit * limit;
      if (excess > 0.0) {
        result.scale = 0.0;  // the kept share alone is above the limit here
        continue;
      }
      if (!(bb > kStandingSpeed * kStandingSpeed)) continue;
      const double ab = a.dot(b);
      const double s_max = (-ab + std::sqrt(std::max(0.0, ab * ab - bb * excess))) / bb;
      result.scale = std::clamp(std::min(result.scale, s_max), 0.0, 1.0);
    }
  }
  return result;
}

}  // namespace cellguard::control
