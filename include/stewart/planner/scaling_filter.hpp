// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The improved nonlinear trajectory scaling filter (paper eqs 25-54, with the departures
// listed in docs/design.md): a discrete-time minimum-time tracker of a reference o(t) by the path state (s, sdot) of a
// double integrator, under 0 <= sdot <= v_max and a_minus <= sddot <= a_plus.
//
// What it adds to the published filter:
//  - converter (eqs 25-30) for same-signed bounds with the reference shift derived so that the one-step
//    identity (eq 39) holds:  o~ = o + da Ts^2/2,  odot~ = odot - da Ts   (the paper's eq 26 has the signs
//    the other way round); z2 bounds use the reference *velocity* odot~ (eqs 44-45 write o~);
//  - a velocity guard: whatever the switching surface says, sdot_{k+1} = sdot + sddot Ts does not
//    exceed v_max where the acceleration bounds allow (it brakes when the bound drops below the current
//    speed), and it never goes below 0, whatever the bounds say (sdot >= 0 is applied last);
//  - a braking margin: the switching surface is computed with margin * (a~-, a~+) while the control may
//    use the full bounds, so bounds that tighten along the motion (they depend on s and sdot) still leave
//    room to arrive without overshoot;
//  - infeasible bounds (a_plus < a_minus): the caller's least-violation acceleration is used and flagged.
// Everything is noexcept and allocation-free (RT-safe).

namespace stewart::planner {

struct FilterOptions {
  double braking_margin = 1.0;  ///< (0, 1]: fraction of the bounds the switching surface plans with
  double epsilon = 0.01;        ///< converter offset epsilon as a fraction of (a_plus - a_minus) (eq 25)
  bool convert = true;          ///< false: the conventional filter (eq 43 on the raw bounds), for comparison
  bool velocity_guard = true;   ///< false: no braking to a dropping velocity bound (published behaviour)
};

struct FilterState {
  double s = 0;     ///< path parameter [-]
  double sdot = 0;  ///< [1/s]
};

struct FilterInput {
  double o = 0;        ///< reference path parameter [-]
  double odot = 0;     ///< reference path velocity [1/s] (saturated into [0, v_max], eq 31)
  double v_max = 0;    ///< velocity bound (the scaled joined bound lambda_v V+) [1/s], >= 0
  double a_minus = 0;  ///< acceleration bounds [1/s^2]
  double a_plus = 0;
  /// Used when a_plus < a_minus (no feasible acceleration): normally least_violation_acceleration().
  double infeasible_acceleration = 0;
};

struct FilterOutput {
  double sddot = 0;        ///< commanded path acceleration over the next period [1/s^2]
  double delta_a = 0;      ///< converter offset (eq 25) [1/s^2], 0 when the bounds were regular
  double delta = 0;        ///< switching variable (eq 51) of the converted system
  bool converted = false;  ///< same-signed bounds were converted
  bool infeasible = false; ///< a_plus < a_minus: sddot is the infeasible_acceleration (then guarded)
  bool velocity_limited = false;  ///< the velocity guard changed the filter's acceleration
};

/// The converter of eqs 25-28 with the corrected eq 26. Exposed for the one-step identity test.
struct Conversion {
  double delta_a = 0;
  double o = 0, odot = 0;             ///< shifted reference o~, odot~
  double a_minus = 0, a_plus = 0;     ///< converted bounds a~-, a~+
};
/// RT-safe. Requires a_minus < a_plus.
Conversion convert_bounds(double o, double odot, double a_minus, double a_plus, double ts,
                          double epsilon_fraction) noexcept;

class ScalingFilter {
 public:
  /// ts: sampling period [s] (> 0). Set-up; does not throw (values are trusted, see PlannerConfig).
  explicit ScalingFilter(double ts, FilterOptions options = {}) noexcept : ts_(ts), options_(options) {}

  /// One filter step: the path acceleration to apply over the next period. RT-safe.
  FilterOutput step(const FilterState& state, const FilterInput& input) const noexcept;

  /// State after one period with constant acceleration (eqs 35-36). RT-safe.
  FilterState integrate(const FilterState& state, double sddot) const noexcept {
    return {state.s + state.sdot * ts_ + 0.5 * sddot * ts_ * ts_, state.sdot + sddot * ts_};
  }

  double ts() const noexcept { return ts_; }
  const FilterOptions& options() const noexcept { return options_; }

 private:
  /// Eqs 40-53 on the (converted) error with regular bounds am < 0 < ap; returns the unsaturated
  /// switching variable delta.
  double switching_variable(double e, double edot, double z2_plus, double z2_minus, double am,
                            double ap) const noexcept;

  double ts_;
  FilterOptions options_;
};

}  // namespace stewart::planner
