#pragma once
// In-process stand-in for comedilib and an NI PCI-6071E: a board description (subdevices, flags, ranges,
// converter) and a script of what poll()/read() return, step by step: data chunks (any size, so reads can
// end anywhere in a scan), EPIPE overruns, ENODEV, EIO, EINTR, end of command, timeouts. Optionally an
// endless stream of generated scans that never allocates, for the allocation test and the benchmark.

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "drivers/daq/comedi_api.hpp"
#include "fake_clock.hpp"

namespace cellguard::daq::test {

// The PCI-6071E's AI ranges by index (from the board reference).
std::vector<AnalogRange> pci6071e_ranges();

// Bytes of consecutive 16-bit scans, in host order as the kernel writes them.
std::vector<std::byte> scan_bytes(const std::vector<std::vector<std::uint16_t>>& scans);
std::vector<std::byte> scan_bytes_32(const std::vector<std::vector<std::uint32_t>>& scans);

// A scan of `channels` codes: base + channel.
std::vector<std::uint16_t> ramp_scan(std::size_t channels, std::uint16_t base);

struct ReadStep {
  enum class Kind : std::uint8_t { data, read_error, end_of_command, timeout, wait_error };
  Kind kind = Kind::data;
  std::vector<std::byte> bytes;
  int error_number = 0;
  // When set, the fake clock jumps to this time as the step is consumed.
  std::optional<std::int64_t> clock_ns;

  static ReadStep data(std::vector<std::byte> b, std::optional<std::int64_t> at = std::nullopt) {
    return {Kind::data, std::move(b), 0, at};
  }
  static ReadStep error(int e, std::optional<std::int64_t> at = std::nullopt) {
    return {Kind::read_error, {}, e, at};
  }
  static ReadStep end(std::optional<std::int64_t> at = std::nullopt) {
    return {Kind::end_of_command, {}, 0, at};
  }
  static ReadStep timeout() { return {Kind::timeout, {}, 0, std::nullopt}; }
  static ReadStep wait_error(int e) { return {Kind::wait_error, {}, e, std::nullopt}; }
};

class FakeComedi final : public ComediApi {
 public:
  struct Board {
    int open_errno = 0;  // non-zero: comedi_open fails with it (ENOENT: no device node)
    std::vector<int> subdevice_types{comedi::kSubdeviceAnalogInput, 2, 5};  // AI, AO, DIO
    unsigned ai_flags = comedi::kSdfCmdRead | comedi::kSdfGround | comedi::kSdfCommon | comedi::kSdfDiff;
    int n_channels = 64;
    std::vector<AnalogRange> ranges = pci6071e_ranges();
    std::uint32_t maxdata = 4095;
    int read_subdevice = 0;
    int set_read_subdevice_result = 0;
    bool has_converter = true;
    ConversionPolynomial converter = linear_polynomial(0.0, 5.0, 4095);
    ConverterKind converter_kind = ConverterKind::hardware;
    // comedi_command_test: returns the stage it adjusted (0 = valid). Default: accepts as is.
    std::function<int(AcquisitionCommand&)> command_test;
    // comedi_command results by call (start is call 0, re-arms follow); missing entries succeed. A negative
    // entry fails with errno = -entry.
    std::vector<int> command_errnos;
    int cancel_errno = 0;
  };

  explicit FakeComedi(FakeClock* clock = nullptr);

  Board board;
  std::vector<ReadStep> steps;

  // Endless generated 16-bit samples once the steps are used up: sample k since the last comedi_command is
  // (k * 7 + 3) % 4096. stream_chunk_bytes bounds every read (partial reads when not a multiple
  // of the scan size); every stream_overrun_every-th read fails with EPIPE (0: never).
  bool stream = false;
  std::size_t stream_chunk_bytes = 40;
  std::size_t stream_overrun_every = 0;
  static std::uint16_t stream_sample(std::uint64_t index) {
    return static_cast<std::uint16_t>((index * 7 + 3) % 4096);
  }

  // What the source did.
  int opens = 0;
  int closes = 0;
  int cancels = 0;
  int reads = 0;
  int command_tests = 0;
  std::string opened_path;
  std::vector<AcquisitionCommand> commands;    // every comedi_command, in order (reserved: no allocation)
  std::vector<unsigned> calibrations_applied;  // CR_PACK(channel, range, aref) per apply_calibration
  std::optional<unsigned> read_subdevice_set;
  // Counts that outlive the fake (the source owns and destroys it).
  struct Tally {
    int cancels = 0;
    int closes = 0;
  };
  Tally* tally = nullptr;

  std::size_t steps_left() const { return steps.size() - cursor_; }

  int open(const std::string& path) override;
  void close() noexcept override;
  int find_subdevice_by_type(int type, unsigned start_subdevice) override;
  int get_read_subdevice() override { return board.read_subdevice; }
  int set_read_subdevice(unsigned subdevice) override;
  int get_subdevice_flags(unsigned subdevice) override;
  int get_n_channels(unsigned subdevice) override;
  int get_n_ranges(unsigned subdevice, unsigned channel) override;
  int get_range(unsigned subdevice, unsigned channel, unsigned range, AnalogRange& out) override;
  std::uint32_t get_maxdata(unsigned subdevice, unsigned channel) override;
  int apply_calibration(unsigned subdevice, unsigned channel, unsigned range, unsigned aref) override;
  int get_converter(unsigned subdevice, unsigned channel, unsigned range, ConversionPolynomial& out,
                    ConverterKind& kind) override;
  int get_cmd_generic_timed(unsigned subdevice, AcquisitionCommand& cmd, unsigned chanlist_len,
                            unsigned scan_period_ns) override;
  int command_test(AcquisitionCommand& cmd) override;
  int command(AcquisitionCommand& cmd) override;
  int cancel(unsigned subdevice) noexcept override;
  int wait_readable(int timeout_ms) noexcept override;
  long read(void* buffer, std::size_t bytes) noexcept override;
  int error() const noexcept override { return error_; }
  std::string error_text(int error_number) const override;

 private:
  int failed(int e) noexcept {
    error_ = e;
    return -1;
  }
  void apply_clock(const ReadStep& step) noexcept;
  long read_stream(void* buffer, std::size_t bytes) noexcept;

  FakeClock* clock_;
  std::size_t cursor_ = 0;
  std::size_t step_offset_ = 0;  // bytes of the current data step already read
  std::uint64_t stream_byte_ = 0;
  std::size_t stream_reads_ = 0;
  int error_ = 0;
  bool open_ = false;
};

}  // namespace cellguard::daq::test
