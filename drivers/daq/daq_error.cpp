#include "drivers/daq/daq_error.hpp"

namespace cellguard::daq {

std::string_view message(DaqError error) noexcept {
  switch (error) {
    case DaqError::ok:
      return "ok";
    case DaqError::device_missing:
      return "DAQ device missing";
    case DaqError::permission_denied:
      return "permission denied on the DAQ device";
    case DaqError::device_busy:
      return "DAQ subdevice busy (held by another process)";
    case DaqError::open_failed:
      return "cannot open the DAQ device";
    case DaqError::no_analog_input:
      return "no analog input subdevice";
    case DaqError::no_command_support:
      return "analog input cannot run hardware-timed commands";
    case DaqError::invalid_config:
      return "invalid DAQ configuration";
    case DaqError::no_matching_range:
      return "no input range covers the configured voltage span";
    case DaqError::command_rejected:
      return "acquisition command rejected by the board";
    case DaqError::period_not_exact:
      return "the board cannot run the configured scan period exactly";
    case DaqError::command_failed:
      return "acquisition command failed to start";
    case DaqError::not_running:
      return "acquisition not running";
    case DaqError::timeout:
      return "no scan within the read timeout";
    case DaqError::end_of_data:
      return "end of recorded scans";
    case DaqError::device_lost:
      return "DAQ device lost (ENODEV)";
    case DaqError::io_error:
      return "DAQ I/O error (EIO)";
    case DaqError::read_failed:
      return "DAQ read failed";
    case DaqError::rearm_failed:
      return "cannot restart the acquisition after an overrun";
  }
  return "unknown DAQ error";
}

}  // namespace cellguard::daq
