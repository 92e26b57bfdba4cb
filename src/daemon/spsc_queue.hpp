// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Bounded single-producer / single-consumer queue of plain values (no owning members: copying one must
// not allocate, which trivial destructibility enforces for the usual suspects such as std::string). It carries commands from
// the command server to the loop thread, acknowledgements back, log events and recorder samples out of
// the loop. Wait-free on both sides: one acquire load and one release store per operation, no locks, no
// allocation after construction (the storage is a member array).

#include <array>
#include <atomic>
#include <cstddef>
#include <new>
#include <type_traits>

namespace stewart::daemon {

template <typename T, std::size_t Capacity>
class SpscQueue {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_trivially_destructible_v<T>, "elements must not own memory (copies must not allocate)");

 public:
  /// Producer side only. RT-safe, never blocks or allocates. Returns false (and drops nothing) when full.
  bool try_push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ == Capacity) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ == Capacity) return false;
    }
    slots_[head & (Capacity - 1)] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side only. RT-safe, never blocks or allocates. Returns false when empty.
  bool try_pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Approximate number of queued elements (exact when both sides are idle). Any thread.
  std::size_t size_approx() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  static constexpr std::size_t capacity() noexcept { return Capacity; }

 private:
  // Producer and consumer indices on separate cache lines so the two threads do not false-share.
  alignas(64) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_ = 0;  // producer's last view of tail_
  alignas(64) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_ = 0;  // consumer's last view of head_
  alignas(64) std::array<T, Capacity> slots_{};
};

}  // namespace stewart::daemon
