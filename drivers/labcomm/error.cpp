#include "drivers/labcomm/error.hpp"

namespace cellguard::labcomm {

std::string_view message(Error error) noexcept {
  switch (error) {
    case Error::ok:
      return "ok";
    case Error::end_of_stream:
      return "end of stream";
    case Error::truncated:
      return "truncated packet";
    case Error::varint_too_long:
      return "varint longer than 5 bytes";
    case Error::varint_overflow:
      return "varint value does not fit in 32 bits";
    case Error::buffer_too_small:
      return "output buffer too small";
    case Error::length_mismatch:
      return "payload length does not match its layout or signature";
    case Error::trailing_bytes:
      return "datagram holds bytes after its packet";
    case Error::missing_version:
      return "packet before the VERSION packet";
    case Error::unsupported_version:
      return "unsupported LabComm version";
    case Error::intentions_variant:
      return "SAMPLE_DEF with intentions (incompatible LabComm variant)";
    case Error::invalid_sample_id:
      return "SAMPLE_DEF defines a system id";
    case Error::sample_id_out_of_range:
      return "sample id out of the supported range";
    case Error::invalid_signature:
      return "malformed signature";
    case Error::signature_mismatch:
      return "signature differs from the registered sample";
    case Error::unknown_sample_id:
      return "sample id not defined on this stream";
    case Error::unregistered_sample:
      return "sample defined by the peer but not registered for decoding";
    case Error::wrong_sample:
      return "packet holds another sample than requested";
    case Error::capacity_exceeded:
      return "value larger than its bounded storage";
  }
  return "unknown error";
}

}  // namespace cellguard::labcomm
