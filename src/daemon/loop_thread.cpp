// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/loop_thread.hpp"

#include <time.h>

#include <stdexcept>

namespace stewart::daemon {
namespace {

constexpr std::int64_t kNs = 1'000'000'000;

std::int64_t monotonic_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * kNs + t.tv_nsec;
}

timespec to_timespec(std::int64_t ns) noexcept {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / kNs);
  t.tv_nsec = static_cast<long>(ns % kNs);
  return t;
}

}  // namespace

LoopThread::LoopThread(std::int64_t period_ns, Controller& controller, const RealtimeSettings& realtime) noexcept
    : period_ns_(period_ns), controller_(controller), realtime_(realtime) {}

LoopThread::~LoopThread() {
  request_stop();
  join();
}

RealtimeOutcome LoopThread::start() {
  lock_memory(realtime_, outcome_);
  thread_ = std::thread([this] {
    apply_to_current_thread(realtime_, outcome_);
    run();
  });
  while (!started_.load(std::memory_order_acquire) && !finished_.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return outcome_;
}

void LoopThread::join() {
  if (thread_.joinable()) thread_.join();
}

void LoopThread::run() noexcept {
  LoopTiming timing;
  timing.period_ns = period_ns_;
  std::int64_t deadline = monotonic_ns() + period_ns_;
  timing.started_ns = deadline;
  while (!stop_.load(std::memory_order_relaxed)) {
    const timespec wake_at = to_timespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake_at, nullptr) != 0) {
      // EINTR (a signal): sleep again to the same absolute deadline.
    }
    const std::int64_t woke = monotonic_ns();
    lateness_.record(woke - deadline);

    controller_.cycle(woke, timing);

    const std::int64_t done = monotonic_ns();
    compute_.record(done - woke);
    ++timing.cycles;
    cycles_.store(timing.cycles, std::memory_order_relaxed);
    if (timing.cycles == 1) started_.store(true, std::memory_order_release);
    if (timing.cycles % 100 == 1) {  // quantiles cost O(bins): refresh them every 200 ms
      timing.lateness_p50 = lateness_.quantile(0.50);
      timing.lateness_p99 = lateness_.quantile(0.99);
      timing.compute_p50 = compute_.quantile(0.50);
      timing.compute_p99 = compute_.quantile(0.99);
    }
    timing.lateness_max = lateness_.max();
    timing.compute_max = compute_.max();

    deadline += period_ns_;
    if (done > deadline) {
      // Overrun: skip the deadlines already missed instead of running several cycles back to back.
      const std::int64_t missed = (done - deadline) / period_ns_ + 1;
      timing.overruns += static_cast<std::uint64_t>(missed);
      deadline += missed * period_ns_;
    }
    if (controller_.telemetry().finished) break;
  }
  finished_.store(true, std::memory_order_release);
}

}  // namespace stewart::daemon
