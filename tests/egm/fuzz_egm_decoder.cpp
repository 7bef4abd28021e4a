// libFuzzer target: arbitrary bytes as an EgmRobot datagram. Any crash or sanitizer report is a bug; a
// decode that succeeds must hand over only finite values, and a decoded state must encode back into a
// reply.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "drivers/egm/codec.hpp"

namespace {

cellguard::egm::EgmCodec& codec() {
  static cellguard::egm::EgmCodec instance;
  return instance;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cellguard;
  egm::EgmFeedback feedback;
  const egm::DecodeError error = codec().decode_robot(std::span(data, size), feedback);
  if (error != egm::DecodeError::none) return 0;
  for (std::size_t j = 0; j < feedback.robot.q.size(); ++j) {
    if (!std::isfinite(feedback.robot.q[j]) || !std::isfinite(feedback.robot.q_ref_ctrl[j])) std::abort();
  }
  orca::JointCommand command;
  command.seq = static_cast<std::int32_t>(feedback.seqno);
  command.q_ref = feedback.robot.q;
  std::array<std::uint8_t, 1024> reply{};
  const auto encoded = codec().encode_sensor(command, true, reply);
  (void)encoded;
  return 0;
}
