// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/command_guard.hpp"

#include <cmath>

namespace stewart::hal {

CommandGuard::CommandGuard(const SupervisionConfig& config, double period) noexcept
    : low_(config.limits.stroke_min + config.stroke_margin),
      high_(config.limits.stroke_max - config.stroke_margin),
      max_step_(config.limits.velocity * config.velocity_tolerance * period),
      period_(period),
      stroke_checked_(config.limits.stroke_max > config.limits.stroke_min) {}

LegAlarm CommandGuard::check(const LegVector& command, const std::array<bool, kLegs>& following,
                             std::size_t& leg) noexcept {
  LegAlarm found;
  for (std::size_t i = 0; i < kLegs && !found; ++i) {
    if (!following[i]) continue;
    const double c = command[static_cast<Eigen::Index>(i)];
    if (!std::isfinite(c) || (stroke_checked_ && (c < low_ || c > high_))) {
      found = LegAlarm{LegFault::kCommandOutsideStroke, c, c < high_ ? low_ : high_, 0};
      leg = i;
    } else if (max_step_ > 0.0 && last_following_[i]) {
      const double step = std::abs(c - last_[static_cast<Eigen::Index>(i)]);
      if (step > max_step_) {
        found = LegAlarm{LegFault::kCommandStep, step / period_, max_step_ / period_, 0};
        leg = i;
      }
    }
  }
  if (found) return found;
  last_ = command;
  last_following_ = following;
  return found;
}

}  // namespace stewart::hal
