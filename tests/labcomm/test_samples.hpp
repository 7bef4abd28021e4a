#pragma once

// Sample types shared by the LabComm tests: the ORCA-style link samples of issue 5 and types that exercise
// every corner of the mapping.

#include <algorithm>
#include <array>
#include <cstdint>
#include <iterator>
#include <string_view>

#include "drivers/labcomm/types.hpp"

namespace cellguard::labcomm::test {

struct RobotState {
  static constexpr std::string_view labcomm_name = "robot_state";
  std::int32_t session_id = 0;
  std::int32_t seq = 0;
  std::int64_t t_ctrl_us = 0;
  std::int32_t ack_cmd_seq = 0;
  std::int32_t status = 0;
  std::int32_t late_count = 0;
  std::int32_t miss_count = 0;
  std::array<double, 6> q{};
  std::array<double, 6> qd{};
  std::array<double, 6> tau{};
  std::array<double, 6> q_ref_ctrl{};

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("session_id", self.session_id);
    visit("seq", self.seq);
    visit("t_ctrl_us", self.t_ctrl_us);
    visit("ack_cmd_seq", self.ack_cmd_seq);
    visit("status", self.status);
    visit("late_count", self.late_count);
    visit("miss_count", self.miss_count);
    visit("q", self.q);
    visit("qd", self.qd);
    visit("tau", self.tau);
    visit("q_ref_ctrl", self.q_ref_ctrl);
  }
  friend bool operator==(const RobotState&, const RobotState&) = default;
};

struct JointCommand {
  static constexpr std::string_view labcomm_name = "joint_command";
  std::int32_t session_id = 0;
  std::int32_t seq = 0;
  std::int32_t echo_state_seq = 0;
  std::int64_t t_pc_us = 0;
  std::int32_t mode = 0;
  std::array<double, 6> q_ref{};
  std::array<double, 6> qd_ref{};
  std::array<double, 6> tau_ff{};
  double speed_scale = 0.0;
  std::int32_t flags = 0;

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("session_id", self.session_id);
    visit("seq", self.seq);
    visit("echo_state_seq", self.echo_state_seq);
    visit("t_pc_us", self.t_pc_us);
    visit("mode", self.mode);
    visit("q_ref", self.q_ref);
    visit("qd_ref", self.qd_ref);
    visit("tau_ff", self.tau_ff);
    visit("speed_scale", self.speed_scale);
    visit("flags", self.flags);
  }
  friend bool operator==(const JointCommand&, const JointCommand&) = default;
};

struct Session {
  static constexpr std::string_view labcomm_name = "session";
  std::int32_t kind = 0;
  std::int32_t session_id = 0;
  std::int32_t protocol_version = 0;
  std::int32_t period_us = 0;
  std::int32_t n_joints = 0;
  BoundedString<200> text;

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("kind", self.kind);
    visit("session_id", self.session_id);
    visit("protocol_version", self.protocol_version);
    visit("period_us", self.period_us);
    visit("n_joints", self.n_joints);
    visit("text", self.text);
  }
  friend bool operator==(const Session&, const Session&) = default;
};

// Every primitive type once.
struct AllPrimitives {
  bool flag = false;
  std::uint8_t octet = 0;
  std::int16_t small = 0;
  std::int32_t medium = 0;
  std::int64_t large = 0;
  float single = 0.0F;
  double twice = 0.0;
  BoundedString<32> text;
  SampleRef ref;

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("flag", self.flag);
    visit("octet", self.octet);
    visit("small", self.small);
    visit("medium", self.medium);
    visit("large", self.large);
    visit("single", self.single);
    visit("twice", self.twice);
    visit("text", self.text);
    visit("ref", self.ref);
  }
  friend bool operator==(const AllPrimitives&, const AllPrimitives&) = default;
};

struct Point {
  double x = 0.0;
  double y = 0.0;
  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("x", self.x);
    visit("y", self.y);
  }
  friend bool operator==(const Point&, const Point&) = default;
};

struct Empty {
  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& /*visit*/, Self& /*self*/) {}
  friend bool operator==(const Empty&, const Empty&) = default;
};

// Nested structs and every kind of array, including variable elements inside arrays.
struct Nested {
  static constexpr std::string_view labcomm_name = "nested";
  Point origin;
  std::array<Point, 3> corners{};
  FixedArray<std::int32_t, 2, 3> matrix;
  std::array<std::array<std::int16_t, 3>, 2> rows{};
  std::int32_t c_array[4] = {};
  BoundedArray<double, 12, kVariable, 3> samples;
  BoundedVector<BoundedString<8>, 4> labels;
  BoundedArray<std::uint8_t, 16, kVariable, 2, kVariable> cube;
  BoundedVector<Point, 5> path;
  Empty nothing;
  std::array<BoundedVector<std::int32_t, 3>, 2> ragged{};

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("origin", self.origin);
    visit("corners", self.corners);
    visit("matrix", self.matrix);
    visit("rows", self.rows);
    visit("c_array", self.c_array);
    visit("samples", self.samples);
    visit("labels", self.labels);
    visit("cube", self.cube);
    visit("path", self.path);
    visit("nothing", self.nothing);
    visit("ragged", self.ragged);
  }
  friend bool operator==(const Nested& a, const Nested& b) {
    return a.origin == b.origin && a.corners == b.corners && a.matrix == b.matrix && a.rows == b.rows &&
           std::equal(std::begin(a.c_array), std::end(a.c_array), std::begin(b.c_array)) &&
           a.samples == b.samples && a.labels == b.labels && a.cube == b.cube && a.path == b.path &&
           a.ragged == b.ragged;
  }
};

}  // namespace cellguard::labcomm::test
