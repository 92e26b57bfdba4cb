// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/kinematics/motion_axis.hpp"

#include <array>

namespace stewart {
namespace {
constexpr std::array<const char*, kAxes> kAxisNames{"surge", "sway", "heave", "roll", "pitch", "yaw"};
}  // namespace

const char* axis_name(int i) noexcept {
  return i >= 0 && static_cast<std::size_t>(i) < kAxes ? kAxisNames[static_cast<std::size_t>(i)] : "unknown";
}

const char* to_string(Axis axis) noexcept {
  return axis_name(axis_index(axis));
}

std::optional<Axis> axis_from_string(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kAxes; ++i) {
    if (name == kAxisNames[i]) return static_cast<Axis>(i);
  }
  return std::nullopt;
}

}  // namespace stewart
