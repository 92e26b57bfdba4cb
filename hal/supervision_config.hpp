// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The `supervision:` config section: what the master and the HAL's last line check every cycle, and
// how start-up treats drives it finds already enabled. Parsing is set-up code (allocates, throws
// stewart::ConfigError with file:line:key); the loop only reads the values.
//
//   supervision:
//     following_error_limit_mm: 10   # host-side |commanded - actual| per leg ...
//     following_error_time_ms: 20    # ... for longer than this latches a fault (quick stop)
//     stroke_margin_mm: 0.5          # a command outside [stroke_min + m, stroke_max - m] never reaches the
//     bus velocity_tolerance: 1.2        # a command step above tolerance * limits.velocity never reaches the
//     bus send_failure_cycles: 5         # consecutive cycles with a refused frame latch a fault
//     overrun_cycles: 5              # consecutive cycles that overran latch a fault (path stop)
//     enabled_at_start: hold         # hold: take over a drive found enabled at its actual position;
//                                    # refuse: start-up fails naming the drive
//     emcy_warnings: [0x8110, 0x8120, 0x8140]  # EMCY codes that are warnings (path stop), not errors
//
// The stroke and the velocity limit come from the rig file (limits:), never from here.

#include <array>
#include <cstddef>
#include <cstdint>

#include "stewart/config/config_node.hpp"
#include "stewart/kinematics/geometry.hpp"

namespace stewart::hal {

/// What start-up does with a drive that is already in operation enabled (e.g. after a daemon restart).
enum class EnabledAtStart : std::uint8_t {
  kHold,    ///< keep it enabled, command its actual position, then enable the others normally
  kRefuse,  ///< refuse to start with a message naming the drive
};

struct SupervisionConfig {
  double following_error_limit = 0.010;  ///< [m]
  double following_error_time = 0.020;   ///< [s]
  double stroke_margin = 0.0005;         ///< [m]
  double velocity_tolerance = 1.2;       ///< factor on the leg velocity limit for one command step
  std::uint32_t send_failure_cycles = 5;
  std::uint32_t overrun_cycles = 5;
  EnabledAtStart enabled_at_start = EnabledAtStart::kHold;
  static constexpr std::size_t kMaxWarnings = 16;
  std::array<std::uint16_t, kMaxWarnings> emcy_warnings{0x8110, 0x8120, 0x8140};
  std::size_t emcy_warning_count = 3;
  LegLimits limits;  ///< from the rig file: stroke and velocity [m, m/s]; stroke 0..0 = not checked

  /// True when `code` is listed as a warning. RT-safe.
  bool is_warning(std::uint16_t code) const noexcept {
    for (std::size_t i = 0; i < emcy_warning_count; ++i) {
      if (emcy_warnings[i] == code) return true;
    }
    return false;
  }
};

/// Parses a `supervision:` section (the section node itself); `limits` are the rig's. Throws ConfigError.
SupervisionConfig parse_supervision_config(const ConfigNode& section, const LegLimits& limits);

}  // namespace stewart::hal
