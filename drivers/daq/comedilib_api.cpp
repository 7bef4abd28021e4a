// The only file that includes comedilib.h.
#include "drivers/daq/comedilib_api.hpp"

#include <comedilib.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

namespace cellguard::daq {

static_assert(comedi::kSubdeviceAnalogInput == COMEDI_SUBD_AI);
static_assert(comedi::kTrigNone == TRIG_NONE && comedi::kTrigNow == TRIG_NOW &&
              comedi::kTrigFollow == TRIG_FOLLOW && comedi::kTrigTimer == TRIG_TIMER &&
              comedi::kTrigCount == TRIG_COUNT && comedi::kTrigExt == TRIG_EXT);
static_assert(comedi::kWakeEos == TRIG_WAKE_EOS);
static_assert(comedi::kSdfCmdRead == SDF_CMD_READ && comedi::kSdfSoftCalibrated == SDF_SOFT_CALIBRATED &&
              comedi::kSdfGround == SDF_GROUND && comedi::kSdfCommon == SDF_COMMON &&
              comedi::kSdfDiff == SDF_DIFF && comedi::kSdfRunning == SDF_RUNNING &&
              comedi::kSdfLsampl == SDF_LSAMPL);
static_assert(comedi::kUnitVolt == UNIT_volt);
static_assert(comedi::cr_pack(5, 10, AREF_GROUND) == CR_PACK(5, 10, AREF_GROUND) &&
              comedi::cr_pack(63, 15, AREF_DIFF) == CR_PACK(63, 15, AREF_DIFF));
static_assert(ConversionPolynomial{}.coefficients.size() == COMEDI_MAX_NUM_POLYNOMIAL_COEFFICIENTS);

namespace {

class ComedilibApi final : public ComediApi {
 public:
  ~ComedilibApi() override { close(); }

  int open(const std::string& path) override {
    close();
    device_ = comedi_open(path.c_str());
    if (device_ == nullptr) {
      return comedi_failed();
    }
    fd_ = comedi_fileno(device_);
    return 0;
  }

  void close() noexcept override {
    if (calibration_ != nullptr) {
      comedi_cleanup_calibration(calibration_);
      calibration_ = nullptr;
    }
    if (device_ != nullptr) {
      comedi_close(device_);
      device_ = nullptr;
      fd_ = -1;
    }
  }

  int find_subdevice_by_type(int type, unsigned start_subdevice) override {
    return checked(comedi_find_subdevice_by_type(device_, type, start_subdevice));
  }
  int get_read_subdevice() override { return checked(comedi_get_read_subdevice(device_)); }
  int set_read_subdevice(unsigned subdevice) override {
    return checked(comedi_set_read_subdevice(device_, subdevice));
  }
  int get_subdevice_flags(unsigned subdevice) override {
    return checked(comedi_get_subdevice_flags(device_, subdevice));
  }
  int get_n_channels(unsigned subdevice) override {
    return checked(comedi_get_n_channels(device_, subdevice));
  }
  int get_n_ranges(unsigned subdevice, unsigned channel) override {
    return checked(comedi_get_n_ranges(device_, subdevice, channel));
  }

  int get_range(unsigned subdevice, unsigned channel, unsigned range, AnalogRange& out) override {
    const comedi_range* r = comedi_get_range(device_, subdevice, channel, range);
    if (r == nullptr) {
      return comedi_failed();
    }
    out = AnalogRange{r->min, r->max, r->unit};
    return 0;
  }

  std::uint32_t get_maxdata(unsigned subdevice, unsigned channel) override {
    const lsampl_t maxdata = comedi_get_maxdata(device_, subdevice, channel);
    if (maxdata == 0) {
      error_ = comedi_errno();
    }
    return maxdata;
  }

  int apply_calibration(unsigned subdevice, unsigned channel, unsigned range, unsigned aref) override {
    // nullptr: the default calibration file written by comedi_calibrate.
    return checked(comedi_apply_calibration(device_, subdevice, channel, range, aref, nullptr));
  }

  int get_converter(unsigned subdevice, unsigned channel, unsigned range, ConversionPolynomial& out,
                    ConverterKind& kind) override {
    const int flags = comedi_get_subdevice_flags(device_, subdevice);
    if (flags < 0) {
      return comedi_failed();
    }
    comedi_polynomial_t polynomial{};
    if ((static_cast<unsigned>(flags) & SDF_SOFT_CALIBRATED) != 0) {
      if (calibration_ == nullptr && load_calibration() < 0) {
        return -1;
      }
      if (comedi_get_softcal_converter(subdevice, channel, range, COMEDI_TO_PHYSICAL, calibration_,
                                       &polynomial) < 0) {
        return comedi_failed();
      }
      kind = ConverterKind::software;
    } else {
      if (comedi_get_hardcal_converter(device_, subdevice, channel, range, COMEDI_TO_PHYSICAL, &polynomial) <
          0) {
        return comedi_failed();
      }
      kind = ConverterKind::hardware;
    }
    std::copy(std::begin(polynomial.coefficients), std::end(polynomial.coefficients),
              out.coefficients.begin());
    out.expansion_origin = polynomial.expansion_origin;
    out.order = polynomial.order;
    return 0;
  }

  int get_cmd_generic_timed(unsigned subdevice, AcquisitionCommand& cmd, unsigned chanlist_len,
                            unsigned scan_period_ns) override {
    comedi_cmd c = to_comedi(cmd);
    const int r = comedi_get_cmd_generic_timed(device_, subdevice, &c, chanlist_len, scan_period_ns);
    if (r < 0) {
      return comedi_failed();
    }
    from_comedi(c, cmd);
    return r;
  }

  int command_test(AcquisitionCommand& cmd) override {
    comedi_cmd c = to_comedi(cmd);
    const int r = comedi_command_test(device_, &c);
    if (r < 0) {
      return comedi_failed();
    }
    from_comedi(c, cmd);
    return r;
  }

  int command(AcquisitionCommand& cmd) override {
    comedi_cmd c = to_comedi(cmd);
    return checked(comedi_command(device_, &c));
  }

  int cancel(unsigned subdevice) noexcept override { return checked(comedi_cancel(device_, subdevice)); }

  int wait_readable(int timeout_ms) noexcept override {
    pollfd pfd{};
    pfd.fd = fd_;
    pfd.events = POLLIN;
    const int r = ::poll(&pfd, 1, timeout_ms);
    if (r < 0) {
      error_ = errno;
      return -1;
    }
    // POLLERR / POLLHUP count as readable: the read that follows reports what happened (EPIPE, ENODEV).
    return r == 0 ? 0 : 1;
  }

  long read(void* buffer, std::size_t bytes) noexcept override {
    const ssize_t n = ::read(fd_, buffer, bytes);
    if (n < 0) {
      error_ = errno;
    }
    return static_cast<long>(n);
  }

  int error() const noexcept override { return error_; }
  std::string error_text(int error_number) const override { return comedi_strerror(error_number); }

 private:
  int comedi_failed() noexcept {
    error_ = comedi_errno();
    return -1;
  }
  int checked(int result) noexcept { return result < 0 ? comedi_failed() : result; }

  int load_calibration() {
    char* path = comedi_get_default_calibration_path(device_);
    if (path == nullptr) {
      return comedi_failed();
    }
    calibration_ = comedi_parse_calibration_file(path);
    std::free(path);
    return calibration_ == nullptr ? comedi_failed() : 0;
  }

  comedi_cmd to_comedi(AcquisitionCommand& cmd) noexcept {
    comedi_cmd c{};
    c.subdev = cmd.subdevice;
    c.flags = cmd.flags;
    c.start_src = cmd.start_src;
    c.start_arg = cmd.start_arg;
    c.scan_begin_src = cmd.scan_begin_src;
    c.scan_begin_arg = cmd.scan_begin_arg;
    c.convert_src = cmd.convert_src;
    c.convert_arg = cmd.convert_arg;
    c.scan_end_src = cmd.scan_end_src;
    c.scan_end_arg = cmd.scan_end_arg;
    c.stop_src = cmd.stop_src;
    c.stop_arg = cmd.stop_arg;
    c.chanlist = cmd.chanlist.data();
    c.chanlist_len = std::min<unsigned>(cmd.chanlist_len, kMaxChannels);
    return c;
  }

  static void from_comedi(const comedi_cmd& c, AcquisitionCommand& cmd) noexcept {
    cmd.subdevice = c.subdev;
    cmd.flags = c.flags;
    cmd.start_src = c.start_src;
    cmd.start_arg = c.start_arg;
    cmd.scan_begin_src = c.scan_begin_src;
    cmd.scan_begin_arg = c.scan_begin_arg;
    cmd.convert_src = c.convert_src;
    cmd.convert_arg = c.convert_arg;
    cmd.scan_end_src = c.scan_end_src;
    cmd.scan_end_arg = c.scan_end_arg;
    cmd.stop_src = c.stop_src;
    cmd.stop_arg = c.stop_arg;
    cmd.chanlist_len = std::min<unsigned>(c.chanlist_len, kMaxChannels);
  }

  comedi_t* device_ = nullptr;
  int fd_ = -1;
  comedi_calibration_t* calibration_ = nullptr;
  int error_ = 0;
};

}  // namespace

std::unique_ptr<ComediApi> make_comedilib_api() { return std::make_unique<ComedilibApi>(); }

}  // namespace cellguard::daq
