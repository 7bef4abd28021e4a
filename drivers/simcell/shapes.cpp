#include "drivers/simcell/shapes.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cellguard::simcell {
namespace {

constexpr double kCoplanarTolerance = 1e-9;  // m: vertices this close to a facet plane lie on it

void add_plane(HullShape& hull, const Vector3& normal, double offset) {
  for (std::size_t i = 0; i < hull.plane_count; ++i) {
    const Eigen::Vector4d& p = hull.planes[i];
    if (p.head<3>().dot(normal) > 1.0 - 1e-12 && std::abs(p[3] - offset) < kCoplanarTolerance) {
      return;  // same facet seen from another vertex triple
    }
  }
  if (hull.plane_count == kMaxHullPlanes) {
    throw std::invalid_argument("convex hull needs more than " + std::to_string(kMaxHullPlanes) + " planes");
  }
  hull.planes[hull.plane_count++] = Eigen::Vector4d(normal.x(), normal.y(), normal.z(), offset);
}

}  // namespace

HullShape hull_from_vertices(std::span<const Vector3> vertices) {
  if (vertices.size() < 4) {
    throw std::invalid_argument("a convex hull needs at least 4 vertices");
  }
  HullShape hull;
  const std::size_t n = vertices.size();
  // A facet plane is one through three vertices with every other vertex on one side of it.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (std::size_t k = j + 1; k < n; ++k) {
        Vector3 normal = (vertices[j] - vertices[i]).cross(vertices[k] - vertices[i]);
        const double norm = normal.norm();
        if (norm < 1e-12) {
          continue;  // collinear
        }
        normal /= norm;
        const double offset = -normal.dot(vertices[i]);
        bool all_below = true;
        bool all_above = true;
        for (const Vector3& v : vertices) {
          const double s = normal.dot(v) + offset;
          all_below = all_below && s <= kCoplanarTolerance;
          all_above = all_above && s >= -kCoplanarTolerance;
        }
        if (all_below && all_above) {
          throw std::invalid_argument("convex hull vertices are coplanar: no volume");
        }
        if (all_below) {
          add_plane(hull, normal, offset);
        } else if (all_above) {
          add_plane(hull, -normal, -offset);
        }
      }
    }
  }
  if (hull.plane_count < 4) {
    throw std::invalid_argument("convex hull vertices do not span a volume");
  }
  return hull;
}

HullShape hull_from_polytope(const control::ConvexPolytope& polytope) {
  if (polytope.planes.size() > kMaxHullPlanes) {
    throw std::invalid_argument("obstacle '" + polytope.name + "' has more than " +
                                std::to_string(kMaxHullPlanes) + " planes");
  }
  HullShape hull;
  for (const Eigen::Vector4d& plane : polytope.planes) {
    hull.planes[hull.plane_count++] = plane;
  }
  return hull;
}

HullShape hull_from_box(const BoxShape& box) {
  HullShape hull;
  for (int axis = 0; axis < 3; ++axis) {
    const Vector3 n = box.pose.linear().col(axis);
    const double reach = n.dot(box.pose.translation());
    hull.planes[hull.plane_count++] = Eigen::Vector4d(n.x(), n.y(), n.z(), -(reach + box.half_extents[axis]));
    hull.planes[hull.plane_count++] = Eigen::Vector4d(-n.x(), -n.y(), -n.z(), reach - box.half_extents[axis]);
  }
  return hull;
}

}  // namespace cellguard::simcell
