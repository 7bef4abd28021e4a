#pragma once

// Counts heap allocations per thread, by thread name, in a test binary that links
// cellguard_test_thread_allocation_counter (instead of cellguard_test_allocation_counter: a binary links only
// one of the two). The global operator new family is replaced and malloc, calloc and realloc are hooked
// (where no sanitizer owns them). Counting starts with arm(): threads whose name (pthread_setname_np, at
// most 15 characters) is one of the watched names are counted by name, every other thread in other().
#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>

namespace cellguard::testing {

class ThreadAllocationCounter {
 public:
  static constexpr std::size_t kMaxWatched = 8;

  // Starts counting afresh for these thread names. Only one counter may be armed at a time.
  static void arm(std::initializer_list<std::string_view> thread_names);
  // Stops counting; the counts stay readable until the next arm().
  static void disarm();

  // Allocations by threads of this name while armed (-1: the name is not watched).
  static long count(std::string_view thread_name);
  // The size of the last allocation counted for this name (a hint at what allocated).
  static std::size_t last_size(std::string_view thread_name);
  // Allocations by all other threads while armed.
  static long other();

  // "cg-sensor 0, cg-link 3 (last 48 bytes), ..." for failure messages.
  static std::string summary();
};

}  // namespace cellguard::testing
