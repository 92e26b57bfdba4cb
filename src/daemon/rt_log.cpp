// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/rt_log.hpp"

#include <time.h>

#include <spdlog/spdlog.h>

namespace stewart::daemon {

void RtLog::push(LogLevel level, const char* format, std::int64_t i0, std::int64_t i1, double d0,
                 double d1) noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  LogEvent event;
  event.time_ns = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  event.level = level;
  event.format = format;
  event.i0 = i0;
  event.i1 = i1;
  event.d0 = d0;
  event.d1 = d1;
  if (!ring_.try_push(event)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

std::size_t RtLog::drain() {
  std::size_t written = 0;
  LogEvent event;
  while (ring_.try_pop(event)) {
    std::string text;
    try {
      text = fmt::format(fmt::runtime(event.format), event.i0, event.i1, event.d0, event.d1);
    } catch (const fmt::format_error& e) {
      text = fmt::format("(bad loop log format '{}': {})", event.format, e.what());
    }
    const spdlog::level::level_enum level = event.level == LogLevel::kDebug  ? spdlog::level::debug
                                            : event.level == LogLevel::kInfo ? spdlog::level::info
                                            : event.level == LogLevel::kWarn ? spdlog::level::warn
                                                                             : spdlog::level::err;
    spdlog::log(level, "loop: {}", text);
    ++written;
  }
  const std::uint64_t dropped = dropped_.load(std::memory_order_relaxed);
  if (dropped != reported_dropped_) {
    spdlog::warn("loop: {} log events dropped (ring full)", dropped - reported_dropped_);
    reported_dropped_ = dropped;
  }
  return written;
}

}  // namespace stewart::daemon
