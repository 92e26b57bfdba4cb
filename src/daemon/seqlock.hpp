// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Single-writer sequence lock for the telemetry snapshot: the loop thread publishes a whole struct every
// cycle without ever waiting; readers (command server, watchdog) retry until they saw a consistent copy.
// The writer is wait-free; a reader may spin only while a write is in flight (a few hundred ns).

#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace stewart::daemon {

template <typename T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "the snapshot is copied byte-wise");

 public:
  /// Writer (one thread only, the loop). RT-safe: no wait, no allocation.
  void store(const T& value) noexcept {
    const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
    seq_.store(seq + 1, std::memory_order_relaxed);  // odd: write in progress
    std::atomic_thread_fence(std::memory_order_release);
    copy_in(value);
    std::atomic_thread_fence(std::memory_order_release);
    seq_.store(seq + 2, std::memory_order_relaxed);
  }

  /// Reader, any thread except the writer. Not for the RT thread (may spin while a write is in flight).
  T load() const noexcept {
    T out;
    for (;;) {
      const std::uint64_t before = seq_.load(std::memory_order_acquire);
      if (before & 1U) continue;
      copy_out(out);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == before) return out;
    }
  }

  /// Number of completed stores (a reader can tell whether the writer is alive). Any thread.
  std::uint64_t version() const noexcept { return seq_.load(std::memory_order_acquire) / 2; }

 private:
  // The payload is accessed through relaxed atomic words so that the concurrent read is not a data
  // race in the C++ memory model (and ThreadSanitizer-clean); the seqlock protocol gives consistency.
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

  void copy_in(const T& value) noexcept {
    std::uint64_t words[kWords] = {};
    std::memcpy(words, &value, sizeof(T));
    for (std::size_t i = 0; i < kWords; ++i) data_[i].store(words[i], std::memory_order_relaxed);
  }
  void copy_out(T& out) const noexcept {
    std::uint64_t words[kWords];
    for (std::size_t i = 0; i < kWords; ++i) words[i] = data_[i].load(std::memory_order_relaxed);
    std::memcpy(&out, words, sizeof(T));
  }

  std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::uint64_t> data_[kWords] = {};
};

}  // namespace stewart::daemon
