#include "drivers/labcomm/value_codec.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "drivers/labcomm/signature.hpp"
#include "test_samples.hpp"
#include "test_util.hpp"

namespace cellguard::labcomm::test {
namespace {

template <class T>
Bytes encode(const T& value) {
  Bytes out(encoded_size(value));
  const EncodeResult result = encode_value(value, out);
  EXPECT_EQ(result.error, Error::ok);
  EXPECT_EQ(result.size, out.size());
  return out;
}

template <class T>
T round_trip(const T& value) {
  const Bytes wire = encode(value);
  T decoded{};
  EXPECT_EQ(decode_value(wire, decoded), Error::ok);
  return decoded;
}

// ---------------------------------------------------------------- signatures

TEST(LabcommSignature, Primitives) {
  EXPECT_EQ(hex(signature_of<bool>()), "20");
  EXPECT_EQ(hex(signature_of<std::uint8_t>()), "21");
  EXPECT_EQ(hex(signature_of<std::int16_t>()), "22");
  EXPECT_EQ(hex(signature_of<std::int32_t>()), "23");
  EXPECT_EQ(hex(signature_of<std::int64_t>()), "24");
  EXPECT_EQ(hex(signature_of<float>()), "25");
  EXPECT_EQ(hex(signature_of<double>()), "26");
  EXPECT_EQ(hex(signature_of<BoundedString<4>>()), "27");
  EXPECT_EQ(hex(signature_of<SampleRef>()), "28");
}

TEST(LabcommSignature, ArraysAndStructs) {
  EXPECT_EQ(hex(signature_of<std::array<double, 6>>()), "10 01 06 26");
  EXPECT_EQ(hex(signature_of<FixedArray<std::int32_t, 2, 3>>()), "10 02 02 03 23");
  // int m[2][3] is an array of arrays, unlike int m[2, 3].
  EXPECT_EQ(hex(signature_of<std::array<std::array<std::int32_t, 3>, 2>>()), "10 01 02 10 01 03 23");
  EXPECT_EQ(hex(signature_of<BoundedArray<std::int32_t, 6, kVariable, 3>>()), "10 02 00 03 23");
  EXPECT_EQ(hex(signature_of<BoundedVector<std::uint8_t, 300>>()), "10 01 00 21");
  EXPECT_EQ(hex(signature_of<std::array<std::uint8_t, 300>>()), "10 01 82 2c 21");
  EXPECT_EQ(hex(signature_of<Empty>()), "11 00");
  EXPECT_EQ(hex(signature_of<Point>()), "11 02 01 78 26 01 79 26");
}

TEST(LabcommSignature, AllPrimitivesStructByteForByte) {
  const Bytes expected = concat({bytes({0x11, 0x09}),                             //
                                 bytes({4, 'f', 'l', 'a', 'g', 0x20}),            //
                                 bytes({5, 'o', 'c', 't', 'e', 't', 0x21}),       //
                                 bytes({5, 's', 'm', 'a', 'l', 'l', 0x22}),       //
                                 bytes({6, 'm', 'e', 'd', 'i', 'u', 'm', 0x23}),  //
                                 bytes({5, 'l', 'a', 'r', 'g', 'e', 0x24}),       //
                                 bytes({6, 's', 'i', 'n', 'g', 'l', 'e', 0x25}),  //
                                 bytes({5, 't', 'w', 'i', 'c', 'e', 0x26}),       //
                                 bytes({4, 't', 'e', 'x', 't', 0x27}), bytes({3, 'r', 'e', 'f', 0x28})});
  EXPECT_EQ(hex(signature_of<AllPrimitives>()), hex(expected));
}

TEST(LabcommSignature, RendersAsLabCommDeclaration) {
  EXPECT_EQ(signature_to_text(signature_of<float>(), "data"), "float data");
  EXPECT_EQ(signature_to_text(signature_of<Session>(), "session"),
            "struct { int kind; int session_id; int protocol_version; int period_us; int n_joints; "
            "string text; } session");
  EXPECT_EQ(signature_to_text(signature_of<Nested>()),
            "struct { struct { double x; double y; } origin; struct { double x; double y; } corners[3]; "
            "int matrix[2, 3]; short rows[2][3]; int c_array[4]; double samples[_, 3]; string labels[_]; "
            "byte cube[_, 2, _]; struct { double x; double y; } path[_]; void nothing; int ragged[2][_]; }");
  EXPECT_EQ(signature_to_text(bytes({0x29})), "<invalid signature>");
}

TEST(LabcommSignature, GeneratedSignaturesAreValid) {
  EXPECT_EQ(validate_signature(signature_of<RobotState>()), Error::ok);
  EXPECT_EQ(validate_signature(signature_of<JointCommand>()), Error::ok);
  EXPECT_EQ(validate_signature(signature_of<Session>()), Error::ok);
  EXPECT_EQ(validate_signature(signature_of<AllPrimitives>()), Error::ok);
  EXPECT_EQ(validate_signature(signature_of<Nested>()), Error::ok);
}

TEST(LabcommSignature, MalformedSignaturesAreRejected) {
  const std::vector<Bytes> malformed = {
      {},                                                             // nothing
      bytes({0x29}),                                                  // unknown type code
      bytes({0x12}),                                                  // unknown type code
      bytes({0x40}),                                                  // a type reference: not flat
      bytes({0x23, 0x23}),                                            // two types
      bytes({0x10, 0x00, 0x23}),                                      // array without dimensions
      bytes({0x10, 0x01, 0x03}),                                      // array without element type
      bytes({0x11, 0x02, 0x01, 'a', 0x23}),                           // struct missing a field
      bytes({0x11, 0x01, 0x00, 0x23}),                                // nameless field
      bytes({0x11, 0x01, 0x05, 'a', 0x23}),                           // name runs past the end
      bytes({0x10, 0x81, 0x80, 0x80, 0x80, 0x80, 0x01, 0x00, 0x23}),  // overlong varint
  };
  for (const auto& sig : malformed) {
    EXPECT_EQ(validate_signature(sig), Error::invalid_signature) << hex(sig);
    EXPECT_EQ(check_value(sig, Bytes(16)), Error::invalid_signature) << hex(sig);
  }
}

TEST(LabcommSignature, NestingIsBounded) {
  Bytes deep;
  for (int i = 0; i <= kMaxTypeNesting; ++i) deep.insert(deep.end(), {0x10, 0x01, 0x01});
  deep.push_back(0x23);
  EXPECT_EQ(validate_signature(deep), Error::invalid_signature);
  Bytes ok(deep.begin() + 3, deep.end());  // one level less
  EXPECT_EQ(validate_signature(ok), Error::ok);
}

// ---------------------------------------------------------------- primitive values

TEST(LabcommValue, PrimitiveWireBytes) {
  EXPECT_EQ(hex(encode(true)), "01");
  EXPECT_EQ(hex(encode(false)), "00");
  EXPECT_EQ(hex(encode(std::uint8_t{255})), "ff");
  EXPECT_EQ(hex(encode(std::int16_t{-2})), "ff fe");
  EXPECT_EQ(hex(encode(std::int32_t{0x01020304})), "01 02 03 04");
  EXPECT_EQ(hex(encode(std::int32_t{-1})), "ff ff ff ff");
  EXPECT_EQ(hex(encode(std::numeric_limits<std::int64_t>::min())), "80 00 00 00 00 00 00 00");
  EXPECT_EQ(hex(encode(1.0F)), "3f 80 00 00");
  EXPECT_EQ(hex(encode(-2.5F)), "c0 20 00 00");
  EXPECT_EQ(hex(encode(1.0)), "3f f0 00 00 00 00 00 00");
  EXPECT_EQ(hex(encode(SampleRef{0x41})), "00 00 00 41");
}

template <class T>
void expect_integer_round_trips() {
  using L = std::numeric_limits<T>;
  for (const T v :
       {L::min(), static_cast<T>(L::min() + 1), T{-1}, T{0}, T{1}, static_cast<T>(L::max() - 1), L::max()}) {
    EXPECT_EQ(round_trip(v), v);
  }
}

TEST(LabcommValue, IntegerExtremesRoundTrip) {
  expect_integer_round_trips<std::int16_t>();
  expect_integer_round_trips<std::int32_t>();
  expect_integer_round_trips<std::int64_t>();
  for (int v = 0; v <= 255; ++v) EXPECT_EQ(round_trip(static_cast<std::uint8_t>(v)), v);
  EXPECT_TRUE(round_trip(true));
  EXPECT_FALSE(round_trip(false));
}

TEST(LabcommValue, BooleanAcceptsAnyNonZeroByteAsTrue) {
  bool value = false;
  EXPECT_EQ(decode_value(bytes({0x02}), value), Error::ok);
  EXPECT_TRUE(value);
  EXPECT_EQ(decode_value(bytes({0x00}), value), Error::ok);
  EXPECT_FALSE(value);
}

TEST(LabcommValue, FloatBitPatternsSurviveExactly) {
  const std::uint32_t patterns[] = {
      0x00000000, 0x80000000,              // +0, -0
      0x00000001, 0x807fffff,              // smallest subnormal, largest negative subnormal
      0x7f7fffff, 0xff7fffff,              // +-max
      0x7f800000, 0xff800000,              // +-inf
      0x7fc00000, 0xffc00000,              // quiet NaNs
      0x7fc00001, 0x7fffffff,              // quiet NaNs with payload
      0x7f800001, 0xffbfffff, 0x7fa5a5a5,  // signalling NaNs
  };
  for (const std::uint32_t bits : patterns) {
    const float value = std::bit_cast<float>(bits);
    const Bytes wire = encode(value);
    EXPECT_EQ(wire, bytes({static_cast<int>(bits >> 24), static_cast<int>((bits >> 16) & 0xff),
                           static_cast<int>((bits >> 8) & 0xff), static_cast<int>(bits & 0xff)}));
    float decoded = 0.0F;
    ASSERT_EQ(decode_value(wire, decoded), Error::ok);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(decoded), bits) << std::hex << bits;
  }
}

TEST(LabcommValue, DoubleBitPatternsSurviveExactly) {
  const std::uint64_t patterns[] = {
      0x0000000000000000, 0x8000000000000000, 0x0000000000000001, 0x800fffffffffffff, 0x7fefffffffffffff,
      0xffefffffffffffff, 0x7ff0000000000000, 0xfff0000000000000, 0x7ff8000000000000, 0xfff8000000000000,
      0x7ff8000000000001, 0x7fffffffffffffff, 0x7ff0000000000001, 0xfff7ffffffffffff, 0x7ff5a5a5a5a5a5a5,
  };
  for (const std::uint64_t bits : patterns) {
    double decoded = 0.0;
    const Bytes wire = encode(std::bit_cast<double>(bits));
    ASSERT_EQ(wire.size(), 8U);
    EXPECT_EQ(wire[0], bits >> 56);
    EXPECT_EQ(wire[7], bits & 0xff);
    ASSERT_EQ(decode_value(wire, decoded), Error::ok);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(decoded), bits) << std::hex << bits;
  }
}

TEST(LabcommValue, AllPrimitivesInOneStruct) {
  AllPrimitives v;
  v.flag = true;
  v.octet = 200;
  v.small = -12345;
  v.medium = std::numeric_limits<std::int32_t>::min();
  v.large = std::numeric_limits<std::int64_t>::max();
  v.single = -0.0F;
  v.twice = std::numeric_limits<double>::denorm_min();
  ASSERT_TRUE(v.text.assign("Gefahr \xe2\x86\xaf 3 \xc2\xb5m"));  // UTF-8 bytes pass through
  v.ref = SampleRef{0x40};
  const Bytes wire = encode(v);
  EXPECT_EQ(wire.size(), 1 + 1 + 2 + 4 + 8 + 4 + 8 + (1 + v.text.size()) + 4);
  EXPECT_EQ(round_trip(v), v);
}

// ---------------------------------------------------------------- strings

TEST(LabcommValue, StringsEmptyFullAndTooLong) {
  BoundedString<5> empty;
  EXPECT_EQ(hex(encode(empty)), "00");
  EXPECT_EQ(round_trip(empty), empty);

  BoundedString<5> full;
  ASSERT_TRUE(full.assign("abcde"));
  EXPECT_EQ(hex(encode(full)), "05 61 62 63 64 65");
  EXPECT_EQ(round_trip(full).view(), "abcde");

  EXPECT_FALSE(full.assign("abcdef"));
  EXPECT_EQ(full.view(), "abcde");  // unchanged

  BoundedString<5> small;
  EXPECT_EQ(decode_value(bytes({0x06, 'a', 'b', 'c', 'd', 'e', 'f'}), small), Error::capacity_exceeded);
}

TEST(LabcommValue, LongStringUsesMultiByteLength) {
  BoundedString<300> text;
  ASSERT_TRUE(text.assign(std::string(200, 'x')));
  const Bytes wire = encode(text);
  EXPECT_EQ(wire[0], 0x81);
  EXPECT_EQ(wire[1], 0x48);  // 200 = 1 * 128 + 72
  EXPECT_EQ(round_trip(text), text);
}

// ---------------------------------------------------------------- arrays and structs

TEST(LabcommValue, VariableDimensionExampleOfTheReference) {
  // int m[_, 3] with 2 rows: 02, then six ints.
  BoundedArray<std::int32_t, 6, kVariable, 3> m;
  ASSERT_TRUE(m.resize({2, 3}));
  for (std::size_t i = 0; i < 6; ++i) m[i] = static_cast<std::int32_t>(i + 1);
  EXPECT_EQ(hex(encode(m)), "02 00 00 00 01 00 00 00 02 00 00 00 03 00 00 00 04 00 00 00 05 00 00 00 06");
  EXPECT_EQ(round_trip(m), m);
}

TEST(LabcommValue, BoundedArrayEnforcesFixedDimensionsAndCapacity) {
  BoundedArray<std::int32_t, 6, kVariable, 3> m;
  EXPECT_FALSE(m.resize({2, 4}));  // 3 is fixed
  EXPECT_FALSE(m.resize({3, 3}));  // 9 > 6
  EXPECT_TRUE(m.resize({0, 3}));
  EXPECT_EQ(m.size(), 0U);
  EXPECT_EQ(hex(encode(m)), "00");

  // Three rows on the wire do not fit six elements.
  Bytes wire = bytes({0x03});
  wire.resize(1 + 9 * 4);
  EXPECT_EQ(decode_value(wire, m), Error::capacity_exceeded);
  // Extents whose product overflows must not wrap around into "fits".
  BoundedArray<std::uint8_t, 16, kVariable, kVariable> square;
  EXPECT_EQ(decode_value(bytes({0x8f, 0xff, 0xff, 0xff, 0x7f, 0x8f, 0xff, 0xff, 0xff, 0x7f}), square),
            Error::capacity_exceeded);
  EXPECT_EQ(decode_value(bytes({0x00, 0x8f, 0xff, 0xff, 0xff, 0x7f}), square), Error::ok);
  EXPECT_EQ(square.size(), 0U);
}

Nested make_nested() {
  Nested v;
  v.origin = {1.5, -2.25};
  v.corners = {Point{0, 1}, Point{2, 3}, Point{-4, std::numeric_limits<double>::infinity()}};
  for (std::size_t i = 0; i < 6; ++i) v.matrix.elements[i] = static_cast<std::int32_t>(i * 1000 - 2500);
  v.matrix.at(1, 2) = 42;
  v.rows = {{{1, -2, 3}, {-4, 5, std::numeric_limits<std::int16_t>::min()}}};
  for (int i = 0; i < 4; ++i) v.c_array[i] = -i;
  EXPECT_TRUE(v.samples.resize({3, 3}));
  for (std::size_t i = 0; i < v.samples.size(); ++i) v.samples[i] = 0.5 * static_cast<double>(i);
  BoundedString<8> label;
  for (const char* text : {"", "a", "12345678"}) {
    EXPECT_TRUE(label.assign(text));
    EXPECT_TRUE(v.labels.push_back(label));
  }
  EXPECT_TRUE(v.cube.resize({2, 2, 3}));
  for (std::size_t i = 0; i < v.cube.size(); ++i) v.cube[i] = static_cast<std::uint8_t>(250 + i);
  EXPECT_TRUE(v.path.push_back(Point{7, 8}));
  EXPECT_TRUE(v.ragged[0].push_back(9));
  EXPECT_TRUE(v.ragged[1].resize(3));
  return v;
}

TEST(LabcommValue, NestedArraysAndStructsRoundTrip) {
  const Nested v = make_nested();
  EXPECT_EQ(v.matrix.elements[5], 42);
  const Nested decoded = round_trip(v);
  EXPECT_EQ(decoded, v);
  EXPECT_EQ(decoded.matrix.at(1, 2), 42);
  EXPECT_EQ(decoded.labels[2].view(), "12345678");
  EXPECT_EQ(decoded.cube.extent(0), 2U);
  EXPECT_EQ(decoded.cube.extent(2), 3U);
  // The encoding is not a tautology: change one element and the decoded value differs.
  Nested changed = v;
  changed.cube[11] = 0;
  EXPECT_NE(round_trip(changed), v);
}

TEST(LabcommValue, GenericSkipAgreesWithTypedEncoding) {
  const Nested nested = make_nested();
  EXPECT_EQ(check_value(signature_of<Nested>(), encode(nested)), Error::ok);
  EXPECT_EQ(check_value(signature_of<RobotState>(), encode(RobotState{})), Error::ok);
  Session session;
  ASSERT_TRUE(session.text.assign("hello"));
  EXPECT_EQ(check_value(signature_of<Session>(), encode(session)), Error::ok);
  Bytes longer = encode(session);
  longer.push_back(0);
  EXPECT_EQ(check_value(signature_of<Session>(), longer), Error::length_mismatch);
  EXPECT_EQ(check_value(signature_of<Session>(), Bytes(longer.begin(), longer.end() - 2)),
            Error::length_mismatch);
}

TEST(LabcommValue, GenericSkipOfHugeArraysDoesNotLoop) {
  // 2^32-1 elements of a fixed-size type cannot fit: rejected at once.
  EXPECT_EQ(check_value(bytes({0x10, 0x01, 0x00, 0x26}), bytes({0x8f, 0xff, 0xff, 0xff, 0x7f})),
            Error::length_mismatch);
  // 2^32-1 void elements take no bytes at all: valid, and skipped in one step.
  EXPECT_EQ(check_value(bytes({0x10, 0x01, 0x00, 0x11, 0x00}), bytes({0x8f, 0xff, 0xff, 0xff, 0x7f})),
            Error::ok);
  // Variable-size elements take at least one byte each: the input bounds the work.
  EXPECT_EQ(check_value(bytes({0x10, 0x01, 0x00, 0x27}), bytes({0x8f, 0xff, 0xff, 0xff, 0x7f, 0x00})),
            Error::length_mismatch);
}

TEST(LabcommValue, SizesAreKnownAtCompileTime) {
  static_assert(max_encoded_size<RobotState>() == 6 * 4 + 8 + 24 * 8);
  static_assert(max_encoded_size<JointCommand>() == 5 * 4 + 8 + 19 * 8);
  static_assert(max_encoded_size<Session>() == 5 * 4 + 2 + 200);
  static_assert(max_packet_size<RobotState>() == 224 + 10);
  EXPECT_EQ(encoded_size(RobotState{}), 224U);
  EXPECT_EQ(encoded_size(JointCommand{}), 180U);
  const Nested nested = make_nested();
  EXPECT_LE(encoded_size(nested), max_encoded_size<Nested>());
}

// ---------------------------------------------------------------- rejection of short and long payloads

template <class T>
void expect_every_prefix_rejected(const T& value) {
  const Bytes wire = encode(value);
  for (std::size_t n = 0; n < wire.size(); ++n) {
    // An exactly sized heap copy, so that AddressSanitizer catches any read past the end.
    const Bytes prefix(wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(n));
    T decoded{};
    EXPECT_EQ(decode_value(prefix, decoded), Error::length_mismatch) << "prefix of " << n << " bytes";
    EXPECT_EQ(check_value(signature_of<T>(), prefix), Error::length_mismatch) << "prefix of " << n;
  }
  Bytes longer = wire;
  longer.push_back(0x00);
  T decoded{};
  EXPECT_EQ(decode_value(longer, decoded), Error::length_mismatch);
}

TEST(LabcommValue, EveryTruncationAndExtraByteIsALengthMismatch) {
  expect_every_prefix_rejected(RobotState{});
  expect_every_prefix_rejected(make_nested());
  AllPrimitives all;
  ASSERT_TRUE(all.text.assign("abc"));
  expect_every_prefix_rejected(all);
}

TEST(LabcommValue, EncodeIntoEveryTooSmallBufferFailsWithoutOverrun) {
  const Nested v = make_nested();
  const std::size_t size = encoded_size(v);
  for (std::size_t n = 0; n < size; ++n) {
    Bytes buffer(size + 8, 0xee);
    const EncodeResult result = encode_value(v, std::span(buffer).first(n));
    EXPECT_EQ(result.error, Error::buffer_too_small) << n;
    EXPECT_EQ(result.size, 0U);
    for (std::size_t i = n; i < buffer.size(); ++i) ASSERT_EQ(buffer[i], 0xee) << "overrun at " << i;
  }
}

}  // namespace
}  // namespace cellguard::labcomm::test
