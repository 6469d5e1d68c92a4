#pragma once

// Counts heap allocations made through the global operator new while a scope is open. Linked into test
// binaries that prove a call allocates nothing.

#include <cstddef>

namespace coopmanip::test {

/// False in sanitizer builds, where the sanitizer owns malloc and nothing is counted.
bool allocationCountingAvailable();

/// Counts operator new calls made while it lives.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Allocations since construction.
  std::size_t count() const;

 private:
  std::size_t start_;
};

}  // namespace coopmanip::test
