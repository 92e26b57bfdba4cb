// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/kinematics/condition_number.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stewart {

namespace {

constexpr int kN = 6;

// Householder reduction of the symmetric matrix a (full storage, destroyed) to tridiagonal form:
// diagonal d, off-diagonal e. Same eigenvalues. Fixed 6x6 loops, no allocation.
void tridiagonalize(double a[kN][kN], double d[kN], double e[kN - 1]) noexcept {
  for (int k = 0; k < kN - 2; ++k) {
    d[k] = a[k][k];
    double alpha2 = 0;
    for (int i = k + 1; i < kN; ++i) alpha2 += a[i][k] * a[i][k];
    const double x0 = a[k + 1][k];
    const double alpha = x0 > 0 ? -std::sqrt(alpha2) : std::sqrt(alpha2);
    e[k] = alpha;
    double v[kN];
    for (int i = k + 1; i < kN; ++i) v[i] = a[i][k];
    v[k + 1] -= alpha;
    const double vnorm2 = alpha2 - x0 * x0 + v[k + 1] * v[k + 1];
    if (!(vnorm2 > 0)) continue;  // column already reduced
    // H = I - beta v v^T;  A <- H A H = A - v w^T - w v^T with w = p - (beta/2)(p.v) v, p = beta A v
    const double beta = 2 / vnorm2;
    double p[kN], pv = 0;
    for (int i = k + 1; i < kN; ++i) {
      double s = 0;
      for (int j = k + 1; j < kN; ++j) s += a[i][j] * v[j];
      p[i] = beta * s;
      pv += p[i] * v[i];
    }
    const double half = beta / 2 * pv;
    for (int i = k + 1; i < kN; ++i) p[i] -= half * v[i];
    for (int i = k + 1; i < kN; ++i)
      for (int j = k + 1; j < kN; ++j) a[i][j] -= v[i] * p[j] + p[i] * v[j];
  }
  d[kN - 2] = a[kN - 2][kN - 2];
  d[kN - 1] = a[kN - 1][kN - 1];
  e[kN - 2] = a[kN - 1][kN - 2];
}

// The eigenvalue of the unreduced symmetric tridiagonal block (d, e2 = squared off-diagonal, size m) nearest
// to x, for x outside the spectrum (above the largest or below the smallest eigenvalue): Laguerre's method
// on the characteristic polynomial (three-term recurrence). For a real-rooted polynomial it converges
// monotonically from there, cubically to a simple root; a handful of iterations in practice.
double extreme_eigenvalue(const double* d, const double* e2, int m, double x) noexcept {
  for (int it = 0; it < 60; ++it) {
    double p0 = 1, p1 = d[0] - x, dp0 = 0, dp1 = -1, ddp0 = 0, ddp1 = 0;
    for (int k = 1; k < m; ++k) {
      const double a = d[k] - x;
      const double p2 = a * p1 - e2[k - 1] * p0;
      const double dp2 = a * dp1 - p1 - e2[k - 1] * dp0;
      const double ddp2 = a * ddp1 - 2 * dp1 - e2[k - 1] * ddp0;
      p0 = p1, p1 = p2, dp0 = dp1, dp1 = dp2, ddp0 = ddp1, ddp1 = ddp2;
    }
    if (p1 == 0) return x;
    const double G = dp1 / p1, H = G * G - ddp1 / p1;
    const double disc = std::sqrt(std::max(0.0, (m - 1) * (m * H - G * G)));
    const double step = m / (G >= 0 ? G + disc : G - disc);
    if (!std::isfinite(step)) return x;
    x -= step;
    if (std::abs(step) <= 1e-15 * std::abs(x)) return x;
  }
  return x;
}

}  // namespace

double characteristic_length(const Mat6& J) noexcept {
  const double rot = J.rightCols<3>().squaredNorm();
  return rot > 0 ? std::sqrt(J.leftCols<3>().squaredNorm() / rot) : std::numeric_limits<double>::infinity();
}

double condition_number(const Mat6& J) noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double lc = characteristic_length(J);
  if (!std::isfinite(lc) || !J.allFinite()) return kInf;
  Mat6 Jn = J;
  Jn.rightCols<3>() *= lc;
  // kappa^2 = lambda_max / lambda_min of M = Jn^T Jn. Only the two extreme eigenvalues are needed: reduce M
  // to tridiagonal form and find them by Laguerre iteration, several times faster than a general
  // eigensolver or SVD (the benchmark's target is 2 us for the whole per-cycle kinematics). Squaring costs
  // precision only for kappa beyond ~1e6, which is reported as singular.
  const Mat6 M = Jn.transpose() * Jn;
  const double trace = M.trace();
  if (!(trace > 0)) return kInf;
  double a[kN][kN], d[kN], e[kN - 1], e2[kN - 1];
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) a[i][j] = M(i, j) / trace;  // eigenvalues in [0, 1]
  tridiagonalize(a, d, e);
  for (int k = 0; k < kN - 1; ++k) e2[k] = e[k] * e[k];

  // Split at negligible off-diagonals (symmetric poses give repeated eigenvalues, which an unreduced
  // tridiagonal cannot have) and take the extremes over the blocks.
  double lo = kInf, hi = -kInf;
  int start = 0;
  for (int k = 0; k < kN; ++k) {
    if (k < kN - 1 && std::abs(e[k]) > 1e-15 * (std::abs(d[k]) + std::abs(d[k + 1]))) continue;
    const int m = k - start + 1;
    if (m == 1) {
      lo = std::min(lo, d[start]);
      hi = std::max(hi, d[start]);
    } else {
      double upper = -kInf, lower = kInf;  // Gershgorin bounds of the block
      for (int i = start; i <= k; ++i) {
        const double r = (i > start ? std::abs(e[i - 1]) : 0.0) + (i < k ? std::abs(e[i]) : 0.0);
        upper = std::max(upper, d[i] + r);
        lower = std::min(lower, d[i] - r);
      }
      hi = std::max(hi, extreme_eigenvalue(d + start, e2 + start, m, upper));
      lo = std::min(lo, extreme_eigenvalue(d + start, e2 + start, m, lower));
    }
    start = k + 1;
  }
  // Below ~1e-12 of the largest the smallest eigenvalue is rounding noise (kappa > 1e6): singular.
  if (!(lo > 1e-12 * hi)) return kInf;
  return std::sqrt(hi / lo);
}

}  // namespace stewart
