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

constexpr double kThird = 1.0 / 3.0;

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

// ra = sqrt(a^2 + h^2) is the caller's (it is h, exactly, for a piece that starts at the foot).
PieceIntegrals piece_integrals(double a, double b, double width, double h, double ra) {
  const double h2 = h * h;
  const double rb = std::sqrt(b * b + h2);
  const double inv_ra = 1.0 / ra;
  const double inv_rb = 1.0 / rb;
  const double inv_ra_rb = inv_ra * inv_rb;
  const double sum = a + b;
  const double sum_over_r_sum = sum / (ra + rb);
  PieceIntegrals out;
  // asinh(b/h) - asinh(a/h) = log((b + rb) / (a + ra)), written as log1p of a positive increment.
  out.s0 = std::log1p(width * (1.0 + sum_over_r_sum) / (a + ra));
  const double dr = width * sum_over_r_sum;  // rb - ra
  out.i1 = dr * inv_ra_rb;
  // (b/rb - a/ra) / h^2 without the division by h^2.
  const double delta_s = width * sum / (b * ra + a * rb) * inv_ra_rb;
  out.i0 = delta_s;
  const double sa = a * inv_ra;
  const double sb = b * inv_rb;
  out.i2 = out.s0 - h2 * delta_s;
  out.j0 = delta_s * kThird *
           (inv_rb * inv_rb + inv_ra * inv_ra + (a * a + b * b + h2) / (ra * rb + a * b) * inv_ra_rb);
  out.j1 = dr * (rb * rb + rb * ra + ra * ra) * kThird * (inv_ra_rb * inv_ra_rb * inv_ra_rb);
  out.j2 = delta_s * (sb * sb + sb * sa + sa * sa) * kThird;
  out.j3 = out.i1 - h2 * out.j1;
  return out;
}

// The speed along the segment's line at one point: |v(x)| = sqrt(|g|^2 (x - x_k)^2 + v_min^2), written
// around its minimum so that it is accurate where v passes near zero.
// Like the other per-point work records below it has no default member values: arrays of them are not
// cleared on every call.
struct SpeedProfile {
  double g2;      // |g|^2
  double x_kink;  // signed x of the minimum (meaningful when g2 > 0)
  double v_min2;  // minimum speed squared
  double e;       // distance in x over which the minimum is rounded: v_min / |g|
};

// The Gauss-Legendre rule split at its centre: it is symmetric, so the nodes below the centre are the
// mirror images of those above and e^(-d) is the reciprocal of e^d.
struct HalfRule {
  static constexpr int kHalf = kQuadratureNodes / 2;
  using Half = Eigen::Array<double, kHalf, 1>;
  Half node;    // the positive nodes
  Half weight;  // their weights (the mirrored nodes have the same)
};
static_assert(kQuadratureNodes % 2 == 0, "the mirrored evaluation needs an even rule");

const HalfRule& half_rule() {
  static const HalfRule rule = [] {
    const GaussLegendreRule<kQuadratureNodes>& full = gauss_legendre_rule<kQuadratureNodes>();
    HalfRule half;
    for (int i = 0; i < HalfRule::kHalf; ++i) {
      // The rule's nodes are sorted from +1 down to -1.
      half.node[i] = full.node[static_cast<std::size_t>(i)];
      half.weight[i] = full.weight[static_cast<std::size_t>(i)];
    }
    return half;
  }();
  return rule;
}

// Per-node sums of the speed part over every panel of one segment, reduced once at the end.
struct QuadratureSums {
  using Nodes = Eigen::Array<double, kQuadratureNodes, 1>;
  Nodes value;  // w |v| / r
  Nodes k;      // w |v| / r^3
  Nodes ku;     // w |v| sign x / r^3 (sign: of the segment's quadrature map)

  void clear() {
    value.setZero();
    k.setZero();
    ku.setZero();
  }
};

// One interval of one segment's speed part: queued while the closed forms of all segments are evaluated,
// integrated after them, so that the long chains of both (sqrt, log1p, exp, divisions) overlap.
struct QueuedInterval {
  double y0;
  double y1;
  double c_start;
  double h2;
  double sign;
  SpeedProfile speed;
  int panels;
  int segment;  // index of the segment's sums
};

// Integrates |v| / r over one y interval with panels of the rule, all nodes of a panel at once (fixed-size
// arrays vectorise). The value and the two sums make up the gradient, -2 w |v| (h_vec - x s_hat) / r^3.
// With c = C e^d at a node d from the panel's centre (C there) and h^2 / c = (h^2 / C) e^-d, the interval
// takes one vector exp: e^d at the nodes is the same in every panel, and C steps by e^(panel width).
void integrate_interval(const HalfRule& rule, const QueuedInterval& interval, QuadratureSums& sums) {
  using Nodes = QuadratureSums::Nodes;
  constexpr int kHalf = HalfRule::kHalf;
  const double y0 = interval.y0;
  const int panels = interval.panels;
  const double h2 = interval.h2;
  const SpeedProfile& speed = interval.speed;
  const double panel_width = (interval.y1 - y0) / panels;
  const double half = 0.5 * panel_width;
  // The exponents: the nodes from the centre, the first panel's centre, the step between centres.
  Eigen::Array<double, kHalf + 2, 1> exponent;
  exponent.head<kHalf>() = half * rule.node;
  exponent[kHalf] = y0 + half;
  exponent[kHalf + 1] = panel_width;
  const Eigen::Array<double, kHalf + 2, 1> exponential = exponent.exp();
  const HalfRule::Half up = exponential.head<kHalf>();
  const HalfRule::Half down = up.inverse();
  Nodes weight;
  weight.head<kHalf>() = half * rule.weight;
  weight.tail<kHalf>() = weight.head<kHalf>();
  // Exact rewrites that save a multiplication per node: c/2 and h^2/(2c) carry the 1/2 of x and r; the
  // sign of x goes onto x_kink ((sign u - x_k)^2 = (u - sign x_k)^2) and, with the 2 of the gradient's
  // sums, into finish().
  const double x_kink = interval.sign * speed.x_kink;
  double half_centre = 0.5 * interval.c_start * exponential[kHalf];
  for (int p = 0; p < panels; ++p, half_centre *= exponential[kHalf + 1]) {
    const double half_h2_over_centre = 0.25 * h2 / half_centre;
    Nodes c;
    Nodes hc;
    c.head<kHalf>() = half_centre * up;
    c.tail<kHalf>() = half_centre * down;
    hc.head<kHalf>() = half_h2_over_centre * down;
    hc.tail<kHalf>() = half_h2_over_centre * up;
    const Nodes u = c - hc;  // sign * x
    const Nodes inv_r = (c + hc).inverse();
    const Nodes v = (speed.g2 * (u - x_kink).square() + speed.v_min2).sqrt();
    const Nodes wv_r = weight * v * inv_r;
    sums.value += wv_r;
    const Nodes k = wv_r * inv_r.square();
    sums.k += k;
    sums.ku += k * u;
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

constexpr int kMaxIntervalsPerSegment = kMaxBreaks + 1;

// The queue of intervals, integrated in order into each segment's sums when it is full and at the end.
class IntervalQueue {
 public:
  static constexpr int kCapacity = 4 * kMaxIntervalsPerSegment;

  // Room for one more segment's intervals (integrates what is queued otherwise).
  void reserve_segment(std::span<QuadratureSums> sums) {
    if (count_ + kMaxIntervalsPerSegment > kCapacity) integrate(sums);
  }
  void push(const QueuedInterval& interval) { queue_[count_++] = interval; }
  void integrate(std::span<QuadratureSums> sums) {
    const HalfRule& rule = half_rule();
    for (int i = 0; i < count_; ++i) {
      const QueuedInterval& interval = queue_[i];
      integrate_interval(rule, interval, sums[interval.segment]);
    }
    count_ = 0;
  }

 private:
  std::array<QueuedInterval, kCapacity> queue_;
  int count_ = 0;
};

// Speed part over [y_lo, y_hi], which maps to the signed x range [x_lo, x_hi]: its intervals, queued.
void queue_speed_integral(const QuadratureMap& map, double x_lo, double x_hi, double y_lo, double y_hi,
                          const SpeedProfile& speed, int segment, IntervalQueue& queue) {
  // Breakpoints in x: the point of minimum speed (a kink of |v| when v passes through zero) and, around it, a
  // geometric grading on the scale e, which resolves the branch points of |v| at x_k +- i e. Held as y,
  // between the interval's ends.
  std::array<double, kMaxBreaks + 2> breaks;
  int n = 0;
  breaks[n++] = y_lo;
  // Where |v| is rounded over more than kSmoothKink of the range, it is smooth enough without breakpoints.
  if (speed.g2 > 0.0 && speed.e < kSmoothKink * (x_hi - x_lo)) {
    auto add = [&](double x) {
      if (x > x_lo && x < x_hi && n <= kMaxBreaks) breaks[n++] = map.y_of(x);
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
  if (n > 2) std::sort(breaks.begin() + 1, breaks.begin() + n);
  breaks[n++] = y_hi;

  QueuedInterval interval;
  interval.c_start = map.c_start;
  interval.h2 = map.h * map.h;
  interval.sign = map.sign;
  interval.speed = speed;
  interval.segment = segment;
  for (int k = 0; k + 1 < n; ++k) {
    interval.y0 = breaks[k];
    interval.y1 = breaks[k + 1];
    if (!(interval.y1 > interval.y0)) continue;
    interval.panels = std::clamp(static_cast<int>(std::ceil((interval.y1 - interval.y0) / kMaxPanelWidth)), 1,
                                 kMaxPanelsPerPiece);
    queue.push(interval);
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

PreparedSegment prepare_segment(const FieldSegment& segment) {
  PreparedSegment out;
  out.radius = segment.radius;
  const Vector3 s = segment.p1 - segment.p0;
  const double length = s.norm();
  if (length < kPointElementLength) {
    out.point_element = true;
    out.p0 = 0.5 * (segment.p0 + segment.p1);
    out.v0 = 0.5 * (segment.v0 + segment.v1);
    return out;
  }
  out.p0 = segment.p0;
  out.v0 = segment.v0;
  out.length = length;
  out.inv_length = 1.0 / length;
  out.s_hat = s / length;
  out.g = (segment.v1 - segment.v0) / length;
  out.g2 = out.g.squaredNorm();
  if (out.g2 > 0.0) {
    out.t_kink = -segment.v0.dot(out.g) / out.g2;
    out.v_min2 = (segment.v0 + out.t_kink * out.g).squaredNorm();
    out.kink_width = std::sqrt(out.v_min2 / out.g2);
  } else {
    out.v_min2 = segment.v0.squaredNorm();
  }
  // A segment at rest (the base) has no speed part.
  out.at_rest = out.g2 == 0.0 && out.v_min2 == 0.0;
  return out;
}

namespace {

// The closed forms of one segment at one point, before its speed part is integrated. For a point element
// the kinetic members are its whole kinetic field; otherwise the directional terms, not yet divided by the
// length.
struct SegmentTerms {
  double static_part;
  double kinetic_part;
  Vector3 static_gradient;
  Vector3 kinetic_gradient;
  Vector3 h_vec;
  double sign;  // of the quadrature map (see QuadratureSums::ku)
  bool has_speed;
};

// Phase one: the closed forms; the speed part's intervals go to the queue (sums index `index`).
SegmentTerms closed_forms(const PreparedSegment& segment, const Vector3& point_in, int index,
                          IntervalQueue& queue) {
  SegmentTerms terms;
  terms.has_speed = false;
  if (segment.point_element) {
    const SegmentField f = point_element_field(segment.p0, segment.v0, point_in, segment.radius);
    terms.static_part = f.static_part;
    terms.kinetic_part = f.kinetic_part;
    terms.static_gradient = f.static_gradient;
    terms.kinetic_gradient = f.kinetic_gradient;
    return terms;
  }
  const Vector3& s_hat = segment.s_hat;
  const double length = segment.length;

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

  const Vector3& g = segment.g;
  const Vector3 v_c = segment.v0 + t0 * g;

  // Pieces of one sign of x, mirrored to [a, b] with 0 <= a < b; ra = sqrt(a^2 + h^2).
  struct Piece {
    double a, b, width, sign, ra;
  };
  std::array<Piece, 2> pieces{};
  int n_pieces = 0;
  if (x0 >= 0.0) {
    pieces[n_pieces++] = {x0, x1, length, 1.0, std::sqrt(x0 * x0 + h * h)};
  } else if (x1 <= 0.0) {
    pieces[n_pieces++] = {-x1, -x0, length, -1.0, std::sqrt(x1 * x1 + h * h)};
  } else {
    pieces[n_pieces++] = {0.0, -x0, -x0, -1.0, h};
    pieces[n_pieces++] = {0.0, x1, x1, 1.0, h};
  }

  PieceIntegrals total;
  double s0_by_piece[2] = {0.0, 0.0};
  for (int k = 0; k < n_pieces; ++k) {
    const Piece& pc = pieces[k];
    const PieceIntegrals pi = piece_integrals(pc.a, pc.b, pc.width, h, pc.ra);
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
  if (!segment.at_rest) {
    terms.has_speed = true;
    SpeedProfile profile;
    profile.g2 = segment.g2;
    profile.x_kink = segment.t_kink - t0;
    profile.v_min2 = segment.v_min2;
    profile.e = segment.kink_width;
    QuadratureMap map;
    map.h = h;
    if (n_pieces == 2) {
      map.straddles_foot = true;
      map.c_start = h;
      terms.sign = map.sign;
      queue_speed_integral(map, x0, x1, -s0_by_piece[0], s0_by_piece[1], profile, index, queue);
    } else {
      map.sign = pieces[0].sign;
      map.a = pieces[0].a;
      map.ra = pieces[0].ra;
      map.c_start = map.a + map.ra;
      terms.sign = map.sign;
      queue_speed_integral(map, x0, x1, 0.0, s0_by_piece[0], profile, index, queue);
    }
  }

  // v(x).p(x) = c0 + c1 x + c2 x^2
  const double c0 = v_c.dot(h_vec);
  const double c1 = g.dot(h_vec) - v_c.dot(s_hat);
  const double c2 = -g.dot(s_hat);

  const double inv_length = segment.inv_length;
  SegmentTerms& out = terms;
  out.static_part = total.s0 * inv_length;
  out.static_gradient = -(h_vec * total.i0 - s_hat * total.i1) * inv_length;
  out.kinetic_part = c0 * total.i0 + c1 * total.i1 + c2 * total.i2;
  out.kinetic_gradient =
      (v_c * total.i0 + g * total.i1) - 3.0 * (h_vec * (c0 * total.j0 + c1 * total.j1 + c2 * total.j2) -
                                               s_hat * (c0 * total.j1 + c1 * total.j2 + c2 * total.j3));
  terms.h_vec = h_vec;
  return terms;
}

// Phase two done: adds the integrated speed part to the closed forms.
SegmentField finish(const PreparedSegment& segment, const SegmentTerms& terms, const QuadratureSums& sums) {
  SegmentField out;
  out.static_part = terms.static_part;
  out.static_gradient = terms.static_gradient;
  out.kinetic_part = terms.kinetic_part;
  out.kinetic_gradient = terms.kinetic_gradient;
  if (segment.point_element) return out;
  double speed_value = 0.0;
  Vector3 speed_gradient = Vector3::Zero();
  if (terms.has_speed) {
    speed_value = sums.value.sum();
    speed_gradient =
        -(terms.h_vec * (2.0 * sums.k.sum()) - segment.s_hat * (2.0 * terms.sign * sums.ku.sum()));
  }
  out.kinetic_part = (speed_value + out.kinetic_part) * segment.inv_length;
  out.kinetic_gradient = (speed_gradient + out.kinetic_gradient) * segment.inv_length;
  return out;
}

// Segments evaluated together: their closed forms first, then all their queued intervals.
constexpr std::size_t kBatch = 16;

// Calls add(field) for each segment, in order. `segments` are prepared ones; `prepare` gives segment k.
template <class Prepare, class Add>
void evaluate_batches(std::size_t count, const Vector3& point, Prepare&& prepare, Add&& add) {
  std::array<const PreparedSegment*, kBatch> batch;
  std::array<SegmentTerms, kBatch> terms;
  std::array<QuadratureSums, kBatch> sums;
  IntervalQueue queue;
  for (std::size_t start = 0; start < count; start += kBatch) {
    const std::size_t n = std::min(kBatch, count - start);
    const std::span<QuadratureSums> batch_sums(sums.data(), n);
    for (std::size_t k = 0; k < n; ++k) {
      batch[k] = &prepare(start + k, k);
      sums[k].clear();
      queue.reserve_segment(batch_sums);
      terms[k] = closed_forms(*batch[k], point, static_cast<int>(k), queue);
    }
    queue.integrate(batch_sums);
    for (std::size_t k = 0; k < n; ++k) add(finish(*batch[k], terms[k], sums[k]));
  }
}

template <class Add>
void evaluate_segments(std::span<const PreparedSegment> segments, const Vector3& point, Add&& add) {
  evaluate_batches(
      segments.size(), point,
      [&](std::size_t i, std::size_t) -> const PreparedSegment& { return segments[i]; }, add);
}

template <class Add>
void evaluate_segments(std::span<const FieldSegment> segments, const Vector3& point, Add&& add) {
  std::array<PreparedSegment, kBatch> scratch;
  evaluate_batches(
      segments.size(), point,
      [&](std::size_t i, std::size_t k) -> const PreparedSegment& {
        scratch[k] = prepare_segment(segments[i]);
        return scratch[k];
      },
      add);
}

}  // namespace

SegmentField segment_field(const PreparedSegment& segment, const Vector3& point) {
  SegmentField out;
  evaluate_segments(std::span<const PreparedSegment>(&segment, 1), point,
                    [&](const SegmentField& f) { out = f; });
  return out;
}

SegmentField segment_field(const FieldSegment& segment, const Vector3& point) {
  return segment_field(prepare_segment(segment), point);
}

namespace {

template <class Segment>
FieldSample sum_field(std::span<const Segment> segments, const Vector3& point,
                      const DangerFieldGains& gains) {
  FieldSample out;
  Vector3 static_gradient = Vector3::Zero();
  Vector3 kinetic_gradient = Vector3::Zero();
  evaluate_segments(segments, point, [&](const SegmentField& f) {
    out.static_part += f.static_part;
    out.kinetic_part += f.kinetic_part;
    static_gradient += f.static_gradient;
    kinetic_gradient += f.kinetic_gradient;
  });
  out.cdf = gains.static_gain * out.static_part + gains.kinetic_gain * out.kinetic_part;
  out.gradient = gains.static_gain * static_gradient + gains.kinetic_gain * kinetic_gradient;
  const double gradient_norm = out.gradient.norm();
  if (gradient_norm > 0.0) out.vector = out.gradient * (out.cdf / gradient_norm);
  return out;
}

}  // namespace

FieldSample danger_field(std::span<const PreparedSegment> segments, const Vector3& point,
                         const DangerFieldGains& gains) {
  return sum_field(segments, point, gains);
}

FieldSample danger_field(std::span<const FieldSegment> segments, const Vector3& point,
                         const DangerFieldGains& gains) {
  return sum_field(segments, point, gains);
}

}  // namespace cellguard::control
