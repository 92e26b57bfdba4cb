// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Fault injection for the in-process virtual bus: drop the n-th frame, drop or delay frames whose
// identifier matches an id/mask. One injector judges every frame sent through the bus (bus-wide) and
// one per endpoint judges that endpoint's own transmissions. Configuration may change while other
// threads send: every field is an atomic, so judge() never locks.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>

#include "hal/can/can_frame.hpp"

namespace stewart::can {

/// What the injector decided for one frame.
struct FaultVerdict {
  bool drop = false;                  ///< the frame never reaches any receiver
  std::chrono::nanoseconds delay{0};  ///< receivers see the frame this much later than it was sent
};

class FaultInjector {
 public:
  static constexpr std::size_t kMaxRules = 8;
  static constexpr std::uint64_t kUnlimited = UINT64_MAX;

  /// Drops `count` consecutive frames, starting with the n-th frame (1-based) judged after this call.
  /// n = 1 drops the very next frame. Not RT (configuration), never blocks, does not allocate.
  void drop_nth(std::uint64_t n, std::uint64_t count = 1) noexcept;

  /// Drops the next `count` frames (or all) whose identifier satisfies (frame.id & mask) == (id & mask).
  /// Standard and extended frames are matched on the id value alone. Set-up: throws std::length_error
  /// when all kMaxRules rules are in use. Does not allocate.
  void drop_matching(std::uint32_t id, std::uint32_t mask, std::uint64_t count = kUnlimited);

  /// Delays every matching frame by `delay` (> 0). mask = 0 matches every frame. Set-up: throws
  /// std::length_error when all rules are in use, std::invalid_argument for a delay <= 0.
  void delay_matching(std::uint32_t id, std::uint32_t mask, std::chrono::microseconds delay);

  /// Removes every rule and the pending drop_nth window. Not RT, does not block or allocate.
  void clear() noexcept;

  /// RT: decides the fate of one frame. No allocation, no lock. Counts judged frames for drop_nth.
  FaultVerdict judge(const CanFrame& frame) noexcept;

  /// Frames dropped / delayed by this injector so far. RT-safe (relaxed atomic loads).
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t delayed() const noexcept { return delayed_.load(std::memory_order_relaxed); }

 private:
  enum Kind : std::uint8_t { kFree = 0, kClaimed = 1, kDrop = 2, kDelay = 3 };
  struct Rule {
    std::atomic<std::uint8_t> kind{kFree};
    std::atomic<std::uint32_t> id{0};
    std::atomic<std::uint32_t> mask{0};
    std::atomic<std::uint64_t> remaining{0};  ///< drop rules: frames still to drop (kUnlimited = all)
    std::atomic<std::int64_t> delay_ns{0};    ///< delay rules
  };
  Rule& claim_rule();

  std::atomic<std::uint64_t> judged_{0};
  std::atomic<std::uint64_t> drop_from_{0};  ///< 1-based index of the first frame to drop (0 = none)
  std::atomic<std::uint64_t> drop_to_{0};    ///< one past the last frame to drop
  std::array<Rule, kMaxRules> rules_{};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> delayed_{0};
};

}  // namespace stewart::can
