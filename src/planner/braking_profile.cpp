// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/braking_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stewart/planner/bounds.hpp"
#include "stewart/planner/jerk_bounds.hpp"

namespace stewart::planner {

namespace {

// Deceleration available at x = sdot^2 [1/s^2] from a point's leg lines (BrakingProfile::Lines):
// max(0, min_j (A / |T'_j| + (T''_j / T'_j) x)) (kNoVelocityBound when no leg has |T'_j| > kZeroTangent).
double deceleration_at(const BrakingProfile::Lines& lines, double x) noexcept {
  double least = kNoVelocityBound;
  for (int j = 0; j < 6; ++j) least = std::min(least, lines.rest[j] + lines.slope[j] * x);
  return std::max(0.0, least);
}

// Braking over a reach [1/s^2 per (1/s^2)] = 2 margin h from x to x_next = sdot^2 at the interval's
// end within one point's deceleration at the fast end: the largest x <= x_max with x <= x_next + reach
// (rest_j + slope_j x) on every leg (the first crossing of a leg's line; x - reach D(x) is convex, so the
// condition holds on an interval of x from x_next on). A line is divided out only where it binds below
// x_max.
double reach_within_lines(const BrakingProfile::Lines& lines, double x_next, double reach,
                          double x_max) noexcept {
  if (!(reach > 0)) return x_max;  // (an interval of no length)
  for (int j = 0; j < 6; ++j) {
    const double gain = 1.0 - reach * lines.slope[j];    // x gain <= x_next + reach A / |T'_j|
    const double room = x_next + reach * lines.rest[j];  // (infinite for a leg that does not move)
    if (gain > 0 && x_max * gain > room) x_max = room / gain;
  }
  return x_max;
}

double rest_bound(const LegVector& dT, const LegVector& ddT, const LegLimits& lim) noexcept {
  return planned_speed_bound(compute_bounds(dT, ddT, 0.0, lim.velocity, lim.acceleration));
}

}  // namespace

void BrakingProfile::build(const LocalPath& path, const Kinematics& kin, double s_a, double s_b, double margin,
                           int nodes, double limit_scale) noexcept {
  n_ = std::clamp(nodes, 2, kMaxNodes);
  kind_ = Kind::kUniform;
  s_a_ = s_a;
  s_b_ = std::max(s_b, s_a);
  const double h = (s_b_ - s_a_) / (n_ - 1);
  for (int i = 0; i < n_; ++i) {
    s_[i] = i + 1 == n_ ? s_b_ : s_a_ + i * h;
    PathPoint p;
    path.eval(s_[i], p);
    LegVector T;
    kin.path_derivatives(p.pose, p.d1, p.d2, T, dT_[i], ddT_[i]);
    set_lines(i, false, kin.limits().acceleration * limit_scale);
  }
  backward_pass(kin, margin, limit_scale);
}

void BrakingProfile::build_adaptive(const LocalPath& path, const Kinematics& kin, double s_a, double s_b,
                                    double margin, double leg_step, const JerkCaps& jerk, double max_step) noexcept {
  n_ = 0;
  extend_adaptive(path, kin, s_a, s_b, margin, leg_step, jerk, max_step);
}

void BrakingProfile::extend_adaptive(const LocalPath& path, const Kinematics& kin, double s_a, double s_b,
                                     double margin, double leg_step, const JerkCaps& jerk, double max_step) noexcept {
  s_b = std::max(s_b, s_a);
  const bool capped = jerk.j_limit < kNoVelocityBound;
  const Kind kind = capped ? Kind::kStreamJerkCapped : Kind::kStream;
  // Not an extension of the last build, or that build covered no length (a stream path of fewer than
  // four points holds its start, with no derivatives yet), or its jerk caps or braking rule differ:
  // from scratch.
  if (n_ < 2 || s_b_ <= s_[0] || s_a < s_[0] || s_b < s_b_ || kind != kind_) n_ = 0;
  kind_ = kind;
  // Nodes wholly behind s_a are dropped (the last node at or before s_a stays, for interpolation).
  int behind = 0;
  while (behind + 1 < n_ && s_[behind + 1] <= s_a) ++behind;
  if (behind > 0) {
    std::copy(s_.begin() + behind, s_.begin() + n_, s_.begin());
    std::copy(v2_.begin() + behind, v2_.begin() + n_, v2_.begin());
    std::copy(cap_.begin() + behind, cap_.begin() + n_, cap_.begin());
    std::copy(dT_.begin() + behind, dT_.begin() + n_, dT_.begin());
    std::copy(ddT_.begin() + behind, ddT_.begin() + n_, ddT_.begin());
    std::copy(mid_dT_.begin() + behind, mid_dT_.begin() + n_, mid_dT_.begin());
    std::copy(mid_ddT_.begin() + behind, mid_ddT_.begin() + n_, mid_ddT_.begin());
    std::copy(node_bound_.begin() + behind, node_bound_.begin() + n_, node_bound_.begin());
    std::copy(mid_bound_.begin() + behind, mid_bound_.begin() + n_, mid_bound_.begin());
    std::copy(lines_.begin() + behind, lines_.begin() + n_, lines_.begin());
    std::copy(mid_lines_.begin() + behind, mid_lines_.begin() + n_, mid_lines_.begin());
    std::copy(node_jerk_cap_.begin() + behind, node_jerk_cap_.begin() + n_, node_jerk_cap_.begin());
    std::copy(speed_bound_at_.begin() + behind, speed_bound_at_.begin() + n_, speed_bound_at_.begin());
    std::copy(speed_bound_inside_.begin() + behind, speed_bound_inside_.begin() + n_,
              speed_bound_inside_.begin());
    n_ -= behind;
  }
  s_a_ = n_ > 0 ? std::max(s_a, s_[0]) : s_a;
  // The old end node was placed at the old s_b, not by the spacing rule: the nodes continue from the
  // one before it, as a build from scratch would place them.
  if (n_ >= 2 && s_b > s_b_) --n_;
  // Nodes from the last one on (or from s_a), each at most leg_step of leg travel after the one before.
  const int kept = n_;
  PathPoint p;
  LegVector T;
  double s = n_ > 0 ? s_[n_ - 1] : s_a;
  while (n_ < kMaxNodes) {
    if (n_ > 0) {
      if (s >= s_b) break;
      const double tangent = std::max(dT_[n_ - 1].cwiseAbs().maxCoeff(), kZeroTangent);
      s = std::min(s_b, s + std::min(leg_step / tangent, max_step));
    }
    s_[n_] = s;
    path.eval(s, p);
    kin.path_derivatives(p.pose, p.d1, p.d2, T, dT_[n_], ddT_[n_]);
    set_lines(n_, false, kin.limits().acceleration);
    if (whole_interval()) {
      node_bound_[n_] = rest_bound(dT_[n_], ddT_[n_], kin.limits());
      if (n_ > 0) place_middle(path, kin, n_ - 1);  // the interval that ends here
    }
    // (the worse side: a stream's T''' jumps at the spline's joins, where nodes sit when they are a
    // control point apart; the one-sided difference of apply_jerk_caps took one side only there, and
    // the central difference the mean of both: a 100 Hz heave and roll stream at 5 m/s^3 cruised at
    // the caps of the joins, 110, into a segment whose own cap was 93, and the jerk bounds turned
    // same-signed, |j| 14 times the limit on a flagged row)
    if (capped) {
      node_jerk_cap_[n_] = jerk_node_cap(n_, path_third_derivative_worse_side(path, kin, s_[n_], ddT_[n_]), jerk);
      speed_bound_at_[n_] = rest_bound(dT_[n_], ddT_[n_], kin.limits());
      speed_bound_inside_[n_] = n_ > 0 ? speed_cap_between(path, kin, s_[n_ - 1], s) : kNoVelocityBound;
      node_jerk_cap_[n_] = std::min(node_jerk_cap_[n_], speed_bound_inside_[n_]);
    }
    ++n_;
  }
  // Out of nodes before the end of the known path: the last node is treated as the end (at rest),
  // which only makes the profile more cautious.
  s_b_ = s_[n_ - 1];
  if (n_ < 2) {
    s_[1] = s_[0];
    dT_[1] = dT_[0];
    ddT_[1] = ddT_[0];
    mid_dT_[0] = dT_[0];
    mid_ddT_[0] = ddT_[0];
    node_bound_[1] = mid_bound_[0] = node_bound_[0];
    lines_[1] = mid_lines_[0] = lines_[0];
    node_jerk_cap_[1] = node_jerk_cap_[0];
    speed_bound_at_[1] = speed_bound_at_[0];
    speed_bound_inside_[1] = speed_bound_inside_[0];
    n_ = 2;
  }
  // The speeds of the kept nodes (but the last, which braked onto the old end) are still valid where
  // the backward pass from the new end reproduces one of them exactly: from there on back it would
  // repeat itself.
  if (n_ > kept) backward_pass(kin, margin, 1.0, std::max(kept - 1, 0));
}

void BrakingProfile::place_middle(const LocalPath& path, const Kinematics& kin, int i) noexcept {
  PathPoint p;
  LegVector T;
  path.eval(0.5 * (s_[i] + s_[i + 1]), p);
  kin.path_derivatives(p.pose, p.d1, p.d2, T, mid_dT_[i], mid_ddT_[i]);
  mid_bound_[i] = rest_bound(mid_dT_[i], mid_ddT_[i], kin.limits());
  set_lines(i, true, kin.limits().acceleration);
}

void BrakingProfile::set_lines(int i, bool middle, double acceleration) noexcept {
  const LegVector& dT = middle ? mid_dT_[i] : dT_[i];
  const LegVector& ddT = middle ? mid_ddT_[i] : ddT_[i];
  Lines& lines = middle ? mid_lines_[i] : lines_[i];
  for (int j = 0; j < 6; ++j) {
    const bool moves = std::abs(dT[j]) > kZeroTangent;
    lines.rest[j] = moves ? acceleration / std::abs(dT[j]) : std::numeric_limits<double>::infinity();
    lines.slope[j] = moves ? ddT[j] / dT[j] : 0.0;
  }
}

void BrakingProfile::backward_pass(const Kinematics& kin, double margin, double limit_scale,
                                   int unchanged_below) noexcept {
  LegLimits lim = kin.limits();
  lim.velocity *= limit_scale;
  lim.acceleration *= limit_scale;
  v2_[n_ - 1] = 0.0;
  int first_changed = n_ - 1;  // the lowest node whose interval cap was set
  for (int i = n_ - 2; i >= 0; --i) {
    const double h = s_[i + 1] - s_[i];
    const LegVector& dT = dT_[i];
    const LegVector& ddT = ddT_[i];
    // Largest speed v at s_i from which braking over [s_i, s_i+1] reaches v_next: v^2 <= v_next^2 +
    // 2 margin D h, with D the smaller of the decelerations at the two ends of the speed range. In
    // x = sdot^2 the deceleration is D(x) = max(0, min_j (A / |T'_j| + (T''_j / T'_j) x)) (the negated
    // a- of compute_bounds, one line per leg with |T'_j| > kZeroTangent), concave, so its minimum over
    // the range is at an end. The condition at the fast end, x <= v_next^2 + 2 margin h D(x), holds on
    // an interval of x from v_next^2 on; its upper end is the first crossing of one leg's line, exactly.
    // Streams (second order) take the smallest deceleration of the interval's start, middle and end:
    // their a- can narrow several-fold within one node spacing (near a stream's end, or with a dip
    // inside the interval where T'' turns), and braking read at the start of the interval only then
    // arrives too fast.
    const double x_next = v2_[i + 1];
    const double reach = 2.0 * margin * h;
    const int points = whole_interval() ? 3 : 1;
    const Lines* point_lines[3] = {&lines_[i], &mid_lines_[i], &lines_[i + 1]};
    const PathBounds slow = compute_bounds(dT, ddT, std::sqrt(x_next), lim.velocity, lim.acceleration);
    double slow_deceleration = std::max(0.0, -slow.a_minus);  // the slow end's
    for (int k = 1; k < points; ++k)
      slow_deceleration = std::min(slow_deceleration, deceleration_at(*point_lines[k], x_next));
    double x_max = x_next + reach * slow_deceleration;
    for (int k = 0; k < points; ++k) x_max = reach_within_lines(*point_lines[k], x_next, reach, x_max);
    // The cap is the smaller of the bounds at both ends of the interval (a drop of va+ between two
    // nodes is then seen from the node before it).
    // (The bounds v+ and va+ do not depend on the speed; a second-order adaptive build keeps them.)
    const double cap = whole_interval()
                           ? std::min({node_bound_[i], mid_bound_[i], node_bound_[i + 1]})
                           : std::min(planned_speed_bound(slow), rest_bound(dT_[i + 1], ddT_[i + 1], lim));
    // A second-order step brakes with the deceleration where its period begins over the whole period,
    // and its speed bound reads this curve up to half a period beyond that period's end: the curve over
    // this interval also stays within the path's deceleration at the nodes and middles up to
    // kStepLookBack periods of travel (at the fastest speed here) before it, at both ends of the speed
    // range as above. (At 950 Hz a stream moves s by 1.3 per period, five nodes, over which a- grew by
    // 40 %: the curve asked 6300 1/s^2 where the step had 5890, fell behind and met a wall of V+ above
    // it.) (Read at the fastest speed, not at the crossing, a point behind a wall of V+ has no
    // deceleration left there, and the curve stayed at the speed of the interval's end: at rest, short
    // of the end of the path.)
    if (whole_interval() && step_period_ > 0) {
      const double back = s_[i] - kStepLookBack * std::sqrt(std::min(x_max, cap * cap)) * step_period_;
      for (int b = i - 1; b >= 0 && s_[b + 1] > back; --b) {
        for (const Lines* lines : {&mid_lines_[b], &lines_[b]}) {
          x_max = std::min(x_max, x_next + reach * deceleration_at(*lines, x_next));
          x_max = reach_within_lines(*lines, x_next, reach, x_max);
        }
      }
    }
    x_max = std::max(x_max, x_next);
    cap_[i] = cap;
    if (i + 2 == n_) cap_[i + 1] = cap;
    const double v2 = std::min(x_max, cap * cap);
    first_changed = i;
    if (i < unchanged_below && v2 == v2_[i]) break;  // the same recursion from here on (caps too)
    v2_[i] = v2;
  }
  // (the jerk caps lower the caps of the intervals, not the braking speeds)
  if (jerk_capped()) fold_jerk_caps(first_changed);
}

void BrakingProfile::fold_jerk_caps(int from) noexcept {
  // An interval's cap is the smaller of its two ends' (a node's cap then counts on both sides of it);
  // the last interval's, that of the end node.
  for (int i = from; i + 1 < n_; ++i) cap_[i] = std::min(cap_[i], std::min(node_jerk_cap_[i], node_jerk_cap_[i + 1]));
  cap_[n_ - 1] = std::min(cap_[n_ - 1], node_jerk_cap_[n_ - 1]);
}

double BrakingProfile::speed_cap_between(const LocalPath& path, const Kinematics& kin, double a,
                                         double b) noexcept {
  // (a path-mode stream's nodes are up to a control point apart with a jerk limit, and V+ can dip
  // between two by a factor of four where the legs turn: seed 20261213 case 7150 cruised at the caps of
  // the nodes, 15.1, into a V+ of 13.7 between them, where the acceleration bounds turned same-signed)
  const LegLimits& lim = kin.limits();
  double cap = kNoVelocityBound;
  PathPoint p;
  LegVector T, dT, ddT;
  for (int k = 1; k <= kJerkCapInnerPoints; ++k) {
    path.eval(a + (b - a) * k / (kJerkCapInnerPoints + 1), p);
    kin.path_derivatives(p.pose, p.d1, p.d2, T, dT, ddT);
    cap = std::min(cap, planned_speed_bound(compute_bounds(dT, ddT, 0.0, lim.velocity, lim.acceleration)));
  }
  return cap;
}

double BrakingProfile::jerk_node_cap(int i, const LegVector& dddT, const JerkCaps& jerk) const noexcept {
  // At s'' = 0 the leg jerks are T' s''' + T''' s'^3: with |T'''_i| s'^3 <= share J on every leg, s'''
  // keeps room both ways (the jerk bounds contain +-(1 - share) J / |T'_i|), so that s'' can be
  // brought up or down from any speed below the cap.
  const double m = dddT.cwiseAbs().maxCoeff();
  double cap = m > 0 ? std::cbrt(jerk.share * jerk.j_limit / m) : kNoVelocityBound;
  // Braking room: a leg whose T'' sdot^2 works against braking (g = -T'' sign T' > 0) leaves A - g
  // sdot^2 of its acceleration limit for it; keep at least (1 - share) A.
  for (int k = 0; k < 6; ++k) {
    if (std::abs(dT_[i][k]) <= kZeroTangent) continue;
    const double g = dT_[i][k] > 0 ? -ddT_[i][k] : ddT_[i][k];
    if (g > 0) cap = std::min(cap, std::sqrt(jerk.share * jerk.acceleration / g));
  }
  return cap;
}

void BrakingProfile::apply_jerk_caps(const LocalPath& path, const Kinematics& kin, double j_limit,
                                     double acceleration, double share) noexcept {
  const JerkCaps jerk{j_limit, acceleration, share};
  for (int i = 0; i < n_; ++i)
    node_jerk_cap_[i] = jerk_node_cap(i, path_third_derivative_from(path, kin, s_[i], ddT_[i]), jerk);
  kind_ = Kind::kUniformJerkCapped;
  fold_jerk_caps(0);
}

double BrakingProfile::min_cap(double a, double b) const noexcept {
  if (n_ == 0) return kNoVelocityBound;
  const double* first = std::upper_bound(s_.data(), s_.data() + n_, a);
  const double* last = std::upper_bound(s_.data(), s_.data() + n_, b);
  const int i0 = std::clamp(static_cast<int>(first - s_.data()) - 1, 0, n_ - 1);
  const int i1 = std::clamp(static_cast<int>(last - s_.data()) - 1, i0, n_ - 1);
  double cap = kNoVelocityBound;
  for (int i = i0 + 1; i <= i1; ++i) cap = std::min(cap, cap_[i]);
  // Continuous in a, so that a speed riding a rising cap is not stepped at every node: the interval the
  // window starts in counts fully at its start and, as a crosses it, rises linearly to the next
  // interval's cap where that is higher (which then counts anyway). (The exact bound at s applies
  // through v_scaled. The far end keeps its step: entering a lower interval linearly before b reaches
  // it smoothed a falling cap too, but made the slowest of the time-cost moves 0.4 % slower.)
  double first_cap = cap_[i0];
  if (i0 + 1 < n_) {
    const double h = s_[i0 + 1] - s_[i0];
    const double f = h > 0 ? std::clamp((a - s_[i0]) / h, 0.0, 1.0) : 0.0;
    first_cap += f * std::max(0.0, cap_[i0 + 1] - cap_[i0]);
  }
  return std::min(cap, first_cap);
}

double BrakingProfile::min_deceleration(double a, double b, double v, double acceleration,
                                        double cap_floor) const noexcept {
  double least = kNoVelocityBound;
  if (n_ == 0) return least;
  const int first = static_cast<int>(std::lower_bound(s_.data(), s_.data() + n_, a) - s_.data());
  const int last = std::min(static_cast<int>(std::upper_bound(s_.data(), s_.data() + n_, b) - s_.data()), n_) - 1;
  for (int i = std::min(first, last); i <= last; ++i) {
    // (a stop from v reaches a node the speed caps hold far below v, a wall of V+, slowly: bringing the
    // speed down to that cap is the braking curve's part, and the bounds from there on, tiny where T'
    // is large, say nothing of the stop from v)
    const double node_cap = std::max(cap_[i], i > 0 ? cap_[i - 1] : 0.0);
    if (node_cap < cap_floor) break;
    // (and a stop from v passes a node at most at its cap, which the second-order step holds the
    // speed under: at v itself, a node whose V+ is below v had no deceleration left, and the stop
    // planned with none)
    const double x = std::min(v * v, node_cap * node_cap);
    double at_rest = kNoVelocityBound, at_speed = kNoVelocityBound;
    for (int j = 0; j < 6; ++j) {
      if (std::abs(dT_[i][j]) <= kZeroTangent) continue;
      const double rest = acceleration / std::abs(dT_[i][j]);
      at_rest = std::min(at_rest, rest);
      at_speed = std::min(at_speed, rest + ddT_[i][j] / dT_[i][j] * x);
    }
    least = std::min(least, std::max(0.0, std::min(at_rest, at_speed)));
  }
  return least;
}

bool BrakingProfile::constant_stop_below_caps(double s, double v, double s_end) const noexcept {
  const double rest = s_end - s;
  if (n_ < 2 || !(rest > 0)) return true;
  // (from the interval holding s to the last one that starts before s_end)
  const int first = std::max(static_cast<int>(std::upper_bound(s_.data(), s_.data() + n_, s) - s_.data()) - 1, 0);
  for (int i = first; i + 1 < n_ && s_[i] < s_end; ++i) {
    const double x = std::max(s_[i], s);
    // (the jerk caps are not the landing's: they held seed 20261223 case 5613's speed at 138.9 over
    // the last two control points, where V+ was above 1000, and case 52921's interval holding s below
    // the speed that min_cap lets rise towards the next interval's cap; the landing did not begin, and
    // the stop ran into the end with |a| 1.54 and 7.4 times the limit)
    const double cap =
        kind_ == Kind::kStreamJerkCapped
            ? std::min({speed_bound_at_[i], speed_bound_at_[i + 1], speed_bound_inside_[i + 1]})
            : cap_[i];
    if (v * std::sqrt(std::max(0.0, (s_end - x) / rest)) > cap) return false;
  }
  return true;
}

double BrakingProfile::max_curvature(double a, double b) const noexcept {
  double most = 0;
  if (n_ == 0) return most;
  // (from the node at or before a to the node at or after b: T'' between nodes is between theirs, near enough)
  const int first = std::max(static_cast<int>(std::upper_bound(s_.data(), s_.data() + n_, a) - s_.data()) - 1, 0);
  const int last = std::min(static_cast<int>(std::lower_bound(s_.data(), s_.data() + n_, b) - s_.data()), n_ - 1);
  for (int i = first; i <= last; ++i) most = std::max(most, ddT_[i].cwiseAbs().maxCoeff());
  return most;
}

double BrakingProfile::min_limit(double a, double b) const noexcept {
  double least = std::min(limit(a), limit(b));
  if (n_ == 0 || !(b > a)) return least;
  // (v^2 is linear between nodes: the smallest value over [a, b] is at an end or at a node inside)
  const int first = static_cast<int>(std::upper_bound(s_.data(), s_.data() + n_, a) - s_.data());
  for (int i = first; i < n_ && s_[i] < b && s_[i] < s_b_; ++i) least = std::min(least, std::sqrt(v2_[i]));
  return least;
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
