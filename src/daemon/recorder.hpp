// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The run recorder: the loop thread pushes one fixed-size row per cycle into a lock-free ring while a
// recording is active; a non-RT thread drains the ring to a CSV file (`record start PATH` / `record
// stop`). A full ring drops rows and counts them (the CSV is then incomplete, and `status` says so).

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

#include "daemon/spsc_queue.hpp"
#include "stewart/types.hpp"

namespace stewart::daemon {

struct RecordSample {
  double t = 0;  ///< seconds since the loop started
  std::uint8_t power = 0;
  std::int8_t planner_status = 0;
  std::uint8_t level = 0;
  bool fault = false;
  double s = 0, sdot = 0, sddot = 0, lambda_v = 1, kappa = 0;
  /// The filter's speed bound (V+ scaled by lambda_v, the braking profile and, with a jerk limit, the
  /// look-ahead over a stop), V+ of the leg limits at this state (eq 60), a-, a+ [1/s, 1/s^2]. A
  /// jerk-limited speed may run above v_bound (it cannot follow a falling bound at once). The limits
  /// are judged on the leg lengths: a one-cycle landing of a tiny move can pass va+ with every leg
  /// within its limits.
  double v_bound = 0, v_plus = 0, a_minus = 0, a_plus = 0;
  std::array<double, 6> pose{};        ///< commanded [m, rad]
  std::array<double, kLegs> legs{};    ///< commanded [m]: the planner's lengths, or the actual ones while not following
  std::array<double, kLegs> velocities{};  ///< (l_k - l_k-1) / Ts of the commanded lengths [m/s]
  std::array<double, kLegs>
      accelerations{};                 ///< (l_k+1 - 2 l_k + l_k-1) / Ts^2 of the commanded lengths [m/s^2]
  std::array<double, kLegs>
      jerks{};  ///< (l_k+1 - 3 l_k + 3 l_k-1 - l_k-2) / Ts^3 of the commanded lengths [m/s^3]
  std::array<double, kLegs> actual{};  ///< drive feedback [m]
  /// The target each drive's RPDO carried in this cycle [m] (ActuatorHal::sent_targets: rounded to
  /// counts; a drive not following gets its held target or its actual position; NaN: nothing sent).
  std::array<double, kLegs> sent{};
};

class Recorder {
 public:
  Recorder();
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // ---- non-RT (any thread but the loop; serialised internally) ----
  /// Opens `path` (truncating it), writes the header and starts recording. Throws std::runtime_error
  /// naming the path and the reason. A recording in progress is stopped first.
  void start(const std::string& path);
  /// Stops, writes what is still queued, closes the file. Returns the number of rows written. No-op (0)
  /// when not recording.
  std::uint64_t stop();
  /// Writes the queued rows (the drain thread calls it every few tens of ms).
  void drain();
  bool recording() const noexcept { return active_.load(std::memory_order_acquire); }
  std::string path() const;

  // ---- RT thread ----
  /// True while rows are wanted. RT-safe.
  bool active() const noexcept { return active_.load(std::memory_order_relaxed); }
  /// Queues one row; a full ring drops it and counts it. RT-safe, no allocation.
  void push(const RecordSample& sample) noexcept;
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  void write_locked(const RecordSample& sample);
  std::uint64_t stop_locked();

  std::unique_ptr<SpscQueue<RecordSample, 8192>> ring_;  // ~3 MB: on the heap, allocated at set-up
  std::atomic<bool> active_{false};
  std::atomic<std::uint64_t> dropped_{0};
  mutable std::mutex mutex_;  // consumer side only; the loop never takes it
  std::FILE* file_ = nullptr;
  std::string path_;
  std::uint64_t rows_ = 0;
};

}  // namespace stewart::daemon
