// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Basic fixed-size types shared by every layer. Six legs, six pose coordinates: everything is a
// fixed-size Eigen type, so nothing on the RT path allocates.

#include <Eigen/Core>
#include <cstddef>

namespace stewart {

inline constexpr std::size_t kLegs = 6;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Six leg quantities (lengths [m], velocities [m/s], accelerations [m/s^2]), indexed by leg 0..5.
using LegVector = Vec6;

/// Pose vector x = [x, y, z, roll, pitch, yaw] of the platform frame in the base frame.
/// Position [m] of the platform centre; angles [rad].
///
/// Euler convention (used everywhere in stewartd): R = Rz(yaw) * Ry(pitch) * Rx(roll), i.e. rotations
/// about the fixed base axes x, then y, then z (equivalently intrinsic z-y'-x''). Positive angles are
/// right-handed about the axis. The base frame has z up through the base centre.
using Pose = Vec6;

namespace pose_index {
inline constexpr int kX = 0, kY = 1, kZ = 2, kRoll = 3, kPitch = 4, kYaw = 5;
}  // namespace pose_index

}  // namespace stewart
