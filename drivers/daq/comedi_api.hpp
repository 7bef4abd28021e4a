#pragma once
// The thin seam between the acquisition logic and comedilib: exactly the calls the Comedi source needs, with
// comedilib's types mirrored so that comedilib.h stays out of every header. One implementation calls
// comedilib (make_comedilib_api), a fake in the tests scripts the board's behaviour.
//
// Conventions, as comedilib's: int results are -1 on failure, and error() then gives the error number
// (an errno value for system errors such as ENOENT, EPIPE, ENODEV, EIO; comedilib's own numbers otherwise).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "drivers/daq/conversion.hpp"
#include "drivers/daq/scan.hpp"

namespace cellguard::daq {

// Values of comedilib's constants that the acquisition logic uses (comedi.h); the real implementation checks
// them against comedi.h at compile time.
namespace comedi {
inline constexpr int kSubdeviceAnalogInput = 1;  // COMEDI_SUBD_AI

inline constexpr unsigned kTrigNone = 0x01;    // TRIG_NONE
inline constexpr unsigned kTrigNow = 0x02;     // TRIG_NOW
inline constexpr unsigned kTrigFollow = 0x04;  // TRIG_FOLLOW
inline constexpr unsigned kTrigTimer = 0x10;   // TRIG_TIMER
inline constexpr unsigned kTrigCount = 0x20;   // TRIG_COUNT
inline constexpr unsigned kTrigExt = 0x40;     // TRIG_EXT
inline constexpr unsigned kWakeEos = 0x20;     // TRIG_WAKE_EOS (CMDF_WAKE_EOS): wake the reader every scan

inline constexpr unsigned kSdfCmdRead = 0x8000;         // SDF_CMD_READ
inline constexpr unsigned kSdfSoftCalibrated = 0x2000;  // SDF_SOFT_CALIBRATED
inline constexpr unsigned kSdfGround = 0x00100000;      // SDF_GROUND
inline constexpr unsigned kSdfCommon = 0x00200000;      // SDF_COMMON
inline constexpr unsigned kSdfDiff = 0x00400000;        // SDF_DIFF
inline constexpr unsigned kSdfRunning = 0x08000000;     // SDF_RUNNING
inline constexpr unsigned kSdfLsampl = 0x10000000;      // SDF_LSAMPL: 32-bit samples instead of 16-bit

inline constexpr unsigned kUnitVolt = 0;  // UNIT_volt

// CR_PACK(chan, rng, aref)
constexpr unsigned cr_pack(unsigned channel, unsigned range, unsigned aref) noexcept {
  return ((aref & 0x3U) << 24) | ((range & 0xffU) << 16) | (channel & 0xffffU);
}
constexpr unsigned cr_channel(unsigned packed) noexcept { return packed & 0xffffU; }
constexpr unsigned cr_range(unsigned packed) noexcept { return (packed >> 16) & 0xffU; }
constexpr unsigned cr_aref(unsigned packed) noexcept { return (packed >> 24) & 0x3U; }
}  // namespace comedi

// comedi_range: one input range of a channel.
struct AnalogRange {
  double min = 0.0;
  double max = 0.0;
  unsigned unit = comedi::kUnitVolt;
};

// comedi_cmd without the data pointer; the channel list is held by value.
struct AcquisitionCommand {
  unsigned subdevice = 0;
  unsigned flags = 0;
  unsigned start_src = 0;
  unsigned start_arg = 0;
  unsigned scan_begin_src = 0;
  unsigned scan_begin_arg = 0;
  unsigned convert_src = 0;
  unsigned convert_arg = 0;
  unsigned scan_end_src = 0;
  unsigned scan_end_arg = 0;
  unsigned stop_src = 0;
  unsigned stop_arg = 0;
  std::array<unsigned, kMaxChannels> chanlist{};
  unsigned chanlist_len = 0;
};

class ComediApi {
 public:
  virtual ~ComediApi() = default;

  // comedi_open / comedi_close. One device per instance; open returns 0 or -1.
  virtual int open(const std::string& path) = 0;
  virtual void close() noexcept = 0;

  virtual int find_subdevice_by_type(int type, unsigned start_subdevice) = 0;
  virtual int get_read_subdevice() = 0;
  virtual int set_read_subdevice(unsigned subdevice) = 0;
  virtual int get_subdevice_flags(unsigned subdevice) = 0;
  virtual int get_n_channels(unsigned subdevice) = 0;
  virtual int get_n_ranges(unsigned subdevice, unsigned channel) = 0;
  virtual int get_range(unsigned subdevice, unsigned channel, unsigned range, AnalogRange& out) = 0;
  // 0 on failure.
  virtual std::uint32_t get_maxdata(unsigned subdevice, unsigned channel) = 0;

  // comedi_apply_calibration with the default calibration file.
  virtual int apply_calibration(unsigned subdevice, unsigned channel, unsigned range, unsigned aref) = 0;
  // comedi_get_softcal_converter (from the default calibration file) for soft-calibrated subdevices,
  // comedi_get_hardcal_converter otherwise; the code-to-volts direction. Returns 0 and fills out and kind.
  enum class ConverterKind : std::uint8_t { hardware, software };
  virtual int get_converter(unsigned subdevice, unsigned channel, unsigned range, ConversionPolynomial& out,
                            ConverterKind& kind) = 0;

  virtual int get_cmd_generic_timed(unsigned subdevice, AcquisitionCommand& cmd, unsigned chanlist_len,
                                    unsigned scan_period_ns) = 0;
  // comedi_command_test: 0 valid, 1-5 the stage that adjusted cmd, -1 error.
  virtual int command_test(AcquisitionCommand& cmd) = 0;
  virtual int command(AcquisitionCommand& cmd) = 0;
  virtual int cancel(unsigned subdevice) noexcept = 0;

  // The hot path. poll() on the device's file descriptor: 1 readable, 0 timeout, -1 error.
  virtual int wait_readable(int timeout_ms) noexcept = 0;
  // read() on the device's file descriptor: bytes read, 0 when the command ended, -1 error.
  virtual long read(void* buffer, std::size_t bytes) noexcept = 0;

  // Error number of the last failed call.
  virtual int error() const noexcept = 0;
  // Text for an error number (comedi_strerror).
  virtual std::string error_text(int error_number) const = 0;
};

}  // namespace cellguard::daq
