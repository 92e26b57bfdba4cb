// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/braking_profile.hpp"

#include <algorithm>
#include <cmath>

#include "stewart/planner/bounds.hpp"

namespace stewart::planner {

void BrakingProfile::build(const LocalPath& path, const Kinematics& kin, double s_a, double s_b, double margin,
                           int nodes, double limit_scale) noexcept {
  n_ = std::clamp(nodes, 2, kMaxNodes);
  s_a_ = s_a;
  s_b_ = std::max(s_b, s_a);
  const double h = (s_b_ - s_a_) / (n_ - 1);
  for (int i = 0; i < n_; ++i) {
    s_[i] = i + 1 == n_ ? s_b_ : s_a_ + i * h;
    PathPoint p;
    path.eval(s_[i], p);
    LegVector T;
    kin.path_derivatives(p.pose, p.d1, p.d2, T, dT_[i], ddT_[i]);
  }
  backward_pass(kin, margin, limit_scale);
}

void BrakingProfile::build_adaptive(const LocalPath& path, const Kinematics& kin, double s_a, double s_b,
                                    double margin, double leg_step) noexcept {
  s_a_ = s_a;
  s_b_ = std::max(s_b, s_a);
  PathPoint p;
  LegVector T;
  double s = s_a_;
  n_ = 0;
  while (true) {
    s_[n_] = s;
    path.eval(s, p);
    kin.path_derivatives(p.pose, p.d1, p.d2, T, dT_[n_], ddT_[n_]);
    ++n_;
    if (s >= s_b_ || n_ == kMaxNodes) break;
    const double tangent = std::max(dT_[n_ - 1].cwiseAbs().maxCoeff(), kZeroTangent);
    s = std::min(s_b_, s + std::min(leg_step / tangent, kMaxAdaptiveStep));
  }
  // Out of nodes before the end of the known path: the last node is treated as the end (at rest),
  // which only makes the profile more cautious.
  s_b_ = s_[n_ - 1];
  if (n_ < 2) {
    s_[1] = s_[0];
    dT_[1] = dT_[0];
    ddT_[1] = ddT_[0];
    n_ = 2;
  }
  backward_pass(kin, margin, 1.0);
}

void BrakingProfile::backward_pass(const Kinematics& kin, double margin, double limit_scale) noexcept {
  LegLimits lim = kin.limits();
  lim.velocity *= limit_scale;
  lim.acceleration *= limit_scale;
  v2_[n_ - 1] = 0.0;
  for (int i = n_ - 2; i >= 0; --i) {
    const double h = s_[i + 1] - s_[i];
    const LegVector& dT = dT_[i];
    const LegVector& ddT = ddT_[i];
    // Largest speed v at s_i from which braking over [s_i, s_i+1] reaches v_next: v^2 <= v_next^2 +
    // 2 margin D h, with D the smaller of the decelerations at the two ends of the speed range (the
    // T'' sdot^2 term makes it speed dependent; it is monotonic in sdot^2 for each leg, so the extreme
    // is at an end). Bisection on v in [v_next, planned_speed_bound].
    const double v_next = std::sqrt(v2_[i + 1]);
    const PathBounds slow = compute_bounds(dT, ddT, v_next, lim.velocity, lim.acceleration);
    const double d_slow = std::max(0.0, -slow.a_minus);
    auto reachable = [&](double v) {
      const PathBounds fast = compute_bounds(dT, ddT, v, lim.velocity, lim.acceleration);
      const double d = std::min(d_slow, std::max(0.0, -fast.a_minus));
      return v * v <= v2_[i + 1] + 2.0 * margin * d * h;
    };
    // The cap is the smaller of the bounds at both ends of the interval (a drop of va+ between two
    // nodes is then seen from the node before it).
    const PathBounds next_rest = compute_bounds(dT_[i + 1], ddT_[i + 1], 0.0, lim.velocity, lim.acceleration);
    const double cap = std::min(planned_speed_bound(slow), planned_speed_bound(next_rest));
    cap_[i] = cap;
    if (i + 2 == n_) cap_[i + 1] = cap;
    double lo = v_next, hi = std::max(v_next, cap);
    if (reachable(hi)) {
      lo = hi;
    } else {
      for (int it = 0; it < kBisections; ++it) {
        const double mid = 0.5 * (lo + hi);
        (reachable(mid) ? lo : hi) = mid;
      }
    }
    v2_[i] = std::min(lo * lo, cap * cap);
  }
}

double BrakingProfile::min_cap(double a, double b) const noexcept {
  if (n_ == 0) return kNoVelocityBound;
  const double* first = std::upper_bound(s_.data(), s_.data() + n_, a);
  const double* last = std::upper_bound(s_.data(), s_.data() + n_, b);
  const int i0 = std::clamp(static_cast<int>(first - s_.data()) - 1, 0, n_ - 1);
  const int i1 = std::clamp(static_cast<int>(last - s_.data()) - 1, i0, n_ - 1);
  double cap = kNoVelocityBound;
  for (int i = i0; i <= i1; ++i) cap = std::min(cap, cap_[i]);
  return cap;
}

double BrakingProfile::limit(double s) const noexcept {
  if (n_ == 0 || s < s_a_) return kNoVelocityBound;
  if (s >= s_b_) return 0.0;
  const double* hi = std::upper_bound(s_.data(), s_.data() + n_, s);
  const int i = std::clamp(static_cast<int>(hi - s_.data()) - 1, 0, n_ - 2);
  const double h = s_[i + 1] - s_[i];
  const double f = h > 0 ? (s - s_[i]) / h : 1.0;
  return std::sqrt(std::max(0.0, (1.0 - f) * v2_[i] + f * v2_[i + 1]));
}

}  // namespace stewart::planner
