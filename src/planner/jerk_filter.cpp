// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/jerk_filter.hpp"

#include <algorithm>
#include <cmath>

#include "stewart/planner/jerk_braking.hpp"

namespace stewart::planner {

namespace {

/// Stand-ins for "cannot" in the braking rates (a same-signed bound): braking then takes forever.
constexpr double kTinyJerk = 1e-9;          // [1/s^3]
constexpr double kTinyAcceleration = 1e-9;  // [1/s^2]
/// Round-off allowances: an acceleration within kTolA of a bound is on it [1/s^2], a speed within
/// kTolV [1/s]; a position within kTolS * max(1, |s_end|) of the braking curve is on it [-].
constexpr double kTolA = 1e-12;
constexpr double kTolV = 1e-12;
constexpr double kTolS = 1e-13;
/// A stop ending this far (relative) past s_end is flagged; less is round-off of the stop itself.
constexpr double kPastEnd = 1e-12;
/// What is left of a stop when all its pieces are done is round-off below these [1/s], [1/s^2].
constexpr double kRestSpeed = 1e-9;
constexpr double kRestAcceleration = 1e-6;
/// Bisections for the firmer stop between the margin and the full bounds (2^-30 of the range).
constexpr int kFirmerStopBisections = 30;
/// Arcs shorter than this are finished [s].
constexpr double kTolT = 1e-15;

/// Start of the arc where g (increasing along it, g(0) < 0 <= g(t_hi)) changes sign, to kTolT: the
/// last time at which g < 0 (bisection; 60 halvings of a 2 ms period reach 1e-21 s).
template <class G>
double crossing_time(double t_hi, G&& g) noexcept {
  double lo = 0, hi = t_hi;
  for (int it = 0; it < 60 && hi - lo > kTolT; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) < 0 ? lo : hi) = mid;
  }
  return hi;
}

/// The next piece of a stop described by `p` (fall at -jd, hold, rise at +ju), or j = 0 when done.
void next_stop_piece(const Stop& p, double jd, double ju, double& j, double& t) noexcept {
  if (p.t_fall > kTolT) {
    j = -jd, t = p.t_fall;
  } else if (p.t_hold > kTolT) {
    j = 0, t = p.t_hold;
  } else if (p.t_rise > kTolT) {
    j = ju, t = p.t_rise;
  } else {
    j = 0, t = 0;
  }
}

}  // namespace

JerkFilterOutput JerkFilter::step(const JerkFilterState& x, const JerkFilterInput& in) const noexcept {
  JerkFilterOutput out;
  JerkFilterState y = x;
  if (!(in.j_minus <= in.j_plus)) {
    out.jerk_infeasible = true;
    y = advance(y, in.infeasible_jerk, ts_);
  } else {
    const double jd = std::max(-in.j_minus, kTinyJerk), ju = std::max(in.j_plus, kTinyJerk);
    const double v_max = std::max(in.v_max, 0.0);
    const double target = std::min(in.o, in.s_end);
    const double margin = options_.braking_margin;
    const BrakingRates stop{std::max(jd * margin, kTinyJerk), std::max(ju * margin, kTinyJerk),
                            std::max(-in.a_minus * margin, kTinyAcceleration)};
    const BrakingRates slow_down{jd, ju, std::max(-in.a_minus, kTinyAcceleration)};
    const double tol_s = kTolS * std::max(1.0, std::abs(in.s_end));
    // > 0: beyond the braking curve (the stop from here ends past the target).
    const auto beyond = [&](const JerkFilterState& z) {
      return z.s + stopping_distance(z.sdot, z.sddot, stop) - target;
    };
    double left = ts_;
    bool braking = false;
    for (int arc = 0; arc < kMaxArcs && left > kTolT; ++arc) {
      const double a = y.sddot, v = y.sdot;
      double j = 0, t = left;
      bool forward = false;
      const bool outside = a > in.a_plus + kTolA || a < in.a_minus - kTolA;
      if (a > in.a_plus + kTolA) {
        out.acceleration_outside = true;
        j = -jd, t = (a - in.a_plus) / jd;
      } else if (a < in.a_minus - kTolA) {
        out.acceleration_outside = true;
        j = ju, t = (in.a_minus - a) / ju;
      } else if (braking || beyond(y) >= -tol_s) {
        braking = out.braking = true;
        // The stop plans with the margin; when the bounds have tightened under it so that this stop
        // would end past the target, the gentlest firmer one (up to the full bounds) that ends on it.
        BrakingRates rates = stop;
        Stop p = stop_profile(v, a, rates);
        if (y.s + p.distance > target + tol_s && margin < 1.0) {
          // Firmer on the braking side only (fall rate and deceleration): the rise keeps its margin,
          // which is the reserve against the speed reaching zero before the acceleration does.
          const auto scaled = [&](double f) {
            return BrakingRates{std::max(jd * f, kTinyJerk), stop.jerk_up, std::max(-in.a_minus * f, kTinyAcceleration)};
          };
          double lo = margin, hi = 1.0;
          if (y.s + stop_profile(v, a, scaled(hi)).distance > target + tol_s) {
            lo = hi;  // not even the full bounds stop on the target (flagged below when past s_end)
          } else {
            for (int it = 0; it < kFirmerStopBisections; ++it) {
              const double mid = 0.5 * (lo + hi);
              (y.s + stop_profile(v, a, scaled(mid)).distance > target + tol_s ? lo : hi) = mid;
            }
            lo = hi;
          }
          rates = scaled(lo);
          p = stop_profile(v, a, rates);
        }
        if (a > kTolA && rates.jerk_down < jd && speed_after_ramp_down(v, a, rates.jerk_down) > v_max + kTolV) {
          // Ramping a positive acceleration down at the margin's rate would carry the speed above
          // v_max (the forward law brings it to v_max at the full rate): fall fast enough not to.
          rates.jerk_down = v_max > v ? std::min(jd, std::max(rates.jerk_down, a * a / (2.0 * (v_max - v)))) : jd;
          p = stop_profile(v, a, rates);
        }
        if (!p.reaches_rest && rates.jerk_up < ju) {
          // Below the margin's rise curve (the bounds moved): rise as fast as the full bound allows.
          rates.jerk_up = ju;
          p = stop_profile(v, a, rates);
          if (p.reaches_rest && a < -kTolA && y.s >= target - tol_s) {
            // A stop with no distance to keep (its target is here or behind: a stop request, the
            // follow braking): rise now. The time-optimal stop at the full rates would fall deeper
            // first and then ride the full rise curve with no reserve left, so that a rise bound
            // narrowing on the way left the speed at zero before the acceleration.
            p = Stop{};
            p.t_rise = -a / ju;
          }
        }
        next_stop_piece(p, rates.jerk_down, rates.jerk_up, j, t);
        if (t == 0) {
          // At rest on the target (or the speed reached zero first: clamped and flagged).
          // (p.reaches_rest is false by round-off right at the end of a rise: judged by size.)
          if (std::abs(v) > kRestSpeed || std::abs(a) > kRestAcceleration) out.speed_floor = true;
          y.sdot = 0, y.sddot = 0;
          if (std::abs(y.s - target) <= tol_s) y.s = target;
          t = left;
        }
      } else if (v > v_max + kTolV) {
        out.speed_outside = true;
        forward = true;
        // The stop relative to v_max: the speed falls to v_max with zero acceleration.
        next_stop_piece(stop_profile(v - v_max, a, slow_down), jd, ju, j, t);
        if (t == 0) y.sddot = 0, t = left;
      } else {
        forward = true;
        if (a > kTolA && speed_after_ramp_down(v, a, jd) >= v_max - kTolV) {
          j = -jd, t = a / jd;  // on the curve that reaches v_max with zero acceleration
        } else if (std::abs(a) <= kTolA && v >= v_max - kTolV) {
          y.sddot = 0, y.sdot = std::min(v, v_max), j = 0, t = left;  // cruise (round-off removed)
        } else if (a >= in.a_plus - kTolA) {
          j = 0;  // hold a_plus until the curve to v_max
          t = in.a_plus > 0 ? (v_max - speed_after_ramp_down(v, in.a_plus, jd)) / in.a_plus : left;
        } else if (a < -kTolA) {
          // Back to zero acceleration first. (Not for round-off: a rise of -a / ju that rounds to no
          // time at all would use up the period's arcs and leave the speed coasting.)
          j = ju, t = std::min(-a / ju, (in.a_plus - a) / ju);
        } else {
          // Rise until a_plus or until the curve v + a^2 / (2 jd) = v_max, whichever comes first.
          const double c2 = ju / 2.0 + ju * ju / (2.0 * jd), c1 = a + a * ju / jd;
          const double c0 = speed_after_ramp_down(v, a, jd) - v_max;
          const double t_curve = (-c1 + std::sqrt(std::max(0.0, c1 * c1 - 4.0 * c2 * c0))) / (2.0 * c2);
          j = ju, t = std::min((in.a_plus - a) / ju, t_curve);
        }
      }
      // No arc leaves [a_minus, a_plus]: a same-signed a_minus > 0 holds the acceleration there.
      if (j < 0 && !outside) {
        if (a <= in.a_minus + kTolA) {
          j = 0, t = left;
          if (in.a_minus > 0) out.speed_outside = out.speed_outside || v >= v_max - kTolV;
        } else {
          t = std::min(t, (a - in.a_minus) / -j);
        }
      } else if (j > 0 && !outside && a < in.a_plus) {
        t = std::min(t, (in.a_plus - a) / j);
      }
      t = std::clamp(t, 0.0, left);
      if (forward && t > 0) {
        // A forward arc ends where it meets the braking curve.
        const auto g = [&](double tau) { return beyond(advance(y, j, tau)); };
        if (g(t) >= -tol_s) t = crossing_time(t, g);
      }
      y = advance(y, j, t);
      // Round-off of the exact stop must not carry s past its target (the samples never go back).
      if (braking && y.s > target && y.s <= target + kPastEnd * std::max(1.0, std::abs(target))) y.s = target;
      left -= t;
      ++out.arcs;
    }
    if (left > kTolT) y = advance(y, 0.0, left);  // out of arcs (not expected): coast
    // Flagged when the end is passed, or when the stop from here (these bounds) would pass it.
    const double past = kPastEnd * std::max(1.0, std::abs(in.s_end));
    const BrakingRates full{jd, ju, std::max(-in.a_minus, kTinyAcceleration)};
    out.past_end = y.s > in.s_end + past ||
                   (y.sddot >= in.a_minus - kTolA && y.s + stopping_distance(y.sdot, y.sddot, full) > in.s_end + past);
  }
  // s never runs backwards (a reversal is a new path): when no jerk in the bounds could keep s' >= 0
  // (a bound that changed under a braking state), the speed is clamped at zero and flagged.
  if (y.sdot < 0) {
    if (y.sdot < -kTolV) out.speed_floor = true;
    y.sdot = 0;
  }
  if (y.s < x.s) {
    out.speed_floor = true;
    y.s = x.s;
  }
  out.next = y;
  out.mean_jerk = (y.sddot - x.sddot) / ts_;
  return out;
}

}  // namespace stewart::planner
