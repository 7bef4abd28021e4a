#pragma once

#include <array>
#include <span>
#include <vector>

#include "control/danger_field.hpp"
#include "control/kinematics.hpp"
#include "control/robot_model.hpp"

// The wire model of the danger field (paper eq. 3-5): straight segments between consecutive frame origins
// from the base to the tool, each belonging to the link that carries it.
namespace cellguard::control {

inline constexpr int kMaxWireSegments = 16;

struct WireSegment {
  int from = kBaseFrame;  // frame whose origin is the start point; the segment belongs to this frame's link
  int to = kBaseFrame;
  double radius = 0.05;  // clamp radius for the danger field (see FieldSegment)
};

struct WireModel {
  std::vector<WireSegment> segments;  // built once; at most kMaxWireSegments
};

struct WireModelOptions {
  // Frames in order from the base to the tool.
  std::vector<int> frames{kBaseFrame, 1, 2, 3, 4, 5, 6, kTcpFrame};
  // Drop a frame whose origin always coincides with the previous one (the IRB 140 wrist). When false,
  // such pairs become zero-length segments, evaluated as point elements.
  bool skip_coincident = true;
  // Clamp radius per segment; <= 0 takes the largest collision capsule radius of the segment's link, or
  // default_radius when that link has none.
  std::vector<double> radii;
  double default_radius = 0.05;
};

// Throws ModelError for an unknown frame, fewer than two frames or too many segments.
WireModel make_wire_model(const RobotModel& model, const WireModelOptions& options);

// Fixed-capacity segment buffer for the field evaluation.
struct WireSegments {
  std::array<FieldSegment, kMaxWireSegments> segment{};
  int count = 0;
  std::span<const FieldSegment> view() const { return {segment.data(), static_cast<std::size_t>(count)}; }
};

// Endpoints and endpoint velocities of every segment at the state held in `data`. Allocation-free.
void update_wire_segments(const WireModel& wire, const KinematicsData& data, WireSegments& out);

}  // namespace cellguard::control
