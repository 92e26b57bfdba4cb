// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/workspace/workspace_config.hpp"

namespace stewart {

bool RatedRegion::contains(const Vec3& p) const noexcept {
  if (shape == Shape::kBox) {
    return (p.array() >= box_min.array()).all() && (p.array() <= box_max.array()).all();
  }
  const double dx = p.x() - centre.x(), dy = p.y() - centre.y();
  return p.z() >= z_min && p.z() <= z_max && dx * dx + dy * dy <= radius * radius;
}

}  // namespace stewart
