#pragma once

#include <cstddef>

namespace cellguard::sensing {

// Compile-time bound on the number of spots, so that per-scan state lives in fixed-size arrays.
inline constexpr std::size_t kMaxSpots = 32;

}  // namespace cellguard::sensing
