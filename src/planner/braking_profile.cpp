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
  h_ = (s_b_ - s_a_) / (n_ - 1);
  LegLimits lim = kin.limits();
  lim.velocity *= limit_scale;
  lim.acceleration *= limit_scale;
  v2_[n_ - 1] = 0.0;
  PathPoint p;
  LegVector T, dT, ddT;
  for (int i = n_ - 2; i >= 0; --i) {
    path.eval(s_a_ + i * h_, p);
    kin.path_derivatives(p.pose, p.d1, p.d2, T, dT, ddT);
    // Largest speed v at s_i from which braking over [s_i, s_i+1] reaches v_next: v^2 <= v_next^2 +
    // 2 margin D h, with D the smaller of the decelerations at the two ends of the speed range (the
    // T'' sdot^2 term makes it speed dependent; it is monotonic in sdot^2 for each leg, so the extreme
    // is at an end). Bisection on v in [v_next, V+].
    const double v_next = std::sqrt(v2_[i + 1]);
    const PathBounds slow = compute_bounds(dT, ddT, v_next, lim.velocity, lim.acceleration);
    const double d_slow = std::max(0.0, -slow.a_minus);
    auto reachable = [&](double v) {
      const PathBounds fast = compute_bounds(dT, ddT, v, lim.velocity, lim.acceleration);
      const double d = std::min(d_slow, std::max(0.0, -fast.a_minus));
      return v * v <= v2_[i + 1] + 2.0 * margin * d * h_;
    };
    double lo = v_next, hi = std::max(v_next, slow.V_plus);
    if (reachable(hi)) {
      lo = hi;
    } else {
      for (int it = 0; it < 10; ++it) {  // 0.1 % of the range: enough next to the margin
        const double mid = 0.5 * (lo + hi);
        (reachable(mid) ? lo : hi) = mid;
      }
    }
    const double cap = slow.V_plus * slow.V_plus;
    v2_[i] = std::min(lo * lo, cap);
  }
}

double BrakingProfile::limit(double s) const noexcept {
  if (n_ == 0 || s < s_a_) return kNoVelocityBound;
  if (s >= s_b_ || h_ <= 0) return 0.0;
  const double x = (s - s_a_) / h_;
  const int i = std::min(static_cast<int>(x), n_ - 2);
  const double f = x - i;
  return std::sqrt(std::max(0.0, (1.0 - f) * v2_[i] + f * v2_[i + 1]));
}

}  // namespace stewart::planner
