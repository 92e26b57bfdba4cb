// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The six motion axes of a motion simulator, as motion software names them, and a set of values for
// them relative to the neutral pose. Units: surge, sway, heave [m]; roll, pitch, yaw [rad]. Surge is
// along the platform's x axis, sway along y, heave along z (up); roll, pitch, yaw are the angles of
// stewart/types.hpp.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace stewart::inputs {

enum class Axis : std::uint8_t { kSurge, kSway, kHeave, kRoll, kPitch, kYaw };
inline constexpr std::size_t kAxes = 6;

/// Lower-case name ("surge"). Any thread, no allocation.
const char* to_string(Axis axis) noexcept;
/// The axis called `name` (lower case), if any.
std::optional<Axis> axis_from_string(std::string_view name) noexcept;
/// True for roll, pitch and yaw (configured in degrees, carried in radians).
inline constexpr bool is_rotation(Axis axis) noexcept {
  return static_cast<int>(axis) >= 3;
}

/// Offsets from the neutral pose, indexed by Axis: [surge, sway, heave] m, [roll, pitch, yaw] rad.
using AxisValues = std::array<double, kAxes>;

}  // namespace stewart::inputs
