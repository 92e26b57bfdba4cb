// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Counts heap allocations made by the current thread while a guard is alive. Linking
// stewart::test_support replaces the global operator new/delete, so any allocation in a supposedly
// allocation-free section (the RT path) is seen, including ones inside Eigen, std::function or fmt.
//
//   stewart::test::AllocationGuard guard;
//   planner.step(...);
//   EXPECT_EQ(guard.allocations(), 0u);

#include <cstddef>

namespace stewart::test {

class AllocationGuard {
 public:
  AllocationGuard() noexcept;
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;

  /// Allocations on this thread since construction.
  std::size_t allocations() const noexcept;

 private:
  std::size_t start_;
};

/// Total allocations made so far by the calling thread (monotonic).
std::size_t thread_allocation_count() noexcept;

/// Total allocations by all threads (monotonic; relaxed atomic).
std::size_t global_allocation_count() noexcept;

}  // namespace stewart::test
