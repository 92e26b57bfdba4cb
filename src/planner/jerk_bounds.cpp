// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/jerk_bounds.hpp"

#include <algorithm>
#include <cmath>

#include "stewart/planner/bounds.hpp"

namespace stewart::planner {

namespace {

LegVector second_derivative_at(const LocalPath& path, const Kinematics& kin, double s) noexcept {
  PathPoint p;
  path.eval(s, p);
  LegVector T, dT, ddT;
  kin.path_derivatives(p.pose, p.d1, p.d2, T, dT, ddT);
  return ddT;
}

/// The part of l'''_i that s''' cannot change: 3 T'' s' s'' + T''' s'^3 [m/s^3].
LegVector jerk_offsets(const LegVector& ddT, const LegVector& dddT, double sdot, double sddot) noexcept {
  return ddT * (3.0 * sdot * sddot) + dddT * (sdot * sdot * sdot);
}

}  // namespace

LegVector path_third_derivative(const LocalPath& path, const Kinematics& kin, double s, double h) noexcept {
  const double lo = path.s_begin(), hi = path.s_end();
  if (!(hi - lo > 2.0 * h)) return LegVector::Zero();  // a hold (or a path shorter than the stencil)
  s = std::clamp(s, lo, hi);
  if (s - h < lo) {  // forward: (-3 f0 + 4 f1 - f2) / 2h
    return (-3.0 * second_derivative_at(path, kin, s) + 4.0 * second_derivative_at(path, kin, s + h) -
            second_derivative_at(path, kin, s + 2.0 * h)) / (2.0 * h);
  }
  if (s + h > hi) {  // backward: (3 f0 - 4 f-1 + f-2) / 2h
    return (3.0 * second_derivative_at(path, kin, s) - 4.0 * second_derivative_at(path, kin, s - h) +
            second_derivative_at(path, kin, s - 2.0 * h)) / (2.0 * h);
  }
  return (second_derivative_at(path, kin, s + h) - second_derivative_at(path, kin, s - h)) / (2.0 * h);
}

LegVector path_third_derivative_from(const LocalPath& path, const Kinematics& kin, double s,
                                     const LegVector& ddT_at_s, double h) noexcept {
  if (!(path.s_end() - path.s_begin() > h)) return LegVector::Zero();  // a hold (or shorter than the step)
  if (s + h <= path.s_end()) return (second_derivative_at(path, kin, s + h) - ddT_at_s) / h;
  return (ddT_at_s - second_derivative_at(path, kin, s - h)) / h;
}

LegVector path_third_derivative_worse_side(const LocalPath& path, const Kinematics& kin, double s,
                                           const LegVector& ddT_at_s, double h) noexcept {
  if (!(path.s_end() - path.s_begin() > h)) return LegVector::Zero();  // a hold (or shorter than the step)
  LegVector worse = LegVector::Zero();
  if (s + h <= path.s_end()) worse = ((second_derivative_at(path, kin, s + h) - ddT_at_s) / h).cwiseAbs();
  if (s - h >= path.s_begin())
    worse = worse.cwiseMax(((ddT_at_s - second_derivative_at(path, kin, s - h)) / h).cwiseAbs());
  return worse;
}

JerkBounds compute_jerk_bounds(const LegVector& dT, const LegVector& ddT, const LegVector& dddT, double sdot,
                               double sddot, double j_limit) noexcept {
  JerkBounds b;
  if (!(j_limit < kNoJerkBound)) return b;  // no jerk limit (also infinity)
  const LegVector c = jerk_offsets(ddT, dddT, sdot, sddot);
  for (int i = 0; i < 6; ++i) {
    const double t1 = dT[i];
    if (std::abs(t1) <= kZeroTangent) continue;
    // l'''_i = t1 j + c_i within [-j_limit, j_limit].
    const double up = (j_limit - c[i]) / t1;
    const double down = (-j_limit - c[i]) / t1;
    b.j_plus = std::min(b.j_plus, t1 > 0 ? up : down);
    b.j_minus = std::max(b.j_minus, t1 > 0 ? down : up);
  }
  return b;
}

double least_violation_jerk(const LegVector& dT, const LegVector& ddT, const LegVector& dddT, double sdot,
                            double sddot) noexcept {
  // max_i |T'_i j + c_i| has the form least_violation_acceleration minimises, max_i |T'_i a + T''_i sdot^2|,
  // with sdot = 1 and T'' replaced by the offsets c.
  return least_violation_acceleration(dT, jerk_offsets(ddT, dddT, sdot, sddot), 1.0);
}

double jerk_ratio(const LegVector& dT, const LegVector& ddT, const LegVector& dddT, double sdot, double sddot,
                  double sdddot, double j_limit) noexcept {
  return leg_jerks(dT, ddT, dddT, sdot, sddot, sdddot).cwiseAbs().maxCoeff() / j_limit;
}

}  // namespace stewart::planner
