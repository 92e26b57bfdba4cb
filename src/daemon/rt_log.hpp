// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Log hand-off from the loop thread: the RT side pushes fixed-size events (a format string literal and
// up to two integer and two floating-point arguments) into a lock-free ring; a non-RT thread formats
// them with spdlog. The loop never formats, allocates or writes to stderr itself.

#include <atomic>
#include <cstdint>

#include "daemon/spsc_queue.hpp"

namespace stewart::daemon {

enum class LogLevel : std::uint8_t { kDebug, kInfo, kWarn, kError };

struct LogEvent {
  std::int64_t time_ns = 0;      ///< CLOCK_MONOTONIC time of the event [ns]
  LogLevel level = LogLevel::kInfo;
  const char* format = "";       ///< fmt format string with static storage; args {0}..{3} = i0, i1, d0, d1
  std::int64_t i0 = 0, i1 = 0;
  double d0 = 0.0, d1 = 0.0;
};

class RtLog {
 public:
  /// RT thread (the single producer): never blocks, never allocates. A full ring drops the event and
  /// counts it; the drain thread reports the count.
  void push(LogLevel level, const char* format, std::int64_t i0 = 0, std::int64_t i1 = 0, double d0 = 0.0,
            double d1 = 0.0) noexcept;

  /// Non-RT drain thread: formats and logs every queued event with spdlog. Returns how many it wrote.
  std::size_t drain();

  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  SpscQueue<LogEvent, 1024> ring_;
  std::atomic<std::uint64_t> dropped_{0};
  std::uint64_t reported_dropped_ = 0;  // drain thread only
};

}  // namespace stewart::daemon
