#include "tools/placement/candidate_nodes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "control/beam_model.hpp"
#include "control/kinematics.hpp"
#include "control/ray_cast.hpp"

namespace cellguard::placement {

using control::Transform;
using control::Vector3;

namespace {

constexpr double kPi = std::numbers::pi;

// Unit vector perpendicular to `axis`, built from the frame axis least aligned with it (a fixed choice,
// so the grid does not depend on rounding).
Vector3 perpendicular(const Vector3& axis) {
  const Vector3 abs = axis.cwiseAbs();
  const Vector3 helper = abs.x() <= abs.y() && abs.x() <= abs.z() ? Vector3::UnitX()
                         : abs.y() <= abs.z()                     ? Vector3::UnitY()
                                                                  : Vector3::UnitZ();
  return axis.cross(helper).normalized();
}

struct SurfacePoint {
  Vector3 centre;  // on the capsule's axis
  Vector3 normal;  // unit, outwards
};

// With `stagger`, every other ring is turned by half a step (a hexagonal grid): two neighbouring rings then
// look in twice as many directions around the axis as one, for the same number of nodes.
double ring_offset(int ring, bool stagger) { return stagger && ring % 2 == 1 ? 0.5 : 0.0; }

int count_for(double length, double spacing, int at_least) {
  return std::max(at_least, static_cast<int>(std::lround(length / spacing)));
}

void side_points(const control::Capsule& capsule, double spacing, bool stagger,
                 std::vector<SurfacePoint>& out) {
  const Vector3 axis_vector = capsule.b - capsule.a;
  const double length = axis_vector.norm();
  const Vector3 u = axis_vector / length;
  const Vector3 e1 = perpendicular(u);
  const Vector3 e2 = u.cross(e1);
  const int rings = count_for(length, spacing, 1);
  const int around = count_for(2.0 * kPi * capsule.radius, spacing, 3);
  for (int k = 0; k < rings; ++k) {
    const Vector3 centre = capsule.a + u * ((k + 0.5) * length / rings);
    for (int j = 0; j < around; ++j) {
      const double phi = 2.0 * kPi * (j + ring_offset(k, stagger)) / around;
      out.push_back({centre, std::cos(phi) * e1 + std::sin(phi) * e2});
    }
  }
}

// The hemisphere around `pole` centred at `centre`: rings from the pole down to (not including) the equator.
void cap_points(const Vector3& centre, const Vector3& pole, double radius, double spacing, bool stagger,
                std::vector<SurfacePoint>& out) {
  const Vector3 e1 = perpendicular(pole);
  const Vector3 e2 = pole.cross(e1);
  const int rings = count_for(0.5 * kPi * radius, spacing, 1);
  for (int k = 0; k < rings; ++k) {
    const double theta = 0.5 * kPi * k / rings;
    const int around = k == 0 ? 1 : count_for(2.0 * kPi * radius * std::sin(theta), spacing, 3);
    for (int j = 0; j < around; ++j) {
      const double phi = 2.0 * kPi * (j + ring_offset(k, stagger)) / around;
      const Vector3 normal =
          std::cos(theta) * pole + std::sin(theta) * (std::cos(phi) * e1 + std::sin(phi) * e2);
      out.push_back({centre, normal});
    }
  }
}

// A whole sphere: the Fibonacci lattice spreads the nodes evenly without a ring structure.
void sphere_points(const Vector3& centre, double radius, double spacing, std::vector<SurfacePoint>& out) {
  const int count = count_for(4.0 * kPi * radius * radius, spacing * spacing, 4);
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = golden_angle * i;
    out.push_back({centre, Vector3(r * std::cos(phi), r * std::sin(phi), z)});
  }
}

const control::Capsule& link_capsule(const control::RobotModel& robot, int frame, const std::string& link) {
  // The link's largest capsule carries its spots.
  const control::Capsule* best = nullptr;
  for (const control::Capsule& capsule : robot.capsules) {
    if (capsule.frame == frame && (best == nullptr || capsule.radius > best->radius)) best = &capsule;
  }
  if (best == nullptr)
    throw std::invalid_argument("placement region: link '" + link + "' has no collision capsule");
  return *best;
}

bool blocked_in_zero_pose(const control::RobotModel& robot, const control::RobotEnvelope& envelope,
                          const control::KinematicsData& data, const control::Spot& spot, double range_m) {
  const std::uint32_t host = control::host_capsules(robot, spot);
  const control::Ray ray{control::spot_origin(data, spot), control::spot_direction(data, spot)};
  for (int c = 0; c < envelope.count; ++c) {
    if ((host >> c) & 1u) continue;
    if (control::ray_capsule(ray, envelope.a[c], envelope.b[c], envelope.radius[c]) <= range_m) return true;
  }
  return false;
}

}  // namespace

std::vector<CandidateNode> generate_candidate_nodes(const control::RobotModel& robot,
                                                    const PlacementSetup& setup, double range_m) {
  control::KinematicsData zero_pose;
  control::update_kinematics(robot, control::JointVector::Zero(), control::JointVector::Zero(), zero_pose);
  control::RobotEnvelope envelope;
  control::place_envelope(robot, zero_pose, envelope);

  std::vector<CandidateNode> nodes;
  for (std::size_t r = 0; r < setup.regions.size(); ++r) {
    const NodeRegion& region = setup.regions[r];
    const int frame = robot.frame_index(region.link);
    if (frame < 0) throw std::invalid_argument("placement region: unknown link '" + region.link + "'");
    const control::Capsule& capsule = link_capsule(robot, frame, region.link);
    const Vector3 axis_vector = capsule.b - capsule.a;
    const bool sphere = axis_vector.norm() < 1e-9;
    // A sphere has no axis of its own; the frame's z stands in for it.
    const Vector3 u = sphere ? Vector3::UnitZ() : Vector3(axis_vector.normalized());

    std::vector<SurfacePoint> points;
    Vector3 tilt_towards = u;
    switch (region.surface) {
      case RegionSurface::kSide:
        if (sphere) {
          sphere_points(capsule.a, capsule.radius, region.spacing_m, points);
        } else {
          side_points(capsule, region.spacing_m, region.stagger, points);
        }
        break;
      case RegionSurface::kEndA:
        cap_points(capsule.a, -u, capsule.radius, region.spacing_m, region.stagger, points);
        tilt_towards = -u;
        break;
      case RegionSurface::kEndB:
        cap_points(capsule.b, u, capsule.radius, region.spacing_m, region.stagger, points);
        break;
    }

    for (const SurfacePoint& point : points) {
      for (const double tilt : region.tilts_rad) {
        Vector3 direction = std::cos(tilt) * point.normal + std::sin(tilt) * tilt_towards;
        if (direction.norm() < 1e-9) continue;
        direction.normalize();
        CandidateNode node;
        node.region = static_cast<int>(r);
        node.spot.frame = frame;
        node.spot.frame_to_spot = Transform::Identity();
        node.spot.frame_to_spot.translation() =
            point.centre + (capsule.radius + setup.standoff_m) * point.normal;
        node.spot.frame_to_spot.linear() =
            Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), direction).toRotationMatrix();
        if (blocked_in_zero_pose(robot, envelope, zero_pose, node.spot, range_m)) continue;
        node.spot.id = static_cast<int>(nodes.size()) + 1;
        nodes.push_back(node);
      }
    }
  }
  return nodes;
}

std::vector<control::Spot> node_spots(const std::vector<CandidateNode>& nodes) {
  std::vector<control::Spot> spots;
  spots.reserve(nodes.size());
  for (const CandidateNode& node : nodes) spots.push_back(node.spot);
  return spots;
}

}  // namespace cellguard::placement
