// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The closed-form jerk-limited rest-to-rest minimum time in one dimension (the symmetric double-S
// profile of Biagiotti and Melchiorri, Trajectory Planning for Automatic Machines and Robots,
// Springer 2008, sec. 3.4, zero boundary velocities): the reference of the jerk filter's and the
// jerk-limited planner's arrival times.

#include <cmath>

namespace stewart::test {

/// Closed-form minimum time of a rest-to-rest move over d with |v| <= v, |a| <= a, |j| <= j (the
/// symmetric double-S profile: jerk phases tj, acceleration phase ta, cruise d / v - ta) [s].
struct DoubleS {
  double tj = 0, ta = 0, tv = 0;  // jerk phase, acceleration phase (incl. its jerk phases), cruise
  double total() const { return 2 * ta + tv; }
};
inline DoubleS double_s(double d, double v, double a, double j) {
  DoubleS p;
  // Peak speed v reached: acceleration a reached iff v j >= a^2.
  p.tj = v * j >= a * a ? a / j : std::sqrt(v / j);
  p.ta = v * j >= a * a ? p.tj + v / a : 2 * p.tj;
  p.tv = d / v - p.ta;
  if (p.tv >= 0) return p;
  // No cruise: d = vp ta with vp = a (ta - tj) (a reached) or, a not reached, d = 2 j tj^3.
  p.tv = 0;
  p.tj = a / j;
  p.ta = 0.5 * (p.tj + std::sqrt(p.tj * p.tj + 4 * d / a));
  if (p.ta < 2 * p.tj) {
    p.tj = std::cbrt(d / (2 * j));
    p.ta = 2 * p.tj;
  }
  return p;
}

/// Distance covered by that profile, integrating its seven constant-jerk pieces exactly.
inline double double_s_distance(const DoubleS& p, double j) {
  const double tc = p.ta - 2 * p.tj;  // constant acceleration part
  const double pieces[7][2] = {{j, p.tj}, {0, tc}, {-j, p.tj}, {0, p.tv}, {-j, p.tj}, {0, tc}, {j, p.tj}};
  double s = 0, v = 0, a = 0;
  for (const auto& q : pieces) {
    const double jj = q[0], t = q[1];
    s += v * t + a * t * t / 2 + jj * t * t * t / 6;
    v += a * t + jj * t * t / 2;
    a += jj * t;
  }
  return s;
}

}  // namespace stewart::test
