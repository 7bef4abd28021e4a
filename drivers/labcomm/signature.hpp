#pragma once

// Signatures read from the wire, handled without knowing a C++ type: validation, skipping a value, and a
// readable rendering for logs and error messages.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "drivers/labcomm/error.hpp"
#include "drivers/labcomm/wire.hpp"

namespace cellguard::labcomm {

// Nesting limit for arrays and structs, so a hostile signature cannot exhaust the stack.
inline constexpr int kMaxTypeNesting = 32;

// Ok if `signature` is exactly one well-formed type (known type codes, arrays with at least one dimension,
// named struct fields, nesting within kMaxTypeNesting); Error::invalid_signature otherwise.
Error validate_signature(std::span<const std::uint8_t> signature) noexcept;

// Reads past one value of type `signature` in `value`. Returns Error::invalid_signature for a malformed
// signature, or the reader's error (Error::truncated when the value is cut short). Runs in time linear in
// the bytes consumed: fixed-size element runs are skipped in one step.
Error skip_value(std::span<const std::uint8_t> signature, Reader& value) noexcept;

// Ok if `payload` is exactly one value of type `signature`; Error::length_mismatch if it is shorter or
// longer.
Error check_value(std::span<const std::uint8_t> signature, std::span<const std::uint8_t> payload) noexcept;

// The type in LabComm's declaration language, e.g. "struct { int seq; double q[6]; } robot_state";
// "<invalid signature>" when malformed. Allocates: not for the hot path.
std::string signature_to_text(std::span<const std::uint8_t> signature, std::string_view name = {});

}  // namespace cellguard::labcomm
