#pragma once

#include <cstddef>

namespace cellguard::sensing {

// Compile-time bound on the number of spots, so that per-scan state lives in fixed-size arrays.
inline constexpr std::size_t kMaxSpots = 128;  // control::kMaxSpots: two boards of 64 channels

// Spot ids run 0..kMaxSpotId: the spot table's `id`, and a calibration table's `spot:`.
inline constexpr int kMaxSpotId = 9999;

}  // namespace cellguard::sensing
