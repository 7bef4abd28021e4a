#include "drivers/labcomm/stream_reader.hpp"

namespace cellguard::labcomm {

Error StreamReader::next(Packet& out) noexcept {
  if (status_ != Error::ok) return status_;
  if (offset_ == stream_.size()) return Error::end_of_stream;
  const Error error = read_packet(stream_.subspan(offset_), out);
  if (error != Error::ok) {
    status_ = error;
    return error;
  }
  offset_ += out.size;
  ++packets_;
  return Error::ok;
}

}  // namespace cellguard::labcomm
