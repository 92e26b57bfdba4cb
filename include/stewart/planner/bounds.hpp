// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Bounds generator (paper eqs 15-24, 59-60): the leg velocity and acceleration limits mapped into the
// path-parameter space through T'(s) and T''(s). All functions are noexcept, allocation-free, RT-safe.

#include "stewart/types.hpp"

namespace stewart::planner {

/// |T'_i| below this counts as zero (the leg does not move with s) [m per unit s].
inline constexpr double kZeroTangent = 1e-12;
/// Finite stand-ins for "no bound", so that the filter never sees infinities.
inline constexpr double kNoVelocityBound = 1e6;      ///< [1/s]
inline constexpr double kNoAccelerationBound = 1e9;  ///< [1/s^2]

/// Path-parameter bounds at one state (s, sdot). Units: s is dimensionless, so [1/s] and [1/s^2].
struct PathBounds {
  double v_plus = 0;   ///< v+ (eqs 15-17): largest sdot keeping every |ldot_i| <= limit
  double va_plus = 0;  ///< va+ (eq 59): largest sdot at which sddot = 0 keeps every |lddot_i| <= limit
  double V_plus = 0;   ///< joined bound V+ = min(v+, va+) (eq 60)
  double a_minus = 0;  ///< a- (eqs 21, 23) at the given sdot
  double a_plus = 0;   ///< a+ (eqs 20, 22) at the given sdot
  bool feasible() const noexcept { return a_minus <= a_plus; }
};

/// Fraction of va+ the planner moves at: at va+ a turning leg (T'_i ~ 0) uses its whole acceleration
/// limit for T''_i sdot^2, and where va+ falls along the path a- turns positive (the path must speed up
/// while it has to slow down: a dead end). At 0.95 va+ a tenth of the limit stays for braking.
inline constexpr double kCurvatureSpeedFraction = 0.95;

/// The speed bound the planner follows: min(v+, kCurvatureSpeedFraction va+) [1/s].
inline double planned_speed_bound(const PathBounds& b) noexcept {
  return b.v_plus < kCurvatureSpeedFraction * b.va_plus ? b.v_plus : kCurvatureSpeedFraction * b.va_plus;
}

/// Bounds from T'(s) = dT, T''(s) = ddT at path speed sdot, for symmetric leg limits |ldot| <= v_limit
/// [m/s], |lddot| <= a_limit [m/s^2]. RT-safe.
PathBounds compute_bounds(const LegVector& dT, const LegVector& ddT, double sdot, double v_limit,
                          double a_limit) noexcept;

/// Leg accelerations lddot = T' sddot + T'' sdot^2 (eq 14) [m/s^2]. RT-safe.
inline LegVector leg_accelerations(const LegVector& dT, const LegVector& ddT, double sdot, double sddot) noexcept {
  return dT * sddot + ddT * (sdot * sdot);
}

/// The path acceleration that minimises the worst leg acceleration max_i |T'_i a + T''_i sdot^2| (the
/// least-violation policy used when a+ < a-: no acceleration satisfies every leg). Exact minimiser of the
/// convex piecewise-linear function, found among the pairwise crossings of its 12 lines. RT-safe.
double least_violation_acceleration(const LegVector& dT, const LegVector& ddT, double sdot) noexcept;

/// max_i |lddot_i| / a_limit for the path acceleration sddot (1 = at the limit). RT-safe.
double acceleration_ratio(const LegVector& dT, const LegVector& ddT, double sdot, double sddot,
                          double a_limit) noexcept;

}  // namespace stewart::planner
