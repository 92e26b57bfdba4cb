// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "planner/motion_checker.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace stewart::test {

namespace {

// Round-off allowance of a third difference [m/s^3] (8 length round-offs).
double jerk_tolerance(double ts) {
  return 8.0 * kLengthRoundOff / (ts * ts * ts);
}

// Worst excess over the limits of the step lm1 -> l0 -> l1 -> l2, in units of the limits (0 = within
// the velocity, acceleration and (when finite) jerk limits and the stroke: a next length outside the
// stroke is no way out).
double excess(const LegVector& l2, const LegVector& l1, const LegVector& l0, const LegVector& lm1,
              const LegLimits& lim, double ts) {
  const double v = (l2 - l1).cwiseAbs().maxCoeff() / ts;
  const double a = (l2 - 2.0 * l1 + l0).cwiseAbs().maxCoeff() / (ts * ts);
  const double v_tol = 2.0 * kLengthRoundOff / ts, a_tol = 4.0 * kLengthRoundOff / (ts * ts);
  const double stroke =
      std::max(l2.maxCoeff() - lim.stroke_max, lim.stroke_min - l2.minCoeff()) - kLengthRoundOff;
  double e = std::max({0.0, (v - lim.velocity - v_tol) / lim.velocity,
                       (a - lim.acceleration - a_tol) / lim.acceleration, stroke / (lim.velocity * ts)});
  if (std::isfinite(lim.jerk)) {
    const double j = (l2 - 3.0 * (l1 - l0) - lm1).cwiseAbs().maxCoeff() / (ts * ts * ts);
    e = std::max(e, (j - lim.jerk - jerk_tolerance(ts)) / lim.jerk);
  }
  return e;
}

}  // namespace

bool MotionChecker::next_length_exists(double s, double s_end, const LegVector& l1, const LegVector& l0,
                                       const LegVector& lm1) const {
  const Kinematics& kin = p_->kinematics();
  const LegLimits& lim = kin.limits();
  const double ts = p_->config().ts;
  const planner::LocalPath& path = p_->path();
  planner::PathPoint pt;
  LegVector T, dT, ddT;
  auto f = [&](double x, double* slope) {
    path.eval(x, pt);
    kin.path_derivatives(pt.pose, pt.d1, pt.d2, T, dT, ddT);
    if (slope != nullptr) *slope = dT.cwiseAbs().maxCoeff();
    return excess(T, l1, l0, lm1, lim, ts);
  };
  // Scan forward in steps that move no leg by more than a quarter of one cycle of the acceleration
  // (and jerk) limit (so no window of admissible lengths is stepped over), until some leg has moved
  // more than one cycle of the velocity limit beyond where it is (nothing further can be admissible).
  const double window = std::min(lim.acceleration * ts * ts, lim.jerk * ts * ts * ts);
  double x = s, best_x = s, slope = 0;
  double best = f(x, &slope);
  for (int i = 0; i < 400000 && best > 0 && x < s_end; ++i) {
    x = std::min(s_end, x + 0.25 * window / std::max(slope, 1e-12));
    const double e = f(x, &slope);
    if (e < best) best = e, best_x = x;
    if ((T - l1).cwiseAbs().maxCoeff() > 2.0 * lim.velocity * ts) break;
  }
  // Refine around the best scan point (the excess is piecewise smooth there).
  const double h = 0.25 * window / std::max(slope, 1e-12);
  double lo = std::max(s, best_x - h), hi = std::min(s_end, best_x + h);
  for (int i = 0; i < 60 && best > 0; ++i) {
    const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    const double e1 = f(m1, nullptr), e2 = f(m2, nullptr);
    best = std::min({best, e1, e2});
    (e1 < e2 ? hi : lo) = e1 < e2 ? m2 : m1;
  }
  return best <= 0;
}

std::string MotionChecker::add(const planner::PlannerOutput& row) {
  std::ostringstream why;
  const LegLimits& lim = p_->kinematics().limits();
  const double ts = p_->config().ts;
  const LegVector& l = row.lengths;
  ++stats_.rows;
  if (!l.allFinite() || !row.pose.allFinite() || !std::isfinite(row.s) || !std::isfinite(row.sdot)) {
    why << "non-finite command; ";
  }
  if (l.minCoeff() < lim.stroke_min || l.maxCoeff() > lim.stroke_max)
    why << "stroke exceeded: " << l.transpose() << "; ";
  planner::PathPoint on;
  p_->path().eval(row.s, on);
  if ((on.pose - row.pose).cwiseAbs().maxCoeff() > 1e-12) why << "pose is not P(s) of the current path; ";
  if (!(row.sdot >= 0)) why << "path speed " << row.sdot << " < 0; ";
  if (n_ >= 1 && row.path_id == path_cur_ && row.s < s_cur_) {
    why << "s went back from " << s_cur_ << " to " << row.s << " on one path; ";
  }
  if (n_ >= 1) {
    const double v = (l - l_cur_).cwiseAbs().maxCoeff() / ts;
    stats_.worst_velocity_ratio = std::max(stats_.worst_velocity_ratio, v / lim.velocity);
    if (v > lim.velocity + 2.0 * kLengthRoundOff / ts) {
      why << "leg velocity " << v << " m/s > limit " << lim.velocity << " (ratio " << v / lim.velocity
          << "); ";
    }
  }
  // A derivative of the previous row (now that its next length is known) against its limit: over it only
  // on a row flagged infeasible.
  auto judge = [&](const char* what, const char* unit, double value, double limit, double tolerance,
                   bool hard_on_flagged, std::uint64_t& flagged_over, double& worst, double& worst_unflagged) {
    const double ratio = value / limit;
    worst = std::max(worst, ratio);
    const bool over = value > limit + tolerance;
    if (flag_cur_) {
      if (over) ++flagged_over;
      // With a finite jerk limit, velocity and acceleration are hard even on a flagged row: only the
      // jerk may exceed its limit there (a flag is a comfort matter, an acceleration excess is not).
      if (over && hard_on_flagged)
        why << "leg " << what << " " << value << " " << unit << " > limit " << limit << " (ratio " << ratio
            << ") on the previous row, flagged infeasible, but with a jerk limit only the jerk may exceed; ";
    } else {
      worst_unflagged = std::max(worst_unflagged, ratio);
      if (over)
        why << "leg " << what << " " << value << " " << unit << " > limit " << limit << " (ratio " << ratio
            << ") on the previous row, not flagged infeasible; ";
    }
  };
  if (n_ >= 2) {
    judge("acceleration", "m/s^2", (l - 2.0 * l_cur_ + l_prev_).cwiseAbs().maxCoeff() / (ts * ts), lim.acceleration,
          4.0 * kLengthRoundOff / (ts * ts), std::isfinite(lim.jerk), stats_.flagged_over, stats_.worst_acceleration_ratio,
          stats_.worst_unflagged_acceleration_ratio);
  }
  if (known_path_braking_ && n_ >= 2 && flag_cur_ && row.path_id == path_cur_ && row.s <= known_at_rise_) {
    const double a = (l - 2.0 * l_cur_ + l_prev_).cwiseAbs().maxCoeff() / (ts * ts);
    if (a > known_path_allowed_ * lim.acceleration + 4.0 * kLengthRoundOff / (ts * ts))
      why << "leg acceleration " << a << " m/s^2 > limit " << lim.acceleration << " (ratio " << a / lim.acceleration
          << ") on the previous row, flagged infeasible, braking onto a path known (up to s = " << known_at_rise_
          << ") since the speed last rose; ";
  }
  if (std::isfinite(lim.jerk) && n_ >= 3) {
    judge("jerk", "m/s^3", (l - 3.0 * (l_cur_ - l_prev_) - l_prev2_).cwiseAbs().maxCoeff() / (ts * ts * ts),
          lim.jerk, jerk_tolerance(ts), false, stats_.flagged_jerk_over, stats_.worst_jerk_ratio,
          stats_.worst_unflagged_jerk_ratio);
  }
  if (row.jerk_relaxed) ++stats_.relaxed;
  if (row.infeasible) {
    ++stats_.flagged;
    // Legitimate only if no next length on the current path would have kept every leg within the limits.
    // On the planner's second-order step (a jerk limit), velocity and acceleration are judged as hard as
    // on any row and the jerk excess is accepted: a next length within all three limits there is counted,
    // since one that keeps the jerk can lead into a state no acceleration within the limit can stop.
    const bool exists = n_ >= 1 && next_length_exists(row.s, row.s_end, l, l_cur_, n_ >= 2 ? l_prev_ : l_cur_);
    if (row.jerk_relaxed) {
      ++stats_.relaxed_flagged;
      if (exists) ++stats_.relaxed_avoidable;
    } else if (exists) {
      why << "flagged infeasible at s = " << row.s
          << " although a next length within the limits and the stroke exists; ";
    }
  }
  l_prev2_ = n_ >= 2 ? l_prev_ : (n_ >= 1 ? l_cur_ : l);
  l_prev_ = n_ >= 1 ? l_cur_ : l;
  l_cur_ = l;
  // (a stream path only grows at its end, but a tentative closing segment can be taken back: the
  // smallest end since the rise is what stayed known)
  const bool rose = n_ == 0 || row.path_id != path_cur_ || row.sdot > sdot_cur_;
  known_at_rise_ = rose ? row.s_end : std::min(known_at_rise_, row.s_end);
  sdot_cur_ = row.sdot;
  s_cur_ = row.s;
  path_cur_ = row.path_id;
  flag_cur_ = row.infeasible;
  ++n_;
  return why.str();
}

std::string MotionChecker::ended_at_rest() const {
  if (n_ < 2) return "fewer than two rows";
  const double d = (l_cur_ - l_prev_).cwiseAbs().maxCoeff();
  if (d > kLengthRoundOff) {
    std::ostringstream why;
    why << "not at rest at the end: the last two commanded lengths differ by " << d << " m";
    return why.str();
  }
  if (std::isfinite(p_->kinematics().limits().jerk)) {
    const double d2 = (l_prev_ - l_prev2_).cwiseAbs().maxCoeff();
    if (n_ < 3 || d2 > kLengthRoundOff) {
      std::ostringstream why;
      why << "not at rest with zero acceleration at the end: the last three commanded lengths differ by "
          << d2 << " m";
      return why.str();
    }
  }
  return "";
}

}  // namespace stewart::test
