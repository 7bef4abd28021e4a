#pragma once

#include <cstdint>
#include <string_view>

namespace cellguard::labcomm {

// Outcome of every codec operation. The hot path reports failures through this code instead of exceptions,
// so a malformed datagram costs a branch, never an unwinding.
enum class Error : std::uint8_t {
  ok = 0,
  end_of_stream,           // StreamReader: the input ended exactly on a packet boundary
  truncated,               // the input ends inside a packet (header or payload)
  varint_too_long,         // a varint with more than 5 bytes
  varint_overflow,         // a 5-byte varint whose value does not fit in 32 bits
  buffer_too_small,        // the output buffer cannot hold the packet
  length_mismatch,         // the payload is shorter or longer than its layout or signature requires
  trailing_bytes,          // a datagram holds more bytes than its one packet
  missing_version,         // a packet arrived before the stream's VERSION packet
  unsupported_version,     // VERSION carries another protocol version
  intentions_variant,      // SAMPLE_DEF of the incompatible variant that carries an intentions list
  invalid_sample_id,       // SAMPLE_DEF defines an id in the system range (below 0x40)
  sample_id_out_of_range,  // SAMPLE_DEF defines an id above what this decoder tracks
  invalid_signature,       // the signature is not one well-formed type
  signature_mismatch,      // SAMPLE_DEF names a registered sample but with another signature
  unknown_sample_id,       // a sample whose id no accepted SAMPLE_DEF defined
  unregistered_sample,     // a sample the peer defined but this decoder was not set up to decode
  wrong_sample,            // decode() asked for another sample than the packet holds
  capacity_exceeded,       // a string or variable array is larger than its bounded storage
};

// Human-readable description, for logs and counters; never empty.
std::string_view message(Error error) noexcept;

}  // namespace cellguard::labcomm
