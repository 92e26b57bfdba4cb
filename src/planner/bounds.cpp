// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/bounds.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace stewart::planner {

PathBounds compute_bounds(const LegVector& dT, const LegVector& ddT, double sdot, double v_limit,
                          double a_limit) noexcept {
  PathBounds b;
  double max_tangent = 0;    // max |T'_i|: v+ = v_limit / max |T'_i| (eqs 15, 17 for symmetric limits)
  double max_curvature = 0;  // max |T''_i|: va+ = sqrt(a_limit / max |T''_i|) (eq 59, symmetric limits)
  double a_plus = kNoAccelerationBound;
  double a_minus = -kNoAccelerationBound;
  const double sdot2 = sdot * sdot;
  for (int i = 0; i < 6; ++i) {
    const double t1 = dT[i];
    const double c = ddT[i] * sdot2;  // the part of lddot_i that the path acceleration cannot change
    max_tangent = std::max(max_tangent, std::abs(t1));
    max_curvature = std::max(max_curvature, std::abs(ddT[i]));
    if (std::abs(t1) <= kZeroTangent) continue;  // eqs 20-21: +-infinity; the leg is bounded through va+
    // lddot_i = t1 a + c must lie in [-a_limit, a_limit] (eq 19).
    const double hi = (a_limit - c) / t1;
    const double lo = (-a_limit - c) / t1;
    if (t1 > 0) {
      a_plus = std::min(a_plus, hi);
      a_minus = std::max(a_minus, lo);
    } else {
      a_plus = std::min(a_plus, lo);
      a_minus = std::max(a_minus, hi);
    }
  }
  b.v_plus = max_tangent > kZeroTangent ? std::min(kNoVelocityBound, v_limit / max_tangent) : kNoVelocityBound;
  // Zero path acceleration is feasible for leg i iff |T''_i| sdot^2 <= a_limit: with symmetric limits the
  // sign-aware conditions a_i+ >= 0 and a_i- <= 0 of eq 59 reduce to this one.
  b.va_plus = max_curvature > 0 ? std::min(kNoVelocityBound, std::sqrt(a_limit / max_curvature)) : kNoVelocityBound;
  b.V_plus = std::min(b.v_plus, b.va_plus);
  b.a_plus = a_plus;
  b.a_minus = a_minus;
  return b;
}

double least_violation_acceleration(const LegVector& dT, const LegVector& ddT, double sdot) noexcept {
  // f(a) = max_i |dT_i a + c_i| is convex and piecewise linear; its minimum lies where two of the lines
  // +-(dT_i a + c_i) cross (or where one line is zero, if it alone is the maximum). Check every crossing.
  const double sdot2 = sdot * sdot;
  std::array<double, 12> slope{}, offset{};
  for (int i = 0; i < 6; ++i) {
    slope[2 * i] = dT[i];
    offset[2 * i] = ddT[i] * sdot2;
    slope[2 * i + 1] = -dT[i];
    offset[2 * i + 1] = -ddT[i] * sdot2;
  }
  auto f = [&](double a) {
    double worst = 0;
    for (int i = 0; i < 12; ++i) worst = std::max(worst, slope[i] * a + offset[i]);
    return worst;
  };
  double best_a = 0;
  double best_f = f(0.0);
  for (int i = 0; i < 12; ++i) {
    if (std::abs(slope[i]) > kZeroTangent) {
      const double a = -offset[i] / slope[i];
      const double v = f(a);
      if (v < best_f) best_f = v, best_a = a;
    }
    for (int j = i + 1; j < 12; ++j) {
      const double ds = slope[i] - slope[j];
      if (std::abs(ds) <= kZeroTangent) continue;
      const double a = (offset[j] - offset[i]) / ds;
      const double v = f(a);
      if (v < best_f) best_f = v, best_a = a;
    }
  }
  return best_a;
}

double acceleration_ratio(const LegVector& dT, const LegVector& ddT, double sdot, double sddot,
                          double a_limit) noexcept {
  return leg_accelerations(dT, ddT, sdot, sddot).cwiseAbs().maxCoeff() / a_limit;
}

}  // namespace stewart::planner
