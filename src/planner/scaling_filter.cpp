// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/scaling_filter.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::planner {

Conversion convert_bounds(double o, double odot, double a_minus, double a_plus, double ts,
                          double epsilon_fraction) noexcept {
  Conversion c;
  const double eps = epsilon_fraction * (a_plus - a_minus);
  if (a_minus >= 0 && a_minus < a_plus) {
    c.delta_a = a_minus + eps;  // eq 25, first case
  } else if (a_plus <= 0 && a_minus < a_plus) {
    c.delta_a = a_plus - eps;   // eq 25, second case
  }
  // Corrected eq 26. With e = s - o, the original error after one step with a = a~ + da is
  //   e_k+1 = e + edot Ts + (a~ + da) Ts^2/2,  edot_k+1 = edot + (a~ + da) Ts,
  // and the converted system gives A e~ + B a~ = [e~ + edot~ Ts + a~ Ts^2/2, edot~ + a~ Ts]. Equal for
  // every a~ iff odot~ = odot - da Ts and o~ + odot~ Ts = o + odot Ts - da Ts^2/2, i.e. o~ = o + da Ts^2/2.
  c.o = o + 0.5 * c.delta_a * ts * ts;
  c.odot = odot - c.delta_a * ts;
  c.a_minus = a_minus - c.delta_a;  // eqs 27-28
  c.a_plus = a_plus - c.delta_a;
  return c;
}

double ScalingFilter::switching_variable(double e, double edot, double z2_plus, double z2_minus, double am,
                                         double ap) const noexcept {
  // Normalised error z = W e (eqs 40-41); the error system becomes z_k+1 = [1 1; 0 1] z_k + [1; 1] a.
  const double z1 = e / (ts_ * ts_) + edot / (2.0 * ts_);
  const double z2 = edot / ts_;
  // Ends of the switching curve at the velocity bounds (eqs 46-47).
  const double n_plus = std::floor(-z2_plus / am);
  const double z1_plus = -(n_plus + 1.0) * (z2_plus + n_plus * am / 2.0);
  const double n_minus = std::floor(-z2_minus / ap);
  const double z1_minus = -(n_minus + 1.0) * (z2_minus + n_minus * ap / 2.0);
  const double mu = std::clamp(z1, std::min(z1_plus, z1_minus), std::max(z1_plus, z1_minus));  // eq 48
  const double nu = z1 < 0 ? am : ap;                                                           // eq 49
  const double m = std::floor(0.5 + std::sqrt(0.25 + 2.0 * std::abs(mu / nu)));               // eq 50
  return z2 + mu / m + (m - 1.0) / 2.0 * nu;                                                    // eq 51
}

FilterOutput ScalingFilter::step(const FilterState& state, const FilterInput& in) const noexcept {
  FilterOutput out;
  const double v_max = std::max(in.v_max, 0.0);
  const double am = in.a_minus, ap = in.a_plus;
  const double odot = std::clamp(in.odot, 0.0, v_max);  // eq 31
  double a = 0;
  if (!(am <= ap)) {
    out.infeasible = true;
    a = in.infeasible_acceleration;
  } else if (options_.convert && am == ap) {
    a = am;  // a single feasible acceleration
  } else {
    Conversion c;
    if (options_.convert) {
      c = convert_bounds(in.o, odot, am, ap, ts_, options_.epsilon);
      out.converted = c.delta_a != 0.0;
    } else {
      c = Conversion{0.0, in.o, odot, am, ap};
    }
    out.delta_a = c.delta_a;
    const double e = state.s - c.o;  // converted error (eq 34)
    const double edot = state.sdot - c.odot;
    // Eqs 44-45 with the reference *velocity* odot~ (the paper writes o~). Clamped to keep the
    // curve's ends on their sides of the origin when odot~ leaves [0, v_max] by the converter shift.
    const double z2_plus = std::max(0.0, (v_max - c.odot) / ts_);
    const double z2_minus = std::min(0.0, (0.0 - c.odot) / ts_);
    double am_s = options_.braking_margin * c.a_minus;
    double ap_s = options_.braking_margin * c.a_plus;
    if (!options_.convert) {
      // The conventional filter assumes a- < 0 < a+; keep its arithmetic finite when that fails.
      if (am_s >= 0) am_s = -1e-12;
      if (ap_s <= 0) ap_s = 1e-12;
    }
    out.delta = switching_variable(e, edot, z2_plus, z2_minus, am_s, ap_s);
    double at;
    if (options_.convert) {
      at = std::clamp(-out.delta, c.a_minus, c.a_plus);  // eq 43 = sat(-delta) into [a~-, a~+]
    } else {
      // Eq 43 literally, on the raw bounds: with a- > 0 it commands a negative (infeasible) acceleration.
      auto sat = [](double x) { return std::clamp(x, -1.0, 1.0); };
      at = out.delta >= 0 ? -am * sat(out.delta / (am != 0 ? am : -1e-12))
                          : -ap * sat(out.delta / (ap != 0 ? ap : 1e-12));
    }
    a = at + c.delta_a;  // eq 30
  }
  if (options_.velocity_guard) {
    // Never end the period above the velocity bound (brake when it dropped below the current speed) or
    // below zero speed; the physical acceleration bounds still win when they are feasible (eq 54).
    const double filtered = a;
    a = std::min(a, (v_max - state.sdot) / ts_);
    if (!out.infeasible) a = std::clamp(a, am, ap);
    // Last, and above the bounds: the speed never goes negative (near a reversal both bounds can be
    // negative, a+ < -sdot / Ts; a reversal is a new path, not a negative speed).
    a = std::max(a, -state.sdot / ts_);
    out.velocity_limited = a != filtered;
  }
  out.sddot = a;
  return out;
}

}  // namespace stewart::planner
