#pragma once

#include <cstddef>

namespace cellguard::handoff {

// Indices written by different threads sit on different cache lines so that a write by one thread does
// not invalidate the line the other thread is reading (false sharing). 64 bytes on x86-64 and most ARM
// cores; std::hardware_destructive_interference_size is avoided because its value may differ between
// compilations and GCC warns when it appears in a header.
inline constexpr std::size_t kCacheLine = 64;

}  // namespace cellguard::handoff
