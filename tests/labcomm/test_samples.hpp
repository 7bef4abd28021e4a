#pragma once

// Sample types shared by the LabComm tests: the ORCA-style link samples and types that exercise
// every corner of the mapping.

#include <algorithm>
#include <array>
#include <cstdint>
#include <iterator>
#include <string_view>

#include "drivers/labcomm/types.hpp"
#include "drivers/orca/samples.hpp"

namespace cellguard::labcomm::test {

// The samples of the ORCA-style interface (drivers/orca) are the codec's main users and its realistic test
// cases.
using orca::JointCommand;
using orca::RobotState;
using orca::Session;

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
