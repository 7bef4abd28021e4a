#include "control/wire_model.hpp"

#include <algorithm>
#include <random>

namespace cellguard::control {
namespace {

// Two frame origins coincide for every q when they coincide at several unrelated configurations.
bool always_coincident(const RobotModel& model, int a, int b) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  KinematicsData data;
  for (int trial = 0; trial < 4; ++trial) {
    JointVector q;
    for (int j = 0; j < kNumJoints; ++j) q[j] = trial == 0 ? 0.0 : angle(rng);
    update_kinematics(model, q, JointVector::Zero(), data);
    if ((data.frame[a].translation() - data.frame[b].translation()).norm() > 1e-9) return false;
  }
  return true;
}

double link_radius(const RobotModel& model, int frame, double fallback) {
  double radius = 0.0;
  const int link = std::min(frame, kNumJoints);
  for (const Capsule& c : model.capsules) {
    // The flange carries the tool: a segment of the last link also takes the tool's capsule.
    const bool on_link = c.frame == link || (link == kNumJoints && c.frame > kNumJoints);
    if (on_link) radius = std::max(radius, c.radius);
  }
  return radius > 0.0 ? radius : fallback;
}

}  // namespace

WireModel make_wire_model(const RobotModel& model, const WireModelOptions& options) {
  if (options.frames.size() < 2) throw ModelError("wire model: at least two frames are needed");
  for (int f : options.frames) {
    if (f < 0 || f >= kNumFrames)
      throw ModelError("wire model: frame index " + std::to_string(f) + " is unknown");
  }
  if (!options.radii.empty() && options.radii.size() != options.frames.size() - 1) {
    throw ModelError("wire model: " + std::to_string(options.radii.size()) + " radii given for " +
                     std::to_string(options.frames.size() - 1) + " segments");
  }
  WireModel wire;
  int from = options.frames.front();
  for (std::size_t i = 1; i < options.frames.size(); ++i) {
    const int to = options.frames[i];
    if (options.skip_coincident && always_coincident(model, from, to)) continue;
    WireSegment segment;
    segment.from = from;
    segment.to = to;
    const double configured = options.radii.empty() ? 0.0 : options.radii[i - 1];
    segment.radius = configured > 0.0 ? configured : link_radius(model, from, options.default_radius);
    wire.segments.push_back(segment);
    from = to;
  }
  if (wire.segments.empty()) throw ModelError("wire model: all frames coincide; no segment is left");
  if (wire.segments.size() > static_cast<std::size_t>(kMaxWireSegments)) {
    throw ModelError("wire model: more than " + std::to_string(kMaxWireSegments) + " segments");
  }
  return wire;
}

void update_wire_segments(const WireModel& wire, const KinematicsData& data, WireSegments& out) {
  out.count = static_cast<int>(wire.segments.size());
  for (int i = 0; i < out.count; ++i) {
    const WireSegment& w = wire.segments[i];
    FieldSegment& s = out.segment[i];
    s.p0 = data.frame[w.from].translation();
    s.p1 = data.frame[w.to].translation();
    s.v0 = data.linear_velocity[w.from];
    s.v1 = data.linear_velocity[w.to];
    s.radius = w.radius;
  }
}

}  // namespace cellguard::control
