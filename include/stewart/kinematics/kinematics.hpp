// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Inverse kinematics, Jacobians and the trajectory-actuator mapping T(s), T'(s), T''(s) (paper eqs 2-14).
//
// Pose convention (see stewart/types.hpp, used everywhere): x = [x, y, z, roll, pitch, yaw],
// R = Rz(yaw) * Ry(pitch) * Rx(roll). Leg i: q_i = p + R B_i - A_i, l_i = |q_i|, u_i = q_i / l_i.
//
// Every member after construction is noexcept, allocation-free and safe on the RT thread.

#include <Eigen/Geometry>

#include "stewart/kinematics/geometry.hpp"
#include "stewart/types.hpp"

namespace stewart {

/// R = Rz(yaw) Ry(pitch) Rx(roll) of a pose vector.
Mat3 rotation_matrix(const Pose& x) noexcept;

/// E(x) such that the angular velocity in the base frame is omega = E(x) * [roll', pitch', yaw']
/// (columns: Rz Ry e_x, Rz e_y, e_z). Singular at pitch = +-90 deg.
Mat3 euler_rate_matrix(const Pose& x) noexcept;

/// Pose vector of a rotation matrix and position (inverse of rotation_matrix for |pitch| < 90 deg).
Pose pose_from(const Vec3& position, const Mat3& rotation) noexcept;

class Kinematics {
 public:
  /// Set-up: copies the geometry.
  explicit Kinematics(const RigGeometry& geometry);

  const RigGeometry& geometry() const noexcept { return geometry_; }
  const LegLimits& limits() const noexcept { return geometry_.limits; }

  /// Leg lengths l = F(x) [m] (eqs 2-4).
  void inverse(const Pose& x, LegVector& lengths) const noexcept;

  /// Twist Jacobian: ldot = J [v; omega] with v the platform-centre velocity and omega the angular
  /// velocity, both in the base frame. Row i = [u_i^T, ((R B_i) x u_i)^T]. Used for kappa (eqs 55-58).
  void twist_jacobian(const Pose& x, Mat6& J) const noexcept;

  /// Pose Jacobian: ldot = J xdot with xdot = [x', y', z', roll', pitch', yaw'] (eq 7). Equal to
  /// twist_jacobian * blockdiag(I, E(x)). Used for T'(s) = J(P) P'(s).
  void pose_jacobian(const Pose& x, Mat6& J) const noexcept;

  /// dJ/ds of the pose Jacobian along a path with P'(s) = dP: J'_s of eq 12.
  void pose_jacobian_derivative(const Pose& P, const Vec6& dP, Mat6& dJ) const noexcept;

  /// For the path point P(s) with P'(s) = dP and P''(s) = ddP: T = F(P), T' = J P',
  /// T'' = J P'' + J'_s P' (eqs 5-14), computed analytically in one pass (no Jacobian is formed).
  void path_derivatives(const Pose& P, const Vec6& dP, const Vec6& ddP, LegVector& T, LegVector& dT,
                        LegVector& ddT) const noexcept;

  /// True when every length is within [stroke_min, stroke_max] (inclusive).
  bool within_stroke(const LegVector& lengths) const noexcept;
  /// Per leg: bit i set when leg i is within stroke.
  unsigned stroke_mask(const LegVector& lengths) const noexcept;

  /// True when every joint deflection is within limits().joint_angle_max (always true when it is 0).
  bool within_joint_limits(const Pose& x) const noexcept;
  /// Largest joint deflection over the 12 joints at pose x [rad] (see LegLimits::joint_angle_max).
  double max_joint_angle(const Pose& x) const noexcept;

  /// Stroke and joint-angle limits both hold at pose x.
  bool feasible(const Pose& x) const noexcept;

  /// Joint axes against which joint deflection is measured: the neutral-pose leg direction at base joint i
  /// (base frame) and at platform joint i (platform frame). Unit vectors.
  const Vec3& base_joint_axis(std::size_t i) const noexcept { return base_axis_[i]; }
  const Vec3& platform_joint_axis(std::size_t i) const noexcept { return platform_axis_[i]; }

 private:
  RigGeometry geometry_;
  std::array<Vec3, kLegs> base_axis_;      // neutral leg direction at the base joint (base frame)
  std::array<Vec3, kLegs> platform_axis_;  // neutral leg direction at the platform joint (platform frame)
};

}  // namespace stewart
