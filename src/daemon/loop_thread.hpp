// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The fixed-rate loop thread: sleeps to absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep
// TIMER_ABSTIME), runs one Controller::cycle per period, measures the wake-up lateness and the compute
// time of every cycle into histograms, and counts overruns (a cycle that ends after the next deadline;
// the missed deadlines are skipped, not caught up in a burst).

#include <atomic>
#include <cstdint>
#include <thread>

#include "daemon/controller.hpp"
#include "daemon/latency_histogram.hpp"
#include "daemon/realtime.hpp"

namespace stewart::daemon {

class LoopThread {
 public:
  LoopThread(std::int64_t period_ns, Controller& controller, const RealtimeSettings& realtime) noexcept;
  ~LoopThread();
  LoopThread(const LoopThread&) = delete;
  LoopThread& operator=(const LoopThread&) = delete;

  /// Starts the thread, applies the RT settings there and returns once the first cycle has run, with
  /// what the RT settings obtained. Not RT. Throws std::runtime_error if the thread cannot start.
  RealtimeOutcome start();
  /// Any thread: the loop ends after its current cycle.
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  void join();

  /// Cycles executed so far (the watchdog checks that it advances). Any thread.
  std::uint64_t cycles() const noexcept { return cycles_.load(std::memory_order_relaxed); }
  /// True once the controller reported shutdown complete and the loop ended by itself.
  bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }

 private:
  void run() noexcept;

  std::int64_t period_ns_;
  Controller& controller_;
  RealtimeSettings realtime_;
  RealtimeOutcome outcome_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> started_{false};
  std::atomic<bool> finished_{false};
  std::atomic<std::uint64_t> cycles_{0};
  LatencyHistogram lateness_, compute_;
};

}  // namespace stewart::daemon
