#include "drivers/simcell/ray_cast.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::simcell {
namespace {

// Below this a direction component counts as parallel to a face.
constexpr double kParallel = 1e-12;

}  // namespace

double ray_box(const Ray& ray, const BoxShape& box) noexcept {
  // Slabs in the box frame.
  const Vector3 o = box.pose.linear().transpose() * (ray.origin - box.pose.translation());
  const Vector3 d = box.pose.linear().transpose() * ray.direction;
  double t_enter = 0.0;  // rays start at their origin: an origin inside gives 0
  double t_exit = kNoHit;
  for (int i = 0; i < 3; ++i) {
    const double h = box.half_extents[i];
    if (std::abs(d[i]) < kParallel) {
      if (std::abs(o[i]) > h) {
        return kNoHit;
      }
      continue;
    }
    double t0 = (-h - o[i]) / d[i];
    double t1 = (h - o[i]) / d[i];
    if (t0 > t1) {
      std::swap(t0, t1);
    }
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
    if (t_enter > t_exit) {
      return kNoHit;
    }
  }
  return t_enter;
}

}  // namespace cellguard::simcell
