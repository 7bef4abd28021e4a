#pragma once

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <vector>

#include "control/danger_field.hpp"

// Reference danger field of one segment by adaptive Gauss-Kronrod quadrature of eq. (5) over l in [0, 1],
// split where the integrand peaks (the foot of the perpendicular) and where |v| has its minimum.
namespace cellguard::control::testing {

struct ReferenceField {
  double static_part = 0;
  double kinetic_part = 0;
  Vector3 gradient_static = Vector3::Zero();
  Vector3 gradient_kinetic = Vector3::Zero();
};

inline ReferenceField reference_segment_field(const FieldSegment& s, const Vector3& point) {
  namespace q = boost::math::quadrature;
  const Vector3 d = s.p1 - s.p0;
  const Vector3 dv = s.v1 - s.v0;
  std::vector<double> breaks{0.0, 1.0};
  const double l2 = d.squaredNorm();
  if (l2 > 0) {
    const double foot = (point - s.p0).dot(d) / l2;
    if (foot > 0 && foot < 1) breaks.push_back(foot);
  }
  if (dv.squaredNorm() > 0) {
    const double kink = -s.v0.dot(dv) / dv.squaredNorm();
    if (kink > 0 && kink < 1) breaks.push_back(kink);
  }
  std::sort(breaks.begin(), breaks.end());

  auto integrate = [&](auto f) {
    double total = 0;
    for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
      total += q::gauss_kronrod<double, 31>::integrate(f, breaks[i], breaks[i + 1], 15, 1e-13);
    }
    return total;
  };
  auto p_of = [&](double l) -> Vector3 { return point - (s.p0 + l * d); };
  auto v_of = [&](double l) -> Vector3 { return s.v0 + l * dv; };

  ReferenceField out;
  out.static_part = integrate([&](double l) { return 1.0 / p_of(l).norm(); });
  out.kinetic_part = integrate([&](double l) {
    const Vector3 p = p_of(l);
    const Vector3 v = v_of(l);
    const double r = p.norm();
    return (v.norm() + v.dot(p) / r) / (r * r);
  });
  for (int k = 0; k < 3; ++k) {
    out.gradient_static[k] = integrate([&](double l) {
      const Vector3 p = p_of(l);
      const double r = p.norm();
      return -p[k] / (r * r * r);
    });
    out.gradient_kinetic[k] = integrate([&](double l) {
      const Vector3 p = p_of(l);
      const Vector3 v = v_of(l);
      const double r = p.norm();
      const double r2 = r * r;
      return -2.0 * v.norm() * p[k] / (r2 * r2) + v[k] / (r2 * r) - 3.0 * v.dot(p) * p[k] / (r2 * r2 * r);
    });
  }
  return out;
}

}  // namespace cellguard::control::testing
