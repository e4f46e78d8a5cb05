#pragma once
// Counts heap allocations (malloc, calloc, realloc, aligned allocations, and therefore
// operator new and Eigen's aligned_malloc) made by this thread while an
// AllocationCounter is alive. Works by replacing glibc's malloc family in the test
// executable; under AddressSanitizer (which owns malloc) counting is unavailable.

namespace shoal::testing {

/// True where allocations can be counted (not under ASan).
bool AllocationCountingAvailable();

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  /// Allocations made by this thread since construction.
  long count() const;

 private:
  long start_;
};

}  // namespace shoal::testing
