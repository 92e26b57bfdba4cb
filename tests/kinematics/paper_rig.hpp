// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The paper's rig (config/rigs/paper-rig.yaml) for tests, and random-pose helpers.

#include <random>
#include <string>

#include "stewart/config/rig_config.hpp"
#include "stewart/kinematics/kinematics.hpp"

namespace stewart::test {

inline std::string paper_rig_path() {
  return std::string(STEWART_SOURCE_DIR) + "/config/rigs/paper-rig.yaml";
}

inline const RigConfig& paper_rig() {
  static const RigConfig rig = load_rig_config_file(paper_rig_path());
  return rig;
}

/// Uniform in [-1, 1].
inline double unit(std::mt19937_64& rng) {
  return std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
}

/// A random pose around the neutral pose: +-0.35 m in x, y, +-0.25 m in z, +-10 deg in each angle.
inline Pose random_pose(std::mt19937_64& rng, const Pose& neutral) {
  Pose x = neutral;
  x[0] += 0.35 * unit(rng);
  x[1] += 0.35 * unit(rng);
  x[2] += 0.25 * unit(rng);
  for (int k = 3; k < 6; ++k) x[k] += 0.1745 * unit(rng);
  return x;
}

/// A random stroke-feasible pose (rejection sampling).
inline Pose random_feasible_pose(std::mt19937_64& rng, const Kinematics& kin) {
  for (;;) {
    const Pose x = random_pose(rng, kin.geometry().neutral_pose);
    if (kin.feasible(x)) return x;
  }
}

}  // namespace stewart::test
