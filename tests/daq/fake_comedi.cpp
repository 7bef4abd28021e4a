#include "fake_comedi.hpp"

#include <algorithm>
#include <cstring>

namespace cellguard::daq::test {

std::vector<AnalogRange> pci6071e_ranges() {
  return {{-10, 10}, {-5, 5}, {-2.5, 2.5}, {-1, 1}, {-0.5, 0.5}, {-0.25, 0.25}, {-0.1, 0.1}, {-0.05, 0.05},
          {0, 20},   {0, 10}, {0, 5},      {0, 2},  {0, 1},      {0, 0.5},      {0, 0.2},    {0, 0.1}};
}

std::vector<std::byte> scan_bytes(const std::vector<std::vector<std::uint16_t>>& scans) {
  std::vector<std::byte> out;
  for (const auto& scan : scans) {
    for (const std::uint16_t v : scan) {
      std::byte b[2];
      std::memcpy(b, &v, 2);
      out.insert(out.end(), b, b + 2);
    }
  }
  return out;
}

std::vector<std::byte> scan_bytes_32(const std::vector<std::vector<std::uint32_t>>& scans) {
  std::vector<std::byte> out;
  for (const auto& scan : scans) {
    for (const std::uint32_t v : scan) {
      std::byte b[4];
      std::memcpy(b, &v, 4);
      out.insert(out.end(), b, b + 4);
    }
  }
  return out;
}

std::vector<std::uint16_t> ramp_scan(std::size_t channels, std::uint16_t base) {
  std::vector<std::uint16_t> scan(channels);
  for (std::size_t i = 0; i < channels; ++i) {
    scan[i] = static_cast<std::uint16_t>(base + i);
  }
  return scan;
}

FakeComedi::FakeComedi(FakeClock* clock) : clock_(clock) {
  commands.reserve(1024);
  calibrations_applied.reserve(64);
}

int FakeComedi::open(const std::string& path) {
  ++opens;
  opened_path = path;
  if (board.open_errno != 0) {
    return failed(board.open_errno);
  }
  open_ = true;
  return 0;
}

void FakeComedi::close() noexcept {
  if (open_) {
    ++closes;
    if (tally != nullptr) {
      ++tally->closes;
    }
    open_ = false;
  }
}

int FakeComedi::find_subdevice_by_type(int type, unsigned start_subdevice) {
  for (std::size_t s = start_subdevice; s < board.subdevice_types.size(); ++s) {
    if (board.subdevice_types[s] == type) {
      return static_cast<int>(s);
    }
  }
  return failed(ENODEV);
}

int FakeComedi::set_read_subdevice(unsigned subdevice) {
  if (board.set_read_subdevice_result < 0) {
    return failed(EINVAL);
  }
  read_subdevice_set = subdevice;
  board.read_subdevice = static_cast<int>(subdevice);
  return 0;
}

int FakeComedi::get_subdevice_flags(unsigned subdevice) {
  if (subdevice >= board.subdevice_types.size()) {
    return failed(EINVAL);
  }
  return board.subdevice_types[subdevice] == comedi::kSubdeviceAnalogInput ? static_cast<int>(board.ai_flags)
                                                                           : 0;
}

int FakeComedi::get_n_channels(unsigned /*subdevice*/) { return board.n_channels; }

int FakeComedi::get_n_ranges(unsigned /*subdevice*/, unsigned /*channel*/) {
  return board.ranges.empty() ? failed(EINVAL) : static_cast<int>(board.ranges.size());
}

int FakeComedi::get_range(unsigned /*subdevice*/, unsigned /*channel*/, unsigned range, AnalogRange& out) {
  if (range >= board.ranges.size()) {
    return failed(EINVAL);
  }
  out = board.ranges[range];
  return 0;
}

std::uint32_t FakeComedi::get_maxdata(unsigned /*subdevice*/, unsigned /*channel*/) { return board.maxdata; }

int FakeComedi::apply_calibration(unsigned /*subdevice*/, unsigned channel, unsigned range, unsigned aref) {
  calibrations_applied.push_back(comedi::cr_pack(channel, range, aref));
  return 0;
}

int FakeComedi::get_converter(unsigned /*subdevice*/, unsigned /*channel*/, unsigned /*range*/,
                              ConversionPolynomial& out, ConverterKind& kind) {
  if (!board.has_converter) {
    return failed(ENOENT);
  }
  out = board.converter;
  kind = board.converter_kind;
  return 0;
}

// As comedilib: a timed scan of all channels, converted back to back as fast as the board allows.
int FakeComedi::get_cmd_generic_timed(unsigned subdevice, AcquisitionCommand& cmd, unsigned chanlist_len,
                                      unsigned scan_period_ns) {
  cmd = AcquisitionCommand{};
  cmd.subdevice = subdevice;
  cmd.start_src = comedi::kTrigNow;
  cmd.scan_begin_src = comedi::kTrigTimer;
  cmd.scan_begin_arg = scan_period_ns;
  cmd.convert_src = comedi::kTrigTimer;
  cmd.convert_arg = 800;  // 1.25 MS/s
  cmd.scan_end_src = comedi::kTrigCount;
  cmd.scan_end_arg = chanlist_len;
  cmd.stop_src = comedi::kTrigCount;
  cmd.stop_arg = 2;
  cmd.chanlist_len = chanlist_len;
  return 0;
}

int FakeComedi::command_test(AcquisitionCommand& cmd) {
  ++command_tests;
  return board.command_test ? board.command_test(cmd) : 0;
}

int FakeComedi::command(AcquisitionCommand& cmd) {
  const std::size_t call = commands.size();
  commands.push_back(cmd);
  if (call < board.command_errnos.size() && board.command_errnos[call] < 0) {
    return failed(-board.command_errnos[call]);
  }
  // A new command starts at a scan boundary.
  stream_byte_ = 0;
  return 0;
}

int FakeComedi::cancel(unsigned /*subdevice*/) noexcept {
  ++cancels;
  if (tally != nullptr) {
    ++tally->cancels;
  }
  return board.cancel_errno != 0 ? failed(board.cancel_errno) : 0;
}

void FakeComedi::apply_clock(const ReadStep& step) noexcept {
  if (step.clock_ns && clock_ != nullptr) {
    clock_->set(*step.clock_ns);
  }
}

int FakeComedi::wait_readable(int /*timeout_ms*/) noexcept {
  if (cursor_ < steps.size()) {
    const ReadStep& step = steps[cursor_];
    if (step.kind == ReadStep::Kind::timeout) {
      ++cursor_;
      return 0;
    }
    if (step.kind == ReadStep::Kind::wait_error) {
      ++cursor_;
      return failed(step.error_number);
    }
    return 1;
  }
  // A finished script is a silent board.
  return stream ? 1 : 0;
}

long FakeComedi::read(void* buffer, std::size_t bytes) noexcept {
  ++reads;
  if (cursor_ >= steps.size()) {
    return stream ? read_stream(buffer, bytes) : failed(EAGAIN);
  }
  const ReadStep& step = steps[cursor_];
  if (step_offset_ == 0) {
    apply_clock(step);
  }
  switch (step.kind) {
    case ReadStep::Kind::data: {
      const std::size_t n = std::min(bytes, step.bytes.size() - step_offset_);
      std::memcpy(buffer, step.bytes.data() + step_offset_, n);
      step_offset_ += n;
      if (step_offset_ == step.bytes.size()) {
        ++cursor_;
        step_offset_ = 0;
      }
      return static_cast<long>(n);
    }
    case ReadStep::Kind::read_error:
      ++cursor_;
      return failed(step.error_number);
    case ReadStep::Kind::end_of_command:
      ++cursor_;
      return 0;
    case ReadStep::Kind::timeout:
    case ReadStep::Kind::wait_error:
      break;
  }
  ++cursor_;
  return failed(EAGAIN);
}

long FakeComedi::read_stream(void* buffer, std::size_t bytes) noexcept {
  ++stream_reads_;
  if (stream_overrun_every != 0 && stream_reads_ % stream_overrun_every == 0) {
    return failed(EPIPE);
  }
  const std::size_t n = std::min(bytes, stream_chunk_bytes);
  auto* out = static_cast<std::byte*>(buffer);
  for (std::size_t i = 0; i < n; ++i, ++stream_byte_) {
    const std::uint16_t sample = stream_sample(stream_byte_ / 2);
    std::byte pair[2];
    std::memcpy(pair, &sample, 2);
    out[i] = pair[stream_byte_ % 2];
  }
  return static_cast<long>(n);
}

std::string FakeComedi::error_text(int error_number) const { return std::strerror(error_number); }

}  // namespace cellguard::daq::test
