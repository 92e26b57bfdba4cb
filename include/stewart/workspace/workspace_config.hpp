// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the workspace map is built from: the orientation range, the grid and the rated region.
// Set-up only.

#include <string>

#include "stewart/config/config_error.hpp"
#include "stewart/types.hpp"

namespace stewart {

/// Symmetric orientation range: every orientation with |roll| <= roll_max, |pitch| <= pitch_max,
/// |yaw| <= yaw_max about the neutral orientation.
struct OrientationRange {
  double roll_max = 0;   ///< [rad]
  double pitch_max = 0;  ///< [rad]
  double yaw_max = 0;    ///< [rad]
  /// Samples per angle axis (odd, >= 3: includes the extremes and 0); the range is checked on the
  /// samples^3 grid of orientations (the extreme leg lengths over a small box of angles are at or near
  /// its corners and faces).
  int samples = 5;
};

/// Axis-aligned position grid of the map; cells are cubes of `resolution`, centred on
/// min + (i + 0.5) * resolution.
struct GridSpec {
  Vec3 min = Vec3::Zero();  ///< lower corner [m]
  Vec3 max = Vec3::Zero();  ///< upper corner [m]
  double resolution = 0;    ///< cell edge [m]
};

/// The rated (engineering) region of positions, in the base frame.
struct RatedRegion {
  enum class Shape { kBox, kCylinder };
  Shape shape = Shape::kCylinder;
  Vec3 box_min = Vec3::Zero();  ///< kBox: lower corner [m]
  Vec3 box_max = Vec3::Zero();  ///< kBox: upper corner [m]
  Vec3 centre = Vec3::Zero();   ///< kCylinder: x, y of the vertical axis [m] (z unused)
  double radius = 0;            ///< kCylinder: radius [m]
  double z_min = 0, z_max = 0;  ///< kCylinder: height range [m]
  ConfigLocation source;        ///< where it was configured (for the start-up check's message)

  bool contains(const Vec3& p) const noexcept;
};

struct WorkspaceConfig {
  OrientationRange orientation;  ///< prescribed orientation range of the total-orientation workspace
  GridSpec grid;
  RatedRegion rated;
  /// Optional map file written by `stewart-kin --write-map` (empty: build at start-up). A file whose
  /// fingerprint does not match the geometry and this config is rejected.
  std::string map_file;
  ConfigLocation map_file_source;  ///< where map_file was configured (errors loading it name it)
  ConfigLocation source;           ///< the `workspace` section (grid errors found at build name it)
};

}  // namespace stewart
