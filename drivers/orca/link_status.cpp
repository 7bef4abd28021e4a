#include "drivers/orca/link_status.hpp"

namespace cellguard::orca {

std::string_view to_text(LinkState state) noexcept {
  switch (state) {
    case LinkState::idle:
      return "idle";
    case LinkState::monitoring:
      return "monitoring";
    case LinkState::commanding:
      return "commanding";
    case LinkState::fault:
      return "fault";
  }
  return "unknown";
}

std::string_view to_text(LinkFault fault) noexcept {
  switch (fault) {
    case LinkFault::none:
      return "none";
    case LinkFault::comm_timeout:
      return "comm timeout";
    case LinkFault::bad_datagrams:
      return "bad datagrams";
  }
  return "unknown";
}

std::string_view to_text(RejectReason reason) noexcept {
  switch (reason) {
    case RejectReason::none:
      return "";
    case RejectReason::invalid_session_id:
      return "invalid session_id: 0 is reserved";
    case RejectReason::wrong_protocol_version:
      return "wrong protocol_version";
    case RejectReason::wrong_joint_count:
      return "wrong n_joints";
    case RejectReason::wrong_period:
      return "wrong period_us";
  }
  return "unknown";
}

}  // namespace cellguard::orca
