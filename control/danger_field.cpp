#include "control/danger_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "control/gauss_legendre.hpp"

// Evaluation of one segment's field.
//
// Along the segment's line we use the coordinate x measured from the foot of the perpendicular dropped from
// the point, so that the vector from a robot point to the obstacle point is p(x) = h_vec - x * s_hat with
// |p|^2 = x^2 + h^2 (h = distance of the point from the line). The velocity is linear in x:
// v(x) = v_c + x * g. Then
//   static       = 1/L int dx / r                                    (closed form)
//   directional  = 1/L int (v.p) / r^3 dx, v.p = c0 + c1 x + c2 x^2  (closed form)
//   speed        = 1/L int |v| / r^2 dx                              (Gauss-Legendre, see below)
// The x range is split at the foot (x = 0) into at most two pieces on which x has one sign, and each piece is
// mirrored onto 0 <= a < b. On such a piece every closed form below is written without subtracting nearly
// equal numbers, so it stays accurate for points on or near the line, beyond the segment's ends, and for
// very short segments.
//
// For the speed part the substitution y = asinh(x/h) + const (dy = dx / r) removes the 1/r peak:
// int |v| / r^2 dx = int |v(x(y))| / r(y) dy, whose integrand is smooth except near the minimum of |v| (a
// kink when v passes through zero). x(y) is evaluated as (c - h^2/c)/2 with c = c_start e^y, which is exact
// for h = 0 as well (see QuadratureMap); a segment that straddles the foot is one interval. The y range is
// split at the kink, graded around it, and cut into panels of bounded width, each integrated with a fixed
// Gauss-Legendre rule. Against adaptive quadrature the relative error stays near 1e-8 (the tests demand
// 1e-6 on the CDF and 1e-5 on the gradient).
namespace cellguard::control {
namespace {

constexpr double kPointElementLength = 1e-9;  // shorter segments are evaluated as point elements
constexpr int kQuadratureNodes = 8;           // Gauss-Legendre points per panel
constexpr double kMaxPanelWidth = 1.5;        // in y; bounds the quadrature error (see above)
constexpr int kMaxPanelsPerPiece = 12;
// |v| rounded over more than this fraction of the x range (e = v_min / |g|) is smooth: no breakpoints.
constexpr double kSmoothKink = 0.5;
// Grading around the minimum of |v|: breakpoints at x_k +- 2 e ratio^m. Below the floor (e relative to the
// piece's width) the kink is sharp enough that a breakpoint at x_k alone is exact to rounding.
constexpr double kKinkGradingRatio = 6.0;
constexpr int kKinkGradingLevels = 10;
constexpr double kKinkGradingFloor = 1e-7;
constexpr int kMaxBreaks = 3 + 2 * kKinkGradingLevels;

// Integrals over one same-sign piece [a, b] (0 <= a < b) of the functions of x below, r = sqrt(x^2 + h^2).
struct PieceIntegrals {
  double s0 = 0;  // int 1/r
  double i0 = 0;  // int 1/r^3
  double i1 = 0;  // int x/r^3
  double i2 = 0;  // int x^2/r^3
  double j0 = 0;  // int 1/r^5
  double j1 = 0;  // int x/r^5
  double j2 = 0;  // int x^2/r^5
  double j3 = 0;  // int x^3/r^5
};

PieceIntegrals piece_integrals(double a, double b, double width, double h) {
  const double h2 = h * h;
  const double ra = std::sqrt(a * a + h2);
  const double rb = std::sqrt(b * b + h2);
  const double sum = a + b;
  PieceIntegrals out;
  // asinh(b/h) - asinh(a/h) = log((b + rb) / (a + ra)), written as log1p of a positive increment.
  out.s0 = std::log1p(width * (1.0 + sum / (ra + rb)) / (a + ra));
  const double dr = width * sum / (ra + rb);  // rb - ra
  out.i1 = dr / (ra * rb);
  // (b/rb - a/ra) / h^2 without the division by h^2.
  const double delta_s = width * sum / ((b * ra + a * rb) * ra * rb);
  out.i0 = delta_s;
  const double sa = a / ra;
  const double sb = b / rb;
  out.i2 = out.s0 - h2 * delta_s;
  out.j0 = delta_s / 3.0 *
           (1.0 / (rb * rb) + 1.0 / (ra * ra) + (a * a + b * b + h2) / ((ra * rb + a * b) * ra * rb));
  const double ra3 = ra * ra * ra;
  const double rb3 = rb * rb * rb;
  out.j1 = dr * (rb * rb + rb * ra + ra * ra) / (3.0 * ra3 * rb3);
  out.j2 = delta_s * (sb * sb + sb * sa + sa * sa) / 3.0;
  out.j3 = out.i1 - h2 * out.j1;
  return out;
}

struct SpeedIntegral {
  double value = 0;                    // int |v| / r^2 dx
  Vector3 gradient = Vector3::Zero();  // int -2 |v| p / r^4 dx
};

// The speed along the segment's line: |v(x)| = sqrt(|g|^2 (x - x_k)^2 + v_min^2), written around its minimum
// so that it is accurate where v passes near zero.
struct SpeedProfile {
  double g2 = 0;      // |g|^2
  double x_kink = 0;  // signed x of the minimum (meaningful when g2 > 0)
  double v_min2 = 0;  // minimum speed squared
  double e = 0;       // distance in x over which the minimum is rounded: v_min / |g|
};

SpeedProfile speed_profile(const Vector3& v_c, const Vector3& g) {
  SpeedProfile s;
  s.g2 = g.squaredNorm();
  if (s.g2 > 0.0) {
    s.x_kink = -v_c.dot(g) / s.g2;
    s.v_min2 = (v_c + s.x_kink * g).squaredNorm();
    s.e = std::sqrt(s.v_min2 / s.g2);
  } else {
    s.v_min2 = v_c.squaredNorm();
  }
  return s;
}

// Integrates |v| / r over one y interval with panels of the N-point rule, all nodes of a panel at once
// (fixed-size arrays vectorise). Adds to the value and to the two sums that make up the gradient,
// -2 w |v| (h_vec - x s_hat) / r^3.
template <int N>
void integrate_interval(double y0, double y1, int panels, double c_start, double h2, double sign,
                        const SpeedProfile& speed, double& value, double& sum_k, double& sum_kx) {
  using Nodes = Eigen::Array<double, N, 1>;
  const GaussLegendreRule<N>& rule = gauss_legendre_rule<N>();
  const Nodes node = Eigen::Map<const Nodes>(rule.node.data());
  const double panel_width = (y1 - y0) / panels;
  const double half = 0.5 * panel_width;
  const Nodes weight = half * Eigen::Map<const Nodes>(rule.weight.data());
  for (int p = 0; p < panels; ++p) {
    const Nodes c = c_start * (y0 + (p + 0.5) * panel_width + half * node).exp();
    const Nodes hc = h2 * c.inverse();
    const Nodes x = (0.5 * sign) * (c - hc);
    const Nodes inv_r = 2.0 * (c + hc).inverse();
    const Nodes v = (speed.g2 * (x - speed.x_kink).square() + speed.v_min2).sqrt();
    const Nodes wv_r = weight * v * inv_r;
    value += wv_r.sum();
    const Nodes k2 = 2.0 * wv_r * inv_r.square();
    sum_k += k2.sum();
    sum_kx += (k2 * x).sum();
  }
}

// The map from the quadrature variable y to the signed x along the line: x = sign (c - h^2/c) / 2 with
// c = c_start e^y, so that dx / r = dy. A same-sign piece [a, b] starts at y = 0 with c_start = a + r_a
// (exact for h = 0 too); a segment that straddles the foot (h > 0 there) is one interval with c_start = h,
// where x = h sinh(y).
struct QuadratureMap {
  double c_start = 1.0;
  double sign = 1.0;
  double h = 0.0;
  double a = 0.0;   // start of the same-sign piece (piece coordinates)
  double ra = 0.0;  // sqrt(a^2 + h^2)
  bool straddles_foot = false;

  double y_of(double x_signed) const {
    if (straddles_foot) return std::asinh(x_signed / h);
    const double x = sign * x_signed;
    const double r = std::sqrt(x * x + h * h);
    return std::log1p((x - a) * (1.0 + (x + a) / (r + ra)) / (a + ra));
  }
};

// Speed part over [y_lo, y_hi], which maps to the signed x range [x_lo, x_hi].
void add_speed_integral(const QuadratureMap& map, double x_lo, double x_hi, double y_lo, double y_hi,
                        const SpeedProfile& speed, SpeedIntegral& acc, double& sum_k, double& sum_kx) {
  // Breakpoints in x: the point of minimum speed (a kink of |v| when v passes through zero) and, around it, a
  // geometric grading on the scale e, which resolves the branch points of |v| at x_k +- i e.
  std::array<double, kMaxBreaks> x_breaks{};
  int n_breaks = 0;
  // Where |v| is rounded over more than kSmoothKink of the range, it is smooth enough without breakpoints.
  if (speed.g2 > 0.0 && speed.e < kSmoothKink * (x_hi - x_lo)) {
    auto add = [&](double x) {
      if (x > x_lo && x < x_hi && n_breaks < kMaxBreaks) x_breaks[n_breaks++] = x;
    };
    add(speed.x_kink);
    const double width = x_hi - x_lo;
    if (speed.e > kKinkGradingFloor * width) {
      double step = 2.0 * speed.e;
      for (int m = 0; m < kKinkGradingLevels && step < 2.0 * width; ++m, step *= kKinkGradingRatio) {
        add(speed.x_kink - step);
        add(speed.x_kink + step);
      }
    }
  }
  // y increases with sign * x.
  std::array<double, kMaxBreaks + 2> breaks{};
  for (int k = 0; k < n_breaks; ++k) breaks[k + 1] = map.y_of(x_breaks[k]);
  breaks[0] = y_lo;
  breaks[n_breaks + 1] = y_hi;
  std::sort(breaks.begin() + 1, breaks.begin() + n_breaks + 1);

  const double h2 = map.h * map.h;
  for (int k = 0; k < n_breaks + 1; ++k) {
    const double y0 = breaks[k];
    const double y1 = breaks[k + 1];
    if (!(y1 > y0)) continue;
    const int panels =
        std::clamp(static_cast<int>(std::ceil((y1 - y0) / kMaxPanelWidth)), 1, kMaxPanelsPerPiece);
    integrate_interval<kQuadratureNodes>(y0, y1, panels, map.c_start, h2, map.sign, speed, acc.value, sum_k,
                                         sum_kx);
  }
}

Vector3 any_perpendicular(const Vector3& u) {
  Eigen::Index i = 0;
  u.cwiseAbs().minCoeff(&i);
  return u.cross(Vector3::Unit(i)).normalized();
}

SegmentField point_element_field(const Vector3& position, const Vector3& velocity, const Vector3& point,
                                 double radius) {
  Vector3 w = point - position;
  double d = w.norm();
  if (d < radius) {
    w = (d > 0.0 ? Vector3(w / d) : Vector3::UnitX()) * radius;
    d = radius;
  }
  const double d2 = d * d;
  const double d3 = d2 * d;
  const double speed = velocity.norm();
  const double vw = velocity.dot(w);
  SegmentField out;
  out.static_part = 1.0 / d;
  out.static_gradient = -w / d3;
  out.kinetic_part = speed / d2 + vw / d3;
  out.kinetic_gradient = -2.0 * speed * w / (d2 * d2) + velocity / d3 - 3.0 * vw * w / (d3 * d2);
  return out;
}

}  // namespace

SegmentField segment_field(const FieldSegment& segment, const Vector3& point_in) {
  const Vector3 s = segment.p1 - segment.p0;
  const double length = s.norm();
  if (length < kPointElementLength) {
    return point_element_field(0.5 * (segment.p0 + segment.p1), 0.5 * (segment.v0 + segment.v1), point_in,
                               segment.radius);
  }
  const Vector3 s_hat = s / length;

  Vector3 w = point_in - segment.p0;
  double t0 = w.dot(s_hat);
  Vector3 h_vec = w - t0 * s_hat;
  double h = h_vec.norm();
  {
    // Clamp points inside the segment's capsule onto its surface (the distance to the segment is h beside
    // it, the distance to the nearer end beyond it).
    const double t = std::clamp(t0, 0.0, length);
    const double along = t0 - t;
    const double dist2 = along * along + h * h;
    if (dist2 < segment.radius * segment.radius) {
      const Vector3 nearest = segment.p0 + t * s_hat;
      const Vector3 off = point_in - nearest;
      const double dist = std::sqrt(dist2);
      const Vector3 dir = dist > 0.0 ? Vector3(off / dist) : any_perpendicular(s_hat);
      w = nearest + segment.radius * dir - segment.p0;
      t0 = w.dot(s_hat);
      h_vec = w - t0 * s_hat;
      h = h_vec.norm();
    }
  }
  const double x0 = -t0;
  const double x1 = length - t0;

  const Vector3 g = (segment.v1 - segment.v0) / length;
  const Vector3 v_c = segment.v0 + t0 * g;

  // Pieces of one sign of x, mirrored to [a, b] with 0 <= a < b.
  struct Piece {
    double a, b, width, sign;
  };
  std::array<Piece, 2> pieces{};
  int n_pieces = 0;
  if (x0 >= 0.0) {
    pieces[n_pieces++] = {x0, x1, length, 1.0};
  } else if (x1 <= 0.0) {
    pieces[n_pieces++] = {-x1, -x0, length, -1.0};
  } else {
    pieces[n_pieces++] = {0.0, -x0, -x0, -1.0};
    pieces[n_pieces++] = {0.0, x1, x1, 1.0};
  }

  PieceIntegrals total;
  SpeedIntegral speed;
  const SpeedProfile profile = speed_profile(v_c, g);
  double sum_k = 0.0;
  double sum_kx = 0.0;
  double s0_by_piece[2] = {0.0, 0.0};
  for (int k = 0; k < n_pieces; ++k) {
    const Piece& pc = pieces[k];
    const PieceIntegrals pi = piece_integrals(pc.a, pc.b, pc.width, h);
    s0_by_piece[k] = pi.s0;
    // Odd powers of x change sign under the mirror.
    total.s0 += pi.s0;
    total.i0 += pi.i0;
    total.i1 += pc.sign * pi.i1;
    total.i2 += pi.i2;
    total.j0 += pi.j0;
    total.j1 += pc.sign * pi.j1;
    total.j2 += pi.j2;
    total.j3 += pc.sign * pi.j3;
  }
  QuadratureMap map;
  map.h = h;
  // A segment at rest (the base) has no speed part.
  const bool at_rest = profile.g2 == 0.0 && profile.v_min2 == 0.0;
  if (!at_rest && n_pieces == 2) {
    map.straddles_foot = true;
    map.c_start = h;
    add_speed_integral(map, x0, x1, -s0_by_piece[0], s0_by_piece[1], profile, speed, sum_k, sum_kx);
  } else if (!at_rest) {
    map.sign = pieces[0].sign;
    map.a = pieces[0].a;
    map.ra = std::sqrt(map.a * map.a + h * h);
    map.c_start = map.a + map.ra;
    add_speed_integral(map, x0, x1, 0.0, s0_by_piece[0], profile, speed, sum_k, sum_kx);
  }
  speed.gradient = -(h_vec * sum_k - s_hat * sum_kx);

  // v(x).p(x) = c0 + c1 x + c2 x^2
  const double c0 = v_c.dot(h_vec);
  const double c1 = g.dot(h_vec) - v_c.dot(s_hat);
  const double c2 = -g.dot(s_hat);

  const double inv_length = 1.0 / length;
  SegmentField out;
  out.static_part = total.s0 * inv_length;
  out.static_gradient = -(h_vec * total.i0 - s_hat * total.i1) * inv_length;
  const double directional = c0 * total.i0 + c1 * total.i1 + c2 * total.i2;
  out.kinetic_part = (speed.value + directional) * inv_length;
  const Vector3 directional_gradient =
      (v_c * total.i0 + g * total.i1) - 3.0 * (h_vec * (c0 * total.j0 + c1 * total.j1 + c2 * total.j2) -
                                               s_hat * (c0 * total.j1 + c1 * total.j2 + c2 * total.j3));
  out.kinetic_gradient = (speed.gradient + directional_gradient) * inv_length;
  return out;
}

FieldSample danger_field(std::span<const FieldSegment> segments, const Vector3& point,
                         const DangerFieldGains& gains) {
  FieldSample out;
  Vector3 static_gradient = Vector3::Zero();
  Vector3 kinetic_gradient = Vector3::Zero();
  for (const FieldSegment& segment : segments) {
    const SegmentField f = segment_field(segment, point);
    out.static_part += f.static_part;
    out.kinetic_part += f.kinetic_part;
    static_gradient += f.static_gradient;
    kinetic_gradient += f.kinetic_gradient;
  }
  out.cdf = gains.static_gain * out.static_part + gains.kinetic_gain * out.kinetic_part;
  out.gradient = gains.static_gain * static_gradient + gains.kinetic_gain * kinetic_gradient;
  const double gradient_norm = out.gradient.norm();
  if (gradient_norm > 0.0) out.vector = out.gradient * (out.cdf / gradient_norm);
  return out;
}

}  // namespace cellguard::control
