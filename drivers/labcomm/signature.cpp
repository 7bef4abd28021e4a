#include "drivers/labcomm/signature.hpp"

#include <limits>
#include <vector>

namespace cellguard::labcomm {
namespace {

constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

constexpr std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) noexcept {
  if (a != 0 && b > kSaturated / a) return kSaturated;
  return a * b;
}
constexpr std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) noexcept {
  return b > kSaturated - a ? kSaturated : a + b;
}

// Encoded size of a type when every value has the same size (no strings, no variable dimensions).
struct Shape {
  bool fixed = true;
  std::uint64_t size = 0;
};

std::uint64_t primitive_size(std::uint32_t code) noexcept {
  switch (code) {
    case kTypeBoolean:
    case kTypeByte:
      return 1;
    case kTypeShort:
      return 2;
    case kTypeInt:
    case kTypeFloat:
    case kTypeSampleRef:
      return 4;
    case kTypeLong:
    case kTypeDouble:
      return 8;
    default:
      return 0;
  }
}

// Reads one type from `sig`; false if malformed.
bool parse_type(Reader& sig, int depth, Shape& shape) noexcept {
  if (depth > kMaxTypeNesting) return false;
  const std::uint32_t code = sig.get_varint();
  if (sig.failed()) return false;
  if (const std::uint64_t size = primitive_size(code); size != 0) {
    shape = {true, size};
    return true;
  }
  switch (code) {
    case kTypeString:
      shape = {false, 0};
      return true;
    case kTypeArray: {
      const std::uint32_t rank = sig.get_varint();
      if (sig.failed() || rank == 0) return false;
      bool variable = false;
      std::uint64_t count = 1;
      for (std::uint32_t d = 0; d < rank; ++d) {
        const std::uint32_t dim = sig.get_varint();
        if (sig.failed()) return false;
        if (dim == 0) {
          variable = true;
        } else {
          count = saturating_mul(count, dim);
        }
      }
      Shape element;
      if (!parse_type(sig, depth + 1, element)) return false;
      shape =
          (variable || !element.fixed) ? Shape{false, 0} : Shape{true, saturating_mul(count, element.size)};
      return true;
    }
    case kTypeStruct: {
      const std::uint32_t fields = sig.get_varint();
      if (sig.failed()) return false;
      shape = {true, 0};
      for (std::uint32_t f = 0; f < fields; ++f) {
        const std::string_view name = sig.get_string();
        if (sig.failed() || name.empty()) return false;
        Shape field;
        if (!parse_type(sig, depth + 1, field)) return false;
        shape.fixed = shape.fixed && field.fixed;
        shape.size = shape.fixed ? saturating_add(shape.size, field.size) : 0;
      }
      return true;
    }
    default:
      return false;
  }
}

// Reads one type from `sig` and one value of that type from `value`; false if the signature is malformed.
// Value errors are left in `value`.
bool skip_type(Reader& sig, Reader& value, int depth) noexcept {
  if (depth > kMaxTypeNesting) return false;
  const Reader type_start = sig;
  const std::uint32_t code = sig.get_varint();
  if (sig.failed()) return false;
  if (const std::uint64_t size = primitive_size(code); size != 0) {
    value.skip(size);
    return true;
  }
  switch (code) {
    case kTypeString:
      value.skip(value.get_varint());
      return true;
    case kTypeArray: {
      // A fixed-size array (the common case: double q[6]) is skipped in one step.
      Reader probe = type_start;
      Shape whole;
      if (!parse_type(probe, depth, whole)) return false;
      if (whole.fixed) {
        sig = probe;
        if (whole.size > value.remaining()) {
          value.fail(Error::truncated);
        } else {
          value.skip(static_cast<std::size_t>(whole.size));
        }
        return true;
      }
      const std::uint32_t rank = sig.get_varint();
      std::uint64_t count = 1;
      for (std::uint32_t d = 0; d < rank; ++d) {
        std::uint32_t dim = sig.get_varint();
        if (dim == 0) dim = value.get_varint();
        count = saturating_mul(count, dim);
      }
      const Reader element_start = sig;
      Shape element;
      if (!parse_type(sig, depth + 1, element)) return false;
      if (value.failed()) return true;
      if (element.fixed) {
        const std::uint64_t bytes = saturating_mul(count, element.size);
        if (bytes > value.remaining()) {
          value.fail(Error::truncated);
        } else {
          value.skip(static_cast<std::size_t>(bytes));
        }
        return true;
      }
      // Every variable-size value takes at least one byte, so this loop is bounded by the input.
      for (std::uint64_t i = 0; i < count && !value.failed(); ++i) {
        Reader element_sig = element_start;
        if (!skip_type(element_sig, value, depth + 1)) return false;
      }
      return true;
    }
    case kTypeStruct: {
      const std::uint32_t fields = sig.get_varint();
      for (std::uint32_t f = 0; f < fields; ++f) {
        const std::string_view name = sig.get_string();
        if (sig.failed() || name.empty()) return false;
        if (!skip_type(sig, value, depth + 1)) return false;
      }
      return !sig.failed();
    }
    default:
      return false;
  }
}

std::string_view primitive_name(std::uint32_t code) noexcept {
  switch (code) {
    case kTypeBoolean:
      return "boolean";
    case kTypeByte:
      return "byte";
    case kTypeShort:
      return "short";
    case kTypeInt:
      return "int";
    case kTypeLong:
      return "long";
    case kTypeFloat:
      return "float";
    case kTypeDouble:
      return "double";
    case kTypeString:
      return "string";
    case kTypeSampleRef:
      return "sample";
    default:
      return {};
  }
}

// Renders `<type> <declarator>`, where array dimensions extend the declarator as in C: `int m[2][3]`.
bool render_type(Reader& sig, int depth, const std::string& declarator, std::string& out) {
  if (depth > kMaxTypeNesting) return false;
  const std::uint32_t code = sig.get_varint();
  if (sig.failed()) return false;
  auto append_declarator = [&] {
    if (!declarator.empty()) out += ' ' + declarator;
  };
  if (const std::string_view name = primitive_name(code); !name.empty()) {
    out += name;
    append_declarator();
    return true;
  }
  if (code == kTypeArray) {
    const std::uint32_t rank = sig.get_varint();
    if (sig.failed() || rank == 0) return false;
    std::string dims = "[";
    for (std::uint32_t d = 0; d < rank; ++d) {
      const std::uint32_t dim = sig.get_varint();
      if (sig.failed()) return false;
      if (d > 0) dims += ", ";
      dims += dim == 0 ? std::string("_") : std::to_string(dim);
    }
    dims += ']';
    return render_type(sig, depth + 1, declarator + dims, out);
  }
  if (code == kTypeStruct) {
    const std::uint32_t fields = sig.get_varint();
    if (sig.failed()) return false;
    if (fields == 0) {
      out += "void";
      append_declarator();
      return true;
    }
    out += "struct {";
    for (std::uint32_t f = 0; f < fields; ++f) {
      const std::string_view name = sig.get_string();
      if (sig.failed() || name.empty()) return false;
      out += ' ';
      if (!render_type(sig, depth + 1, std::string(name), out)) return false;
      out += ';';
    }
    out += " }";
    append_declarator();
    return true;
  }
  return false;
}

}  // namespace

Error validate_signature(std::span<const std::uint8_t> signature) noexcept {
  Reader sig(signature);
  Shape shape;
  if (!parse_type(sig, 0, shape) || sig.remaining() != 0) return Error::invalid_signature;
  return Error::ok;
}

Error skip_value(std::span<const std::uint8_t> signature, Reader& value) noexcept {
  Reader sig(signature);
  if (!skip_type(sig, value, 0) || sig.remaining() != 0) return Error::invalid_signature;
  return value.error();
}

Error check_value(std::span<const std::uint8_t> signature, std::span<const std::uint8_t> payload) noexcept {
  Reader value(payload);
  const Error error = skip_value(signature, value);
  if (error == Error::truncated) return Error::length_mismatch;
  if (error != Error::ok) return error;
  return value.remaining() == 0 ? Error::ok : Error::length_mismatch;
}

std::string signature_to_text(std::span<const std::uint8_t> signature, std::string_view name) {
  Reader sig(signature);
  std::string out;
  if (!render_type(sig, 0, std::string(name), out) || sig.remaining() != 0) return "<invalid signature>";
  return out;
}

}  // namespace cellguard::labcomm
