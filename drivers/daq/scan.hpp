#pragma once
// One scan: a sample of every configured channel, taken together at one tick of the acquisition clock.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace cellguard::daq {

// Compile-time bound on the channels of a scan, so that a scan is a fixed-size value (the cell uses 20): two
// boards of kBoardChannels, their channels side by side (MultiBoardScanSource).
inline constexpr std::size_t kMaxChannels = 128;
// Analog inputs of one PCI-6071E: 64 single-ended (AREF_GROUND, AREF_COMMON), 32 differential (AREF_DIFF).
inline constexpr std::size_t kBoardChannels = 64;
inline constexpr std::size_t kBoardDiffChannels = 32;

struct Scan {
  // Counts scans from the start of acquisition (scan 0), also across overrun recoveries: a gap in the numbers
  // is a gap in the data.
  std::uint64_t scan_number = 0;
  // CLOCK_MONOTONIC time at which the scan began, derived from the scan number (see scan_timestamp_ns), not
  // from when it was read.
  std::int64_t timestamp_ns = 0;
  // CLOCK_MONOTONIC time at which read_scan handed the scan over; read_time_ns - timestamp_ns is its latency.
  std::int64_t read_time_ns = 0;

  std::uint8_t channel_count = 0;
  // The data is real and trustworthy. False for a placeholder (an overrun; the simulated source without a
  // joint state): counts are then 0 and volts NaN, and the consumer must treat every channel as faulty
  // (never as "nothing detected").
  bool valid = false;
  // One or more scans before this one were lost (overrun, discarded settling scans).
  bool lost_before = false;
  // This scan belongs to an overrun recovery: the placeholder itself, or the first scan after the re-arm.
  bool overrun_recovery = false;
  // The scan was read later than the acquisition clock says it should be (a backlog in the driver buffer):
  // valid data, but old.
  bool late = false;

  // Raw ADC codes, one per channel in configuration order (0 where the source has no counts).
  std::array<std::uint16_t, kMaxChannels> counts{};
  // Volts, one per channel in configuration order (NaN where the source has no volts).
  std::array<double, kMaxChannels> volts{};

  std::span<const std::uint16_t> channel_counts() const noexcept { return {counts.data(), channel_count}; }
  std::span<const double> channel_volts() const noexcept { return {volts.data(), channel_count}; }

  // Turns this scan into the invalid placeholder for scan_number (counts 0, volts NaN, all flags cleared
  // except those the caller sets afterwards).
  void make_placeholder(std::uint64_t number, std::int64_t time_ns, std::uint8_t channels) noexcept {
    scan_number = number;
    timestamp_ns = time_ns;
    channel_count = channels;
    valid = false;
    lost_before = false;
    overrun_recovery = false;
    late = false;
    counts.fill(0);
    volts.fill(std::numeric_limits<double>::quiet_NaN());
  }
};

// The timestamp of a scan from its count: start of the acquisition segment that holds it plus whole periods.
constexpr std::int64_t scan_timestamp_ns(std::int64_t segment_start_ns, std::uint64_t segment_first_scan,
                                         std::uint64_t scan_number, std::int64_t period_ns) noexcept {
  return segment_start_ns + static_cast<std::int64_t>(scan_number - segment_first_scan) * period_ns;
}

}  // namespace cellguard::daq
