// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The six motion axes of a motion simulator, as motion software names them, in the order of a pose
// vector: surge, sway, heave [m] along x, y, z and roll, pitch, yaw [rad] about x, y, z (the angles of
// stewart/types.hpp). The pivot frame, the UDP decoders and `status` all index axes by this enum.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace stewart {

enum class Axis : std::uint8_t { kSurge, kSway, kHeave, kRoll, kPitch, kYaw };
inline constexpr std::size_t kAxes = 6;

/// The position of `axis` in a pose or axis vector (surge = 0 ... yaw = 5).
inline constexpr int axis_index(Axis axis) noexcept {
  return static_cast<int>(axis);
}
/// True for roll, pitch and yaw (configured in degrees, carried in radians).
inline constexpr bool is_rotation(Axis axis) noexcept {
  return axis_index(axis) >= 3;
}

/// Lower-case name ("surge"); "unknown" outside the enum. Any thread, no allocation.
const char* to_string(Axis axis) noexcept;
/// The name of the axis at position `i` of an axis vector (0..5); "unknown" otherwise.
const char* axis_name(int i) noexcept;
/// The axis called `name` (lower case), if any.
std::optional<Axis> axis_from_string(std::string_view name) noexcept;

}  // namespace stewart
