#include "drivers/daq/comedi_scan_source.hpp"

#include <algorithm>
#include <cerrno>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "drivers/daq/range_selection.hpp"

namespace cellguard::daq {

namespace {

// comedi_command_test converges in at most a few passes (one per stage it adjusts).
constexpr int kMaxCommandTests = 5;

DaqError open_error(int error_number) {
  switch (error_number) {
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return DaqError::device_missing;
    case EACCES:
    case EPERM:
      return DaqError::permission_denied;
    case EBUSY:
      return DaqError::device_busy;
    default:
      return DaqError::open_failed;
  }
}

DaqError read_error(int error_number) noexcept {
  switch (error_number) {
    case ENODEV:
      return DaqError::device_lost;
    case EIO:
      return DaqError::io_error;
    default:
      return DaqError::read_failed;
  }
}

unsigned aref_flag(Aref aref) {
  switch (aref) {
    case Aref::ground:
      return comedi::kSdfGround;
    case Aref::common:
      return comedi::kSdfCommon;
    case Aref::diff:
      return comedi::kSdfDiff;
  }
  return 0;
}

const char* aref_name(Aref aref) {
  switch (aref) {
    case Aref::ground:
      return "ground";
    case Aref::common:
      return "common";
    case Aref::diff:
      return "diff";
  }
  return "?";
}

}  // namespace

ComediScanSource::ComediScanSource(DaqConfig config, std::unique_ptr<ComediApi> api, MonotonicClock& clock)
    : config_(std::move(config)), api_(std::move(api)), clock_(clock) {}

ComediScanSource::~ComediScanSource() {
  stop();
  if (open_) {
    api_->close();
  }
}

DaqError ComediScanSource::fail(DaqError error, int error_number, std::string detail) {
  error_ = error;
  errno_ = error_number;
  detail_ = std::move(detail);
  return error;
}

DaqError ComediScanSource::fail_fatal(DaqError error, int error_number) noexcept {
  fatal_ = error;
  error_ = error;
  errno_ = error_number;
  // The set-up detail belongs to another failure; clearing keeps the hot path free of allocation.
  detail_.clear();
  return error;
}

DaqError ComediScanSource::open() {
  if (open_) {
    return DaqError::ok;
  }
  if (api_->open(config_.device) < 0) {
    const int e = api_->error();
    return fail(open_error(e), e);
  }
  const DaqError result = prepare();
  if (result != DaqError::ok) {
    api_->close();
    return result;
  }
  open_ = true;
  error_ = DaqError::ok;
  errno_ = 0;
  detail_.clear();
  return DaqError::ok;
}

DaqError ComediScanSource::prepare() {
  const std::size_t n = config_.channels.size();
  // One board: 64 single-ended inputs, or 32 differential pairs (docs/daq.md, "Wiring").
  const std::size_t board_limit = config_.aref == Aref::diff ? kBoardDiffChannels : kBoardChannels;
  if (n == 0 || n > board_limit) {
    return fail(DaqError::invalid_config, 0,
                "channels: " + std::to_string(n) + " given, 1 to " + std::to_string(board_limit) +
                    " allowed" + (config_.aref == Aref::diff ? " wired differentially" : ""));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (config_.channels[i] >= board_limit) {
      return fail(DaqError::invalid_config, 0,
                  "channels[" + std::to_string(i) + "]: channel " + std::to_string(config_.channels[i]) +
                      " is not an input of this wiring (0.." + std::to_string(board_limit - 1) + ")");
    }
  }
  if (config_.scan_time_ns < 0 || config_.scan_time_ns > config_.period_ns) {
    return fail(DaqError::invalid_config, 0,
                "scan_time_ns: " + std::to_string(config_.scan_time_ns) + " is not within the period");
  }
  if (config_.period_ns <= 0 || config_.period_ns > std::numeric_limits<unsigned>::max()) {
    return fail(DaqError::invalid_config, 0, "period_ns: " + std::to_string(config_.period_ns));
  }
  channels_ = static_cast<std::uint8_t>(n);

  // Subdevice: the configured one must be an analog input; otherwise the first analog input.
  const unsigned search_from = config_.subdevice < 0 ? 0U : static_cast<unsigned>(config_.subdevice);
  const int found = api_->find_subdevice_by_type(comedi::kSubdeviceAnalogInput, search_from);
  if (found < 0 || (config_.subdevice >= 0 && found != config_.subdevice)) {
    return fail(DaqError::no_analog_input, found < 0 ? api_->error() : 0,
                config_.subdevice < 0 ? std::string{}
                                      : "subdevice " + std::to_string(config_.subdevice) + " is not one");
  }
  subdevice_ = static_cast<unsigned>(found);

  const int flags = api_->get_subdevice_flags(subdevice_);
  if (flags < 0) {
    return fail(DaqError::open_failed, api_->error(), "subdevice flags");
  }
  const auto sdf = static_cast<unsigned>(flags);
  if ((sdf & comedi::kSdfCmdRead) == 0) {
    return fail(DaqError::no_command_support, 0, "subdevice " + std::to_string(subdevice_));
  }
  if ((sdf & aref_flag(config_.aref)) == 0) {
    return fail(DaqError::invalid_config, 0,
                std::string("aref: ") + aref_name(config_.aref) + " not supported by subdevice " +
                    std::to_string(subdevice_));
  }
  const std::size_t sample_bytes = (sdf & comedi::kSdfLsampl) != 0 ? 4 : 2;

  const int board_channels = api_->get_n_channels(subdevice_);
  if (board_channels < 0) {
    return fail(DaqError::open_failed, api_->error(), "number of channels");
  }
  Calibration weakest = Calibration::software;
  const auto aref = static_cast<unsigned>(config_.aref);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned channel = config_.channels[i];
    if (channel >= static_cast<unsigned>(board_channels)) {
      return fail(DaqError::invalid_config, 0,
                  "channels[" + std::to_string(i) + "]: channel " + std::to_string(channel) +
                      " does not exist (the subdevice has " + std::to_string(board_channels) + ")");
    }
    const int n_ranges = api_->get_n_ranges(subdevice_, channel);
    if (n_ranges <= 0) {
      return fail(DaqError::open_failed, api_->error(), "ranges of channel " + std::to_string(channel));
    }
    std::vector<AnalogRange> ranges(static_cast<std::size_t>(n_ranges));
    for (unsigned r = 0; r < ranges.size(); ++r) {
      if (api_->get_range(subdevice_, channel, r, ranges[r]) < 0) {
        return fail(DaqError::open_failed, api_->error(), "range " + std::to_string(r));
      }
    }
    std::optional<unsigned> range;
    if (config_.range_policy == RangePolicy::fixed_index) {
      if (config_.range_index < ranges.size() && ranges[config_.range_index].unit == comedi::kUnitVolt) {
        range = config_.range_index;
      }
    } else {
      range = smallest_covering_range(ranges, config_.range_min_v, config_.range_max_v);
    }
    if (!range) {
      return fail(DaqError::no_matching_range, 0,
                  config_.range_policy == RangePolicy::fixed_index
                      ? "range_index " + std::to_string(config_.range_index) +
                            " is not a volt range of channel " + std::to_string(channel)
                      : "channel " + std::to_string(channel) + " has no range containing [" +
                            std::to_string(config_.range_min_v) + ", " + std::to_string(config_.range_max_v) +
                            "] V");
    }
    ranges_[i] = *range;
    maxdata_[i] = api_->get_maxdata(subdevice_, channel);
    if (maxdata_[i] == 0) {
      return fail(DaqError::open_failed, api_->error(), "maxdata of channel " + std::to_string(channel));
    }
    const AnalogRange& selected = ranges[*range];
    if (i == 0) {
      info_.maxdata = maxdata_[0];
      info_.range_min_v = selected.min;
      info_.range_max_v = selected.max;
    }

    // Calibrated converter when there is one; a board without a calibration file still works, uncalibrated.
    Calibration calibration = Calibration::linear;
    converters_[i] = linear_polynomial(selected.min, selected.max, maxdata_[i]);
    if (config_.use_calibration) {
      // Loads the board's caldacs for this range (hardware-calibrated boards); failure only means no file.
      api_->apply_calibration(subdevice_, channel, *range, aref);
      ConversionPolynomial polynomial;
      ComediApi::ConverterKind kind = ComediApi::ConverterKind::hardware;
      if (api_->get_converter(subdevice_, channel, *range, polynomial, kind) == 0) {
        converters_[i] = polynomial;
        calibration =
            kind == ComediApi::ConverterKind::software ? Calibration::software : Calibration::hardware;
      }
    }
    weakest = std::min(weakest, calibration);
  }

  // Command: hardware-timed scans, forever, one wake-up per scan.
  AcquisitionCommand cmd{};
  cmd.subdevice = subdevice_;
  if (api_->get_cmd_generic_timed(subdevice_, cmd, channels_, static_cast<unsigned>(config_.period_ns)) < 0) {
    return fail(DaqError::command_rejected, api_->error(), "no generic timed command");
  }
  AcquisitionCommand wanted = cmd;
  wanted.subdevice = subdevice_;
  wanted.flags |= comedi::kWakeEos;
  wanted.scan_end_src = comedi::kTrigCount;
  wanted.scan_end_arg = channels_;
  wanted.stop_src = comedi::kTrigNone;
  wanted.stop_arg = 0;
  if (config_.scan_time_ns > 0 && wanted.convert_src == comedi::kTrigTimer) {
    wanted.convert_arg = static_cast<unsigned>(config_.scan_time_ns / static_cast<std::int64_t>(n));
  }
  wanted.chanlist = {};
  for (std::size_t i = 0; i < n; ++i) {
    wanted.chanlist[i] = comedi::cr_pack(config_.channels[i], ranges_[i], aref);
  }
  wanted.chanlist_len = channels_;

  cmd = wanted;
  int test = 0;
  for (int pass = 0; pass < kMaxCommandTests; ++pass) {
    test = api_->command_test(cmd);
    if (test <= 0) {
      break;
    }
  }
  if (test < 0) {
    const int e = api_->error();
    return fail(e == EBUSY ? DaqError::device_busy : DaqError::command_rejected, e, "comedi_command_test");
  }
  if (test > 0) {
    return fail(DaqError::command_rejected, 0,
                "comedi_command_test still adjusts stage " + std::to_string(test) + " after " +
                    std::to_string(kMaxCommandTests) + " passes");
  }
  // The board may have adjusted what it could not do; only the scan clock may differ in what it proves.
  if (cmd.scan_begin_src != comedi::kTrigTimer || cmd.scan_begin_arg != wanted.scan_begin_arg) {
    return fail(DaqError::period_not_exact, 0,
                "configured " + std::to_string(config_.period_ns) + " ns, the board offers " +
                    (cmd.scan_begin_src == comedi::kTrigTimer ? std::to_string(cmd.scan_begin_arg) + " ns"
                                                              : std::string("no scan timer")));
  }
  if ((cmd.flags & comedi::kWakeEos) == 0 || cmd.stop_src != comedi::kTrigNone ||
      cmd.scan_end_arg != channels_ || cmd.chanlist_len != channels_ ||
      !std::equal(wanted.chanlist.begin(), wanted.chanlist.begin() + n, cmd.chanlist.begin())) {
    return fail(DaqError::command_rejected, 0,
                "the board changed the wake-up flag, stop condition or channel list");
  }
  // The board may have spaced the conversions wider than asked: then its scan does not fit the time given.
  if (config_.scan_time_ns > 0 && cmd.convert_src == comedi::kTrigTimer &&
      static_cast<std::int64_t>(cmd.convert_arg) * static_cast<std::int64_t>(n) > config_.scan_time_ns) {
    return fail(
        DaqError::command_rejected, 0,
        "scan_time: the board converts " + std::to_string(n) + " channels " +
            std::to_string(cmd.convert_arg) + " ns apart, " +
            std::to_string(static_cast<std::int64_t>(cmd.convert_arg) * static_cast<std::int64_t>(n)) +
            " ns per scan, more than the " + std::to_string(config_.scan_time_ns) + " ns given");
  }
  command_ = cmd;

  // read() on the device reads the read subdevice; make it ours (Linux >= 3.19 allows switching).
  if (api_->get_read_subdevice() != static_cast<int>(subdevice_) &&
      api_->set_read_subdevice(subdevice_) < 0) {
    return fail(DaqError::no_command_support, api_->error(),
                "subdevice " + std::to_string(subdevice_) + " is not the read subdevice");
  }

  assembler_.configure(channels_, sample_bytes);
  lag_.configure(config_.period_ns, config_.late_threshold_ns);
  const std::int64_t timeout_ns = std::max(1, config_.read_timeout_periods) * config_.period_ns;
  timeout_ms_ = static_cast<int>(std::max<std::int64_t>(1, (timeout_ns + 999'999) / 1'000'000));
  info_.channel_count = channels_;
  info_.period_ns = config_.period_ns;
  info_.has_counts = true;
  info_.has_volts = true;
  info_.calibration = weakest;
  return DaqError::ok;
}

DaqError ComediScanSource::start() {
  const DaqError opened = open();
  if (opened != DaqError::ok) {
    return opened;
  }
  stop();
  AcquisitionCommand cmd = command_;
  // Taken before the command: scan 0 cannot begin earlier, so ages computed from timestamps err on the
  // old side.
  const std::int64_t start_ns = clock_.now_ns();
  if (api_->command(cmd) < 0) {
    const int e = api_->error();
    return fail(e == EBUSY ? DaqError::device_busy : DaqError::command_failed, e, "comedi_command");
  }
  running_ = true;
  fatal_ = DaqError::ok;
  error_ = DaqError::ok;
  errno_ = 0;
  detail_.clear();
  next_scan_ = 0;
  segment_first_scan_ = 0;
  segment_start_ns_ = start_ns;
  settle_remaining_ = 0;
  pending_lost_ = false;
  pending_recovery_ = false;
  assembler_.clear();
  lag_.reset();
  return DaqError::ok;
}

void ComediScanSource::stop() noexcept {
  if (running_ && fatal_ == DaqError::ok) {
    api_->cancel(subdevice_);
  }
  running_ = false;
  fatal_ = DaqError::ok;
}

std::int64_t ComediScanSource::timestamp_of(std::uint64_t scan_number) const noexcept {
  return scan_timestamp_ns(segment_start_ns_, segment_first_scan_, scan_number, config_.period_ns);
}

DaqError ComediScanSource::read_scan(Scan& out) noexcept {
  if (fatal_ != DaqError::ok) {
    return fatal_;
  }
  if (!running_) {
    return DaqError::not_running;
  }
  for (;;) {
    while (assembler_.has_scan()) {
      assembler_.pop_scan(samples_);
      if (settle_remaining_ > 0) {
        // Inputs settling after a re-arm: the slot is numbered but not handed out.
        --settle_remaining_;
        ++next_scan_;
        ++counters_.scans_discarded;
        pending_lost_ = true;
        continue;
      }
      deliver(out);
      return DaqError::ok;
    }

    const int ready = api_->wait_readable(timeout_ms_);
    if (ready == 0) {
      ++counters_.timeouts;
      return DaqError::timeout;
    }
    if (ready < 0) {
      const int e = api_->error();
      if (e == EINTR) {
        ++counters_.interrupted;
        continue;
      }
      return fail_fatal(read_error(e), e);
    }

    const std::span<std::byte> room = assembler_.writable();
    const long n = api_->read(room.data(), room.size());
    if (n > 0) {
      assembler_.commit(static_cast<std::size_t>(n));
      if (assembler_.has_partial_scan()) {
        ++counters_.partial_reads;
      }
      continue;
    }
    if (n == 0) {
      // End of file: the command stopped although it runs forever (stop_src TRIG_NONE).
      return recover(out, true);
    }
    const int e = api_->error();
    if (e == EINTR) {
      ++counters_.interrupted;
      continue;
    }
    if (e == EAGAIN) {
      continue;
    }
    if (e == EPIPE) {
      // Buffer or FIFO overflow: the driver ended the command after the data before it was read.
      return recover(out, false);
    }
    return fail_fatal(read_error(e), e);
  }
}

void ComediScanSource::deliver(Scan& out) noexcept {
  const std::uint64_t number = next_scan_++;
  out.scan_number = number;
  out.timestamp_ns = timestamp_of(number);
  out.channel_count = channels_;
  for (std::size_t i = 0; i < channels_; ++i) {
    const std::uint32_t code = samples_[i];
    out.counts[i] = static_cast<std::uint16_t>(std::min<std::uint32_t>(code, 0xffffU));
    out.volts[i] = to_physical(code, converters_[i]);
  }
  for (std::size_t i = channels_; i < kMaxChannels; ++i) {
    out.counts[i] = 0;
    out.volts[i] = std::numeric_limits<double>::quiet_NaN();
  }
  out.valid = true;
  out.lost_before = pending_lost_;
  out.overrun_recovery = pending_recovery_;
  pending_lost_ = false;
  pending_recovery_ = false;
  out.read_time_ns = clock_.now_ns();
  out.late = lag_.late(out.read_time_ns - out.timestamp_ns);
  if (out.late) {
    ++counters_.late_scans;
  }
  ++counters_.scans_delivered;
}

DaqError ComediScanSource::recover(Scan& out, bool command_ended) noexcept {
  if (command_ended) {
    ++counters_.unexpected_stops;
  } else {
    ++counters_.overruns;
  }
  // The placeholder takes the next slot, so the consumer sees the fault at once and in order.
  const std::uint64_t placeholder = next_scan_++;
  out.make_placeholder(placeholder, timestamp_of(placeholder), channels_);
  out.lost_before = true;
  out.overrun_recovery = true;

  if (api_->cancel(subdevice_) < 0) {
    const int e = api_->error();
    if (e == ENODEV || e == EIO) {
      return fail_fatal(read_error(e), e);
    }
  }
  // A partial scan of the ended command must not be completed by the new command's data.
  assembler_.clear();

  AcquisitionCommand cmd = command_;
  const std::int64_t rearm_ns = clock_.now_ns();
  if (api_->command(cmd) < 0) {
    const int e = api_->error();
    return fail_fatal(e == ENODEV || e == EIO ? read_error(e) : DaqError::rearm_failed, e);
  }
  // Number the new command's scan 0 by the old segment's clock, so that the gap in numbers is the estimate
  // of the scans lost; never reuse a number.
  const std::int64_t elapsed_ns = rearm_ns - segment_start_ns_;
  const std::int64_t elapsed_scans =
      elapsed_ns <= 0 ? 0 : (elapsed_ns + config_.period_ns - 1) / config_.period_ns;
  const std::uint64_t first =
      std::max(next_scan_, segment_first_scan_ + static_cast<std::uint64_t>(elapsed_scans));
  counters_.scans_lost += first - placeholder;
  segment_first_scan_ = first;
  segment_start_ns_ = rearm_ns;
  next_scan_ = first;
  settle_remaining_ = config_.settle_scans_after_rearm;
  pending_lost_ = true;
  pending_recovery_ = true;
  lag_.reset();

  out.read_time_ns = clock_.now_ns();
  ++counters_.scans_delivered;
  return DaqError::ok;
}

std::string ComediScanSource::error_message() const {
  if (error_ == DaqError::ok) {
    return {};
  }
  const std::string& device = config_.device;
  const std::string reason = errno_ != 0 ? api_->error_text(errno_) : std::string(message(error_));
  switch (error_) {
    case DaqError::device_missing:
      return "cannot open " + device + ": " + reason +
             "; no DAQ board? use `daq: {source: simulated}` for the simulated cell";
    case DaqError::permission_denied:
      return "cannot open " + device + ": " + reason +
             "; the daemon's user needs access to the device (see the udev rule in systemd/)";
    case DaqError::device_busy:
      return device + ": " + std::string(message(error_)) + (detail_.empty() ? "" : " (" + detail_ + ")");
    default:
      break;
  }
  std::string text = device + ": " + std::string(message(error_));
  if (!detail_.empty()) {
    text += ": " + detail_;
  }
  if (errno_ != 0) {
    text += ": " + reason;
  }
  if (is_fatal(error_)) {
    text += "; acquisition stopped";
  }
  return text;
}

}  // namespace cellguard::daq
