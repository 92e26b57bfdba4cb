// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/kinematics/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace stewart {

Mat3 rotation_matrix(const Pose& x) noexcept {
  const double cr = std::cos(x[3]), sr = std::sin(x[3]);
  const double cp = std::cos(x[4]), sp = std::sin(x[4]);
  const double cy = std::cos(x[5]), sy = std::sin(x[5]);
  Mat3 R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

Mat3 euler_rate_matrix(const Pose& x) noexcept {
  const double cp = std::cos(x[4]), sp = std::sin(x[4]);
  const double cy = std::cos(x[5]), sy = std::sin(x[5]);
  Mat3 E;
  E << cy * cp, -sy, 0,  //
      sy * cp, cy, 0,    //
      -sp, 0, 1;
  return E;
}

Pose pose_from(const Vec3& position, const Mat3& R) noexcept {
  Pose x;
  x.head<3>() = position;
  x[3] = std::atan2(R(2, 1), R(2, 2));
  x[4] = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  x[5] = std::atan2(R(1, 0), R(0, 0));
  return x;
}

Kinematics::Kinematics(const RigGeometry& geometry) : geometry_(geometry) {
  const Mat3 R0 = rotation_matrix(geometry_.neutral_pose);
  const Vec3 p0 = geometry_.neutral_pose.head<3>();
  for (std::size_t i = 0; i < kLegs; ++i) {
    const Vec3 q = p0 + R0 * geometry_.platform_joints[i] - geometry_.base_joints[i];
    base_axis_[i] = q.normalized();
    platform_axis_[i] = R0.transpose() * base_axis_[i];
  }
}

void Kinematics::inverse(const Pose& x, LegVector& lengths) const noexcept {
  const Mat3 R = rotation_matrix(x);
  const Vec3 p = x.head<3>();
  for (std::size_t i = 0; i < kLegs; ++i) {
    lengths[i] = (p + R * geometry_.platform_joints[i] - geometry_.base_joints[i]).norm();
  }
}

void Kinematics::twist_jacobian(const Pose& x, Mat6& J) const noexcept {
  const Mat3 R = rotation_matrix(x);
  const Vec3 p = x.head<3>();
  for (std::size_t i = 0; i < kLegs; ++i) {
    const Vec3 Rb = R * geometry_.platform_joints[i];
    const Vec3 u = (p + Rb - geometry_.base_joints[i]).normalized();
    J.block<1, 3>(i, 0) = u.transpose();
    J.block<1, 3>(i, 3) = Rb.cross(u).transpose();
  }
}

void Kinematics::pose_jacobian(const Pose& x, Mat6& J) const noexcept {
  const Mat3 R = rotation_matrix(x);
  const Mat3 E = euler_rate_matrix(x);
  const Vec3 p = x.head<3>();
  for (std::size_t i = 0; i < kLegs; ++i) {
    const Vec3 Rb = R * geometry_.platform_joints[i];
    const Vec3 u = (p + Rb - geometry_.base_joints[i]).normalized();
    J.block<1, 3>(i, 0) = u.transpose();
    J.block<1, 3>(i, 3) = Rb.cross(u).transpose() * E;
  }
}

namespace {
// Columns of E and their path derivatives for Euler rates th' = [r', p', y'].
struct EulerRates {
  Vec3 c1, c2;    // Rz Ry e_x, Rz e_y (c3 = e_z)
  Vec3 dc1, dc2;  // d/ds of c1, c2
  Vec3 omega;     // E th'
};

EulerRates euler_rates(const Pose& P, const Vec6& dP) noexcept {
  const double cp = std::cos(P[4]), sp = std::sin(P[4]);
  const double cy = std::cos(P[5]), sy = std::sin(P[5]);
  EulerRates e;
  e.c1 = Vec3(cy * cp, sy * cp, -sp);
  e.c2 = Vec3(-sy, cy, 0);
  const Vec3 wz(0, 0, dP[5]);          // angular velocity of the Rz frame
  const Vec3 wzy = wz + dP[4] * e.c2;  // of the Rz Ry frame
  e.dc1 = wzy.cross(e.c1);
  e.dc2 = wz.cross(e.c2);
  e.omega = dP[3] * e.c1 + dP[4] * e.c2 + wz;
  return e;
}
}  // namespace

void Kinematics::pose_jacobian_derivative(const Pose& P, const Vec6& dP, Mat6& dJ) const noexcept {
  const Mat3 R = rotation_matrix(P);
  const EulerRates e = euler_rates(P, dP);
  Mat3 E, dE;
  E << e.c1, e.c2, Vec3::UnitZ();
  dE << e.dc1, e.dc2, Vec3::Zero();
  const Vec3 p = P.head<3>();
  const Vec3 dp = dP.head<3>();
  for (std::size_t i = 0; i < kLegs; ++i) {
    const Vec3 Rb = R * geometry_.platform_joints[i];
    const Vec3 q = p + Rb - geometry_.base_joints[i];
    const double l = q.norm();
    const Vec3 u = q / l;
    const Vec3 dRb = e.omega.cross(Rb);
    const Vec3 dq = dp + dRb;
    const Vec3 du = (dq - u * u.dot(dq)) / l;
    dJ.block<1, 3>(i, 0) = du.transpose();
    dJ.block<1, 3>(i, 3) = (dRb.cross(u) + Rb.cross(du)).transpose() * E + Rb.cross(u).transpose() * dE;
  }
}

void Kinematics::path_derivatives(const Pose& P, const Vec6& dP, const Vec6& ddP, LegVector& T, LegVector& dT,
                                  LegVector& ddT) const noexcept {
  const Mat3 R = rotation_matrix(P);
  const EulerRates e = euler_rates(P, dP);
  // omega' = E th'' + E' th'
  const Vec3 domega = ddP[3] * e.c1 + ddP[4] * e.c2 + Vec3(0, 0, ddP[5]) + dP[3] * e.dc1 + dP[4] * e.dc2;
  const Vec3 p = P.head<3>();
  const Vec3 dp = dP.head<3>();
  const Vec3 ddp = ddP.head<3>();
  for (std::size_t i = 0; i < kLegs; ++i) {
    const Vec3 Rb = R * geometry_.platform_joints[i];
    const Vec3 q = p + Rb - geometry_.base_joints[i];
    const double l = q.norm();
    const Vec3 u = q / l;
    const Vec3 wRb = e.omega.cross(Rb);
    const Vec3 dq = dp + wRb;
    const Vec3 ddq = ddp + domega.cross(Rb) + e.omega.cross(wRb);
    const double dl = u.dot(dq);
    T[i] = l;
    dT[i] = dl;
    ddT[i] = (dq.squaredNorm() - dl * dl) / l + u.dot(ddq);
  }
}

bool Kinematics::within_stroke(const LegVector& lengths) const noexcept {
  return stroke_mask(lengths) == 0x3fu;
}

unsigned Kinematics::stroke_mask(const LegVector& lengths) const noexcept {
  unsigned mask = 0;
  for (std::size_t i = 0; i < kLegs; ++i) {
    // written so that NaN is outside
    if (lengths[i] >= geometry_.limits.stroke_min && lengths[i] <= geometry_.limits.stroke_max)
      mask |= 1u << i;
  }
  return mask;
}

double Kinematics::max_joint_angle(const Pose& x) const noexcept {
  const Mat3 R = rotation_matrix(x);
  const Vec3 p = x.head<3>();
  double worst_cos = 1;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const Vec3 u = (p + R * geometry_.platform_joints[i] - geometry_.base_joints[i]).normalized();
    worst_cos = std::min(worst_cos, u.dot(base_axis_[i]));
    worst_cos = std::min(worst_cos, (R.transpose() * u).dot(platform_axis_[i]));
  }
  return std::acos(std::clamp(worst_cos, -1.0, 1.0));
}

bool Kinematics::within_joint_limits(const Pose& x) const noexcept {
  return geometry_.limits.joint_angle_max <= 0 || max_joint_angle(x) <= geometry_.limits.joint_angle_max;
}

bool Kinematics::feasible(const Pose& x) const noexcept {
  LegVector l;
  inverse(x, l);
  return within_stroke(l) && within_joint_limits(x);
}

}  // namespace stewart
