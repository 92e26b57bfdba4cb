// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Jerk bounds on the path parameter: the per-leg jerk limit |l'''_i| <= J mapped into bounds on s'''
// through the third-order mapping (the time derivative of eq 14)
//   l''' = T'(s) s''' + 3 T''(s) s' s'' + T'''(s) s'^3,
// the same way bounds.hpp maps the acceleration limit through l'' = T' s'' + T'' s'^2. The path
// exposes P, P', P'' only, so T''' is taken by central differences of the analytic T'' in s.
// All functions are noexcept and allocation-free (RT-safe).

#include "stewart/types.hpp"

#include "stewart/kinematics/kinematics.hpp"
#include "stewart/planner/path.hpp"

namespace stewart::planner {

/// Stand-in for "no jerk bound" [1/s^3], finite so that the filter never sees infinities.
inline constexpr double kNoJerkBound = 1e12;

/// Step in s of the central difference of T'' giving T''' [-]. T'' is analytic (round-off ~1e-16
/// relative), so the error is ~1e-12 / h from round-off plus h^2 / 6 |T^(5)| from truncation.
inline constexpr double kThirdDerivativeStep = 1e-4;

/// Bounds on s''' at one state (s, s', s'') [1/s^3].
struct JerkBounds {
  double j_minus = -kNoJerkBound;
  double j_plus = kNoJerkBound;
  bool feasible() const noexcept { return j_minus <= j_plus; }
};

/// T'''(s) [m] by central differences of T'' over [s - h, s + h], one-sided (second order) within h of
/// either end of the path. Where P''' jumps (the joins of a stream's B-spline segments) it returns
/// the mean of the two sides. Costs two (one-sided: two) extra path and kinematics evaluations. RT-safe.
LegVector path_third_derivative(const LocalPath& path, const Kinematics& kin, double s,
                                double h = kThirdDerivativeStep) noexcept;

/// T'''(s) [m] by the one-sided difference (T''(s + h) - T''(s)) / h from a T''(s) already known
/// (backward within h of the end of the path): one extra path and kinematics evaluation instead of
/// two, at a truncation error of h / 2 |T''''|, about 1e-4 relative. For the many nodes of a braking
/// profile, whose T'' the profile holds; a single state uses path_third_derivative. RT-safe.
LegVector path_third_derivative_from(const LocalPath& path, const Kinematics& kin, double s,
                                     const LegVector& ddT_at_s, double h = kThirdDerivativeStep) noexcept;

/// |T'''| [m] leg by leg on the worse of the two sides of s: the larger of the one-sided differences
/// (T''(s + h) - T''(s)) / h and (T''(s) - T''(s - h)) / h, from a T''(s) already known (one side
/// only within h of an end of the path). At a join of a stream's B-spline segments, where P''' jumps,
/// this is the larger of the two segments' (the central difference gives their mean, which can be far
/// below one of them). Two extra path and kinematics evaluations, as path_third_derivative. RT-safe.
LegVector path_third_derivative_worse_side(const LocalPath& path, const Kinematics& kin, double s,
                                           const LegVector& ddT_at_s, double h = kThirdDerivativeStep) noexcept;

/// Leg jerks l''' = T' s''' + 3 T'' s' s'' + T''' s'^3 [m/s^3]. RT-safe.
inline LegVector leg_jerks(const LegVector& dT, const LegVector& ddT, const LegVector& dddT, double sdot,
                           double sddot, double sdddot) noexcept {
  return dT * sdddot + ddT * (3.0 * sdot * sddot) + dddT * (sdot * sdot * sdot);
}

/// Bounds on s''' keeping every |l'''_i| <= j_limit [m/s^3] at path velocity sdot and acceleration
/// sddot. A leg with |T'_i| <= kZeroTangent cannot be changed by s''' and bounds nothing (its jerk is
/// 3 T'' s' s'' + T''' s'^3; jerk_ratio tells whether it is within the limit). j_limit = infinity gives
/// +-kNoJerkBound. RT-safe.
JerkBounds compute_jerk_bounds(const LegVector& dT, const LegVector& ddT, const LegVector& dddT, double sdot,
                               double sddot, double j_limit) noexcept;

/// The s''' that minimises the worst leg jerk max_i |l'''_i| (used when j_plus < j_minus). RT-safe.
double least_violation_jerk(const LegVector& dT, const LegVector& ddT, const LegVector& dddT, double sdot,
                            double sddot) noexcept;

/// max_i |l'''_i| / j_limit (1 = at the limit). RT-safe.
double jerk_ratio(const LegVector& dT, const LegVector& ddT, const LegVector& dddT, double sdot, double sddot,
                  double sdddot, double j_limit) noexcept;

}  // namespace stewart::planner
