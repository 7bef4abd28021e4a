#pragma once

// Counts heap allocations in a test binary that links cellguard_test_allocation_counter: the global
// operator new family is replaced and, where no sanitizer owns them, malloc, calloc and realloc are hooked,
// so that allocations from C code and from libraries are seen too.
namespace cellguard::testing {

long heap_allocations();  // since the start of the process

// Allocations made since construction.
class AllocationCounter {
 public:
  AllocationCounter() : start_(heap_allocations()) {}
  long count() const { return heap_allocations() - start_; }

 private:
  long start_;
};

}  // namespace cellguard::testing
