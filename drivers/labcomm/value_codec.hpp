#pragma once

// Compile-time mapping from C++ types to LabComm types: signature, encoded size, encode and decode.
//
//   C++                               LabComm
//   bool                              boolean
//   std::uint8_t                      byte (unsigned 0..255)
//   std::int16_t / int32_t / int64_t  short / int / long
//   float / double                    float / double
//   BoundedString<N>                  string (at most N bytes)
//   SampleRef                         sample_ref
//   std::array<T, N>, T[N]            T x[N]
//   FixedArray<T, A, B, ...>          T x[A, B, ...]
//   BoundedArray<T, Cap, 0, B, ...>   T x[_, B, ...] (at most Cap elements)
//   a described struct                struct { ... } with the fields in the order they are visited
//
// A described struct lists its fields once, for every use (signature, size, encode, decode):
//
//   struct JointCommand {
//     static constexpr std::string_view labcomm_name = "joint_command";  // optional: the sample name
//     std::int32_t seq = 0;
//     std::array<double, 6> q_ref{};
//     template <class Visitor, class Self>
//     static constexpr void labcomm_fields(Visitor& visit, Self& self) {
//       visit("seq", self.seq);
//       visit("q_ref", self.q_ref);
//     }
//   };
//
// Self is deduced as `JointCommand` or `const JointCommand`, so one list serves reading and writing.

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "drivers/labcomm/error.hpp"
#include "drivers/labcomm/types.hpp"
#include "drivers/labcomm/wire.hpp"

namespace cellguard::labcomm {

// Collects signature bytes; used only while setting up, so it may allocate.
class SignatureBuilder {
 public:
  void varint(std::uint32_t value) {
    for (std::size_t i = varint_size(value); i-- > 0;) {
      const auto group = static_cast<std::uint8_t>((value >> (7 * i)) & 0x7fU);
      bytes_.push_back(static_cast<std::uint8_t>(i > 0 ? (group | 0x80U) : group));
    }
  }
  void name(std::string_view text) {
    if (text.empty()) throw std::invalid_argument("labcomm: struct field without a name");
    varint(static_cast<std::uint32_t>(text.size()));
    bytes_.insert(bytes_.end(), text.begin(), text.end());
  }
  [[nodiscard]] std::vector<std::uint8_t> take() && { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

template <class T>
struct TypeCodec;

namespace detail {

template <class T>
inline constexpr bool kNoMapping = false;

struct FieldCounter {
  std::uint32_t count = 0;
  template <class Field>
  constexpr void operator()(std::string_view /*name*/, Field& /*field*/) noexcept {
    ++count;
  }
};

template <class Field>
using CodecOf = TypeCodec<std::remove_cvref_t<Field>>;

// Shared body of every array codec: elements in row-major order.
template <class Element>
struct ElementsCodec {
  template <class Range>
  static constexpr std::size_t size(const Range& elements, std::size_t count) noexcept {
    std::size_t n = 0;
    for (std::size_t i = 0; i < count; ++i) n += TypeCodec<Element>::size(elements[i]);
    return n;
  }
  template <class Range>
  static void encode(Writer& w, const Range& elements, std::size_t count) noexcept {
    for (std::size_t i = 0; i < count && !w.failed(); ++i) TypeCodec<Element>::encode(w, elements[i]);
  }
  template <class Range>
  static void decode(Reader& r, Range& elements, std::size_t count) noexcept {
    for (std::size_t i = 0; i < count && !r.failed(); ++i) TypeCodec<Element>::decode(r, elements[i]);
  }
};

template <std::size_t Rank>
void array_header(SignatureBuilder& b, const std::array<std::uint32_t, Rank>& dims) {
  b.varint(kTypeArray);
  b.varint(static_cast<std::uint32_t>(Rank));
  for (const auto d : dims) b.varint(d);
}

}  // namespace detail

// A struct that lists its fields through a static labcomm_fields(visitor, self), see the top of this file.
template <class T>
concept DescribedStruct = std::is_class_v<T> && requires(T& value, detail::FieldCounter& counter) {
  T::labcomm_fields(counter, value);
};

// The primary template has no mapping: using an unmapped type is a compile error naming the type.
template <class T>
struct TypeCodec {
  static_assert(
      detail::kNoMapping<T>,
      "no LabComm mapping for this type: use bool, std::uint8_t, std::int16_t/32_t/64_t, float, "
      "double, BoundedString, SampleRef, std::array, FixedArray, BoundedArray or a described struct");
};

template <>
struct TypeCodec<bool> {
  static void signature(SignatureBuilder& b) { b.varint(kTypeBoolean); }
  static constexpr std::size_t max_size() noexcept { return 1; }
  static constexpr std::size_t size(bool /*value*/) noexcept { return 1; }
  static void encode(Writer& w, bool value) noexcept { w.put_u8(value ? 1 : 0); }
  // Any non-zero byte is true, as in the reference implementations.
  static void decode(Reader& r, bool& value) noexcept { value = r.get_u8() != 0; }
};

template <>
struct TypeCodec<std::uint8_t> {
  static void signature(SignatureBuilder& b) { b.varint(kTypeByte); }
  static constexpr std::size_t max_size() noexcept { return 1; }
  static constexpr std::size_t size(std::uint8_t /*value*/) noexcept { return 1; }
  static void encode(Writer& w, std::uint8_t value) noexcept { w.put_u8(value); }
  static void decode(Reader& r, std::uint8_t& value) noexcept { value = r.get_u8(); }
};

template <>
struct TypeCodec<std::int16_t> {
  static void signature(SignatureBuilder& b) { b.varint(kTypeShort); }
  static constexpr std::size_t max_size() noexcept { return 2; }
  static constexpr std::size_t size(std::int16_t /*value*/) noexcept { return 2; }
  static void encode(Writer& w, std::int16_t value) noexcept {
    w.put_be16(static_cast<std::uint16_t>(value));
  }
  static void decode(Reader& r, std::int16_t& value) noexcept {
    value = static_cast<std::int16_t>(r.get_be16());
  }
};

template <>
struct TypeCodec<std::int32_t> {
  static void signature(SignatureBuilder& b) { b.varint(kTypeInt); }
  static constexpr std::size_t max_size() noexcept { return 4; }
  static constexpr std::size_t size(std::int32_t /*value*/) noexcept { return 4; }
  static void encode(Writer& w, std::int32_t value) noexcept {
    w.put_be32(static_cast<std::uint32_t>(value));
  }
  static void decode(Reader& r, std::int32_t& value) noexcept {
    value = static_cast<std::int32_t>(r.get_be32());
  }
};

template <>
struct TypeCodec<std::int64_t> {
  static void signature(SignatureBuilder& b) { b.varint(kTypeLong); }
  static constexpr std::size_t max_size() noexcept { return 8; }
  static constexpr std::size_t size(std::int64_t /*value*/) noexcept { return 8; }
  static void encode(Writer& w, std::int64_t value) noexcept {
    w.put_be64(static_cast<std::uint64_t>(value));
  }
  static void decode(Reader& r, std::int64_t& value) noexcept {
    value = static_cast<std::int64_t>(r.get_be64());
  }
};

// Floats travel as their IEEE-754 bit pattern; bit_cast keeps NaN payloads and signs exactly.
template <>
struct TypeCodec<float> {
  static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4);
  static void signature(SignatureBuilder& b) { b.varint(kTypeFloat); }
  static constexpr std::size_t max_size() noexcept { return 4; }
  static constexpr std::size_t size(float /*value*/) noexcept { return 4; }
  static void encode(Writer& w, float value) noexcept { w.put_be32(std::bit_cast<std::uint32_t>(value)); }
  static void decode(Reader& r, float& value) noexcept { value = std::bit_cast<float>(r.get_be32()); }
};

template <>
struct TypeCodec<double> {
  static_assert(std::numeric_limits<double>::is_iec559 && sizeof(double) == 8);
  static void signature(SignatureBuilder& b) { b.varint(kTypeDouble); }
  static constexpr std::size_t max_size() noexcept { return 8; }
  static constexpr std::size_t size(double /*value*/) noexcept { return 8; }
  static void encode(Writer& w, double value) noexcept { w.put_be64(std::bit_cast<std::uint64_t>(value)); }
  static void decode(Reader& r, double& value) noexcept { value = std::bit_cast<double>(r.get_be64()); }
};

template <>
struct TypeCodec<SampleRef> {
  static void signature(SignatureBuilder& b) { b.varint(kTypeSampleRef); }
  static constexpr std::size_t max_size() noexcept { return 4; }
  static constexpr std::size_t size(const SampleRef& /*value*/) noexcept { return 4; }
  static void encode(Writer& w, const SampleRef& value) noexcept { w.put_be32(value.id); }
  static void decode(Reader& r, SampleRef& value) noexcept { value.id = r.get_be32(); }
};

template <std::size_t Capacity>
struct TypeCodec<BoundedString<Capacity>> {
  static_assert(Capacity <= UINT32_MAX);
  using Value = BoundedString<Capacity>;
  static void signature(SignatureBuilder& b) { b.varint(kTypeString); }
  static constexpr std::size_t max_size() noexcept {
    return varint_size(static_cast<std::uint32_t>(Capacity)) + Capacity;
  }
  static constexpr std::size_t size(const Value& value) noexcept {
    return varint_size(static_cast<std::uint32_t>(value.size())) + value.size();
  }
  static void encode(Writer& w, const Value& value) noexcept { w.put_string(value.view()); }
  static void decode(Reader& r, Value& value) noexcept {
    const std::uint32_t length = r.get_varint();
    if (length > Capacity) {
      r.fail(Error::capacity_exceeded);
      return;
    }
    const auto bytes = r.get_bytes(length);
    if (r.failed()) return;
    std::copy(bytes.begin(), bytes.end(), value.data());
    value.set_size(length);
  }
};

template <class T, std::size_t N>
struct TypeCodec<std::array<T, N>> {
  static_assert(N > 0 && N <= UINT32_MAX, "a fixed dimension must be in 1..2^32-1");
  using Value = std::array<T, N>;
  static void signature(SignatureBuilder& b) {
    detail::array_header<1>(b, {static_cast<std::uint32_t>(N)});
    TypeCodec<T>::signature(b);
  }
  static constexpr std::size_t max_size() noexcept { return N * TypeCodec<T>::max_size(); }
  static constexpr std::size_t size(const Value& value) noexcept {
    return detail::ElementsCodec<T>::size(value, N);
  }
  static void encode(Writer& w, const Value& value) noexcept {
    detail::ElementsCodec<T>::encode(w, value, N);
  }
  static void decode(Reader& r, Value& value) noexcept { detail::ElementsCodec<T>::decode(r, value, N); }
};

template <class T, std::size_t N>
struct TypeCodec<T[N]> {
  static_assert(N > 0 && N <= UINT32_MAX, "a fixed dimension must be in 1..2^32-1");
  using Value = T[N];
  static void signature(SignatureBuilder& b) {
    detail::array_header<1>(b, {static_cast<std::uint32_t>(N)});
    TypeCodec<T>::signature(b);
  }
  static constexpr std::size_t max_size() noexcept { return N * TypeCodec<T>::max_size(); }
  static constexpr std::size_t size(const Value& value) noexcept {
    return detail::ElementsCodec<T>::size(value, N);
  }
  static void encode(Writer& w, const Value& value) noexcept {
    detail::ElementsCodec<T>::encode(w, value, N);
  }
  static void decode(Reader& r, Value& value) noexcept { detail::ElementsCodec<T>::decode(r, value, N); }
};

template <class T, std::uint32_t... Dims>
struct TypeCodec<FixedArray<T, Dims...>> {
  using Value = FixedArray<T, Dims...>;
  static void signature(SignatureBuilder& b) {
    detail::array_header(b, Value::kDims);
    TypeCodec<T>::signature(b);
  }
  static constexpr std::size_t max_size() noexcept { return Value::kSize * TypeCodec<T>::max_size(); }
  static constexpr std::size_t size(const Value& value) noexcept {
    return detail::ElementsCodec<T>::size(value.elements, Value::kSize);
  }
  static void encode(Writer& w, const Value& value) noexcept {
    detail::ElementsCodec<T>::encode(w, value.elements, Value::kSize);
  }
  static void decode(Reader& r, Value& value) noexcept {
    detail::ElementsCodec<T>::decode(r, value.elements, Value::kSize);
  }
};

// Variable extents go on the wire as varints, in dimension order, before the elements.
template <class T, std::size_t Capacity, std::uint32_t... Dims>
struct TypeCodec<BoundedArray<T, Capacity, Dims...>> {
  using Value = BoundedArray<T, Capacity, Dims...>;
  static void signature(SignatureBuilder& b) {
    detail::array_header(b, Value::kDims);
    TypeCodec<T>::signature(b);
  }
  static constexpr std::size_t max_size() noexcept {
    std::size_t n = Capacity * TypeCodec<T>::max_size();
    for (const auto d : Value::kDims) n += d == kVariable ? kMaxVarintBytes : 0;
    return n;
  }
  static constexpr std::size_t size(const Value& value) noexcept {
    std::size_t n = 0;
    for (std::size_t d = 0; d < Value::kRank; ++d) {
      if (Value::kDims[d] == kVariable) n += varint_size(value.extent(d));
    }
    return n + detail::ElementsCodec<T>::size(value, value.size());
  }
  static void encode(Writer& w, const Value& value) noexcept {
    for (std::size_t d = 0; d < Value::kRank; ++d) {
      if (Value::kDims[d] == kVariable) w.put_varint(value.extent(d));
    }
    detail::ElementsCodec<T>::encode(w, value, value.size());
  }
  static void decode(Reader& r, Value& value) noexcept {
    std::array<std::uint32_t, Value::kRank> extents = Value::kDims;
    for (std::size_t d = 0; d < Value::kRank; ++d) {
      if (Value::kDims[d] == kVariable) extents[d] = r.get_varint();
    }
    if (r.failed()) return;
    if (!value.resize(extents)) {
      r.fail(Error::capacity_exceeded);
      return;
    }
    detail::ElementsCodec<T>::decode(r, value, value.size());
  }
};

template <DescribedStruct T>
struct TypeCodec<T> {
  static void signature(SignatureBuilder& b) {
    T probe{};
    detail::FieldCounter counter;
    T::labcomm_fields(counter, probe);
    b.varint(kTypeStruct);
    b.varint(counter.count);
    auto visit = [&b](std::string_view name, const auto& field) {
      b.name(name);
      detail::CodecOf<decltype(field)>::signature(b);
    };
    T::labcomm_fields(visit, std::as_const(probe));
  }
  static constexpr std::size_t max_size() noexcept {
    const T probe{};
    std::size_t n = 0;
    auto visit = [&n](std::string_view, const auto& field) noexcept {
      n += detail::CodecOf<decltype(field)>::max_size();
    };
    T::labcomm_fields(visit, probe);
    return n;
  }
  static constexpr std::size_t size(const T& value) noexcept {
    std::size_t n = 0;
    auto visit = [&n](std::string_view, const auto& field) noexcept {
      n += detail::CodecOf<decltype(field)>::size(field);
    };
    T::labcomm_fields(visit, value);
    return n;
  }
  static void encode(Writer& w, const T& value) noexcept {
    auto visit = [&w](std::string_view, const auto& field) noexcept {
      detail::CodecOf<decltype(field)>::encode(w, field);
    };
    T::labcomm_fields(visit, value);
  }
  static void decode(Reader& r, T& value) noexcept {
    auto visit = [&r](std::string_view, auto& field) noexcept {
      if (!r.failed()) detail::CodecOf<decltype(field)>::decode(r, field);
    };
    T::labcomm_fields(visit, value);
  }
};

// The signature bytes of T (setup time: allocates). Throws std::invalid_argument for a nameless field.
template <class T>
std::vector<std::uint8_t> signature_of() {
  SignatureBuilder b;
  TypeCodec<T>::signature(b);
  return std::move(b).take();
}

// Bytes that encoding `value` takes, without the packet header.
template <class T>
constexpr std::size_t encoded_size(const T& value) noexcept {
  return TypeCodec<T>::size(value);
}

// Upper bound of the encoded size of any T value (strings and variable arrays at capacity).
template <class T>
constexpr std::size_t max_encoded_size() noexcept {
  return TypeCodec<T>::max_size();
}

// Upper bound of a whole sample packet of T: id and length varints plus the value.
template <class T>
constexpr std::size_t max_packet_size() noexcept {
  return 2 * kMaxVarintBytes + TypeCodec<T>::max_size();
}

// Encodes one value (a packet payload, no header) into out.
template <class T>
EncodeResult encode_value(const T& value, std::span<std::uint8_t> out) noexcept {
  Writer w(out);
  TypeCodec<T>::encode(w, value);
  if (w.failed()) return {w.error(), 0};
  return {Error::ok, w.size()};
}

// Decodes one value that must fill the payload exactly. Running out of payload, or bytes left over, is
// Error::length_mismatch: the packet's length disagrees with its signature. On error `out` holds partly
// decoded data and must not be used.
template <class T>
Error decode_value(std::span<const std::uint8_t> payload, T& out) noexcept {
  Reader r(payload);
  TypeCodec<T>::decode(r, out);
  if (r.error() == Error::truncated) return Error::length_mismatch;
  if (r.failed()) return r.error();
  if (r.remaining() != 0) return Error::length_mismatch;
  return Error::ok;
}

// Encodes a whole sample packet: <id> <length> <value>.
template <class T>
EncodeResult encode_packet(std::uint32_t id, const T& value, std::span<std::uint8_t> out) noexcept {
  const std::size_t payload = TypeCodec<T>::size(value);
  if (payload > UINT32_MAX) return {Error::capacity_exceeded, 0};
  Writer w(out);
  w.put_varint(id);
  w.put_varint(static_cast<std::uint32_t>(payload));
  TypeCodec<T>::encode(w, value);
  if (w.failed()) return {w.error(), 0};
  return {Error::ok, w.size()};
}

}  // namespace cellguard::labcomm
