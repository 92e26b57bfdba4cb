// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The HAL's last line in front of the bus: every leg command is checked against the stroke (minus the
// supervision margin) and against the velocity limit as a step from the previous command. A command
// that fails is never sent: the check reports the leg and the figures, and the HAL holds the last good
// command, latches the alarm and quick-stops. Nothing is clamped silently.
// RT-safe: noexcept, no allocation, no lock.

#include <array>
#include <cstddef>

#include "hal/actuator_hal.hpp"
#include "hal/supervision_config.hpp"
#include "stewart/types.hpp"

namespace stewart::hal {

class CommandGuard {
 public:
  CommandGuard() noexcept = default;
  /// `period`: the cycle [s]. A stroke of 0..0 in `config.limits` switches the stroke check off, a
  /// velocity limit of 0 the step check.
  CommandGuard(const SupervisionConfig& config, double period) noexcept;

  /// Checks `command` for the legs whose drive follows (`following[i]`), each against its previous
  /// command when that leg also followed in the previous call. Returns the first violation (kNone when
  /// every leg is fine) in `leg`. Remembers `command` as the previous one only when it passes.
  LegAlarm check(const LegVector& command, const std::array<bool, kLegs>& following,
                 std::size_t& leg) noexcept;

  /// The last command that passed (what the HAL holds after a violation).
  const LegVector& last_good() const noexcept { return last_; }

 private:
  double low_ = 0.0, high_ = 0.0;  ///< allowed command range [m]
  double max_step_ = 0.0;          ///< largest |step| per cycle [m]; 0 = not checked
  double period_ = 0.002;          ///< [s]
  bool stroke_checked_ = false;
  LegVector last_ = LegVector::Zero();
  std::array<bool, kLegs> last_following_{};
};

}  // namespace stewart::hal
