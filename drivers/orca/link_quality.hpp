#pragma once

// Link quality over the last 100 control cycles: a fixed ring of per-cycle outcomes, so recording and
// reporting never allocate. Grades and their thresholds are in docs/protocol.md.

#include <array>
#include <cstdint>
#include <string_view>

#include "drivers/orca/link_config.hpp"

namespace cellguard::orca {

// Ordered: a better grade compares greater.
enum class LinkGrade : std::uint8_t { poor = 0, fair = 1, good = 2, excellent = 3 };

[[nodiscard]] std::string_view to_text(LinkGrade grade) noexcept;

inline constexpr std::int64_t kNoRoundTrip = -1;

struct QualityReport {
  LinkGrade grade = LinkGrade::poor;
  int cycles = 0;     // cycles in the window (at most QualityWindow::kCycles)
  int successes = 0;  // cycles with a fresh state
  double success_rate = 0.0;
  int rtt_samples = 0;
  std::int64_t rtt_min_us = kNoRoundTrip;
  std::int64_t rtt_mean_us = kNoRoundTrip;
  std::int64_t rtt_max_us = kNoRoundTrip;
  int late_cycles = 0;  // cycles where the controller's late_count went up
};

class QualityWindow {
 public:
  static constexpr int kCycles = 100;

  void reset() noexcept;

  // One control cycle: whether a fresh state arrived, whether the controller reported a late command, and
  // the round trip measured in this cycle (kNoRoundTrip if none).
  void record(bool fresh_state, bool late, std::int64_t rtt_us) noexcept;

  [[nodiscard]] QualityReport report(const QualityThresholds& thresholds) const noexcept;

 private:
  struct Cycle {
    std::int64_t rtt_us = kNoRoundTrip;
    bool fresh = false;
    bool late = false;
  };
  std::array<Cycle, kCycles> cycles_{};
  int next_ = 0;
  int count_ = 0;
};

}  // namespace cellguard::orca
