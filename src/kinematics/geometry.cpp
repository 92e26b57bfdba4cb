// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/kinematics/geometry.hpp"

#include <cmath>

namespace stewart {

namespace {
constexpr double kThird = 2.0943951023931953;  // 120 deg [rad]

Vec3 on_circle(double radius, double angle) {
  return {radius * std::cos(angle), radius * std::sin(angle), 0.0};
}
}  // namespace

std::array<Vec3, kLegs> paired_base_joints(const PairedLayout& layout) {
  std::array<Vec3, kLegs> joints;
  const double half = layout.base_short_side_angle / 2;
  for (int k = 0; k < 3; ++k) {
    const double centre = layout.base_first_pair_angle + k * kThird;
    joints[2 * k] = on_circle(layout.base_radius, centre - half);
    joints[2 * k + 1] = on_circle(layout.base_radius, centre + half);
  }
  return joints;
}

std::array<Vec3, kLegs> paired_platform_joints(const PairedLayout& layout) {
  // Platform pair k sits between base pairs k and k+1. Leg 2k goes to the + side of platform pair k-1,
  // leg 2k+1 to the - side of platform pair k.
  std::array<Vec3, kLegs> joints;
  const double half = layout.platform_short_side_angle / 2;
  for (int k = 0; k < 3; ++k) {
    const double before = layout.platform_first_pair_angle + (k - 1) * kThird;
    const double after = layout.platform_first_pair_angle + k * kThird;
    joints[2 * k] = on_circle(layout.platform_radius, before + half);
    joints[2 * k + 1] = on_circle(layout.platform_radius, after - half);
  }
  return joints;
}

}  // namespace stewart
