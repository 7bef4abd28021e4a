#pragma once
// Outcome of every DAQ source operation. The hot path (read_scan) reports failures through this code, never
// through exceptions or logging.

#include <cstdint>
#include <string_view>

namespace cellguard::daq {

enum class DaqError : std::uint8_t {
  ok = 0,
  // Set-up (open / start).
  device_missing,      // the device node does not exist or has no board attached
  permission_denied,   // the device node exists but this user may not open it
  device_busy,         // another process holds the subdevice (EBUSY)
  open_failed,         // any other failure to open the device
  no_analog_input,     // no analog input subdevice, or the configured one is not one
  no_command_support,  // the subdevice cannot run hardware-timed input commands (SDF_CMD_READ)
  invalid_config,      // no channels, too many, a channel the board does not have, a bad period
  no_matching_range,   // no input range contains the configured voltage span
  command_rejected,    // the board refuses the acquisition command even after comedi_command_test
  period_not_exact,    // the board can only run the scan clock at another period than configured
  command_failed,      // comedi_command failed
  // Reading.
  not_running,   // read_scan before start() or after stop()
  timeout,       // no whole scan within the read timeout; not fatal, the next read continues
  end_of_data,   // a replay source has handed over all its scans
  device_lost,   // ENODEV: the board went away; fatal
  io_error,      // EIO; fatal
  read_failed,   // any other read error; fatal
  rearm_failed,  // an overrun recovery could not restart the command; fatal
};

// A fatal error ends the acquisition: read_scan keeps returning it until stop() and a new start().
constexpr bool is_fatal(DaqError error) noexcept {
  return error == DaqError::device_lost || error == DaqError::io_error || error == DaqError::read_failed ||
         error == DaqError::rearm_failed;
}

// Short description of the code, for logs and counters; never empty.
std::string_view message(DaqError error) noexcept;

}  // namespace cellguard::daq
