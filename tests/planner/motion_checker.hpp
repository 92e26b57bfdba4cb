// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// An independent judge of the commanded motion. It sees what goes to the drives, the leg lengths l_k of
// every row, and judges them by finite differences with the rig's limits:
//   v_k = (l_k - l_k-1) / Ts          within the velocity limit on every cycle;
//   a_k = (l_k+1 - 2 l_k + l_k-1) / Ts^2  within the acceleration limit, except on rows flagged
//                                     infeasible, and a flag is accepted only where no next length on the
//                                     current path would keep every leg within both limits and the stroke;
//   j_k = (l_k+1 - 3 l_k + 3 l_k-1 - l_k-2) / Ts^3  with a finite jerk limit: within it, except on rows
//                                     flagged infeasible (a flag then needs no next length within all
//                                     three limits), and the plan ends with three equal lengths (at rest
//                                     with zero acceleration); velocity and acceleration are then hard
//                                     on flagged rows too (only the jerk may exceed its limit), and a
//                                     flag on the planner's second-order step (jerk_relaxed) is
//                                     accepted on those alone: whether a next length within all three
//                                     limits existed there is counted (an avoidable jerk excess, one
//                                     period ahead), not failed (docs/jerk.md, "What holds");
// on a path-mode stream without a jerk limit (judge_braking_on_known_path), a flagged row's acceleration
// is hard too where the path up to its next length was already known when the path speed last rose:
// the planner chose that speed with the path ahead in view, so braking onto it was its own to do;
// plus: no NaN, stroke never exceeded, sdot >= 0, s never decreasing on one path. It never reads the
// planner's own derivative columns (velocities / accelerations) nor its bounds. To judge a flag it
// evaluates the planner's current path with the kinematics (inverse kinematics only).

#include <cstdint>
#include <string>

#include "stewart/planner/planner.hpp"

namespace stewart::test {

/// Round-off allowed on a commanded leg length [m]: inverse kinematics of a ~2 m leg from a pose is
/// exact to a few 1e-16 m; this is a hundred times that. Finite differences get the matching allowance
/// (2 / Ts for velocities, 4 / Ts^2 for accelerations: 1e-9 m/s and 1e-6 m/s^2 at Ts = 2 ms).
inline constexpr double kLengthRoundOff = 1e-13;

struct MotionStats {
  std::uint64_t rows = 0;
  std::uint64_t flagged = 0;                      ///< rows flagged infeasible (all checked legitimate)
  std::uint64_t flagged_over = 0;                 ///< of those, with an acceleration above the limit
  double worst_velocity_ratio = 0;                ///< max |v| / limit
  double worst_acceleration_ratio = 0;            ///< max |a| / limit over all rows
  double worst_unflagged_acceleration_ratio = 0;  ///< max |a| / limit over rows not flagged
  // with a finite jerk limit
  std::uint64_t flagged_jerk_over = 0;    ///< rows flagged infeasible with a jerk above the limit
  double worst_jerk_ratio = 0;            ///< max |j| / limit over all rows
  double worst_unflagged_jerk_ratio = 0;  ///< max |j| / limit over rows not flagged
  std::uint64_t relaxed = 0;              ///< second-order steps of a jerk-limited planner (jerk_relaxed)
  std::uint64_t relaxed_flagged = 0;      ///< of those, flagged infeasible (a jerk above the limit)
  /// of those, where a next length within all three limits and the stroke existed (a jerk excess that
  /// one period's look did not need)
  std::uint64_t relaxed_avoidable = 0;
};

class MotionChecker {
 public:
  explicit MotionChecker(const planner::Planner& planner) noexcept : p_(&planner) {}

  /// Judges `row` (just returned by step(); the planner's path is still the one it was made on) and
  /// the acceleration of the row before it. Returns "" or what was violated.
  std::string add(const planner::PlannerOutput& row);
  /// After the run: the plan ended at rest (the last two commanded lengths equal). "" or the reason.
  std::string ended_at_rest() const;
  /// Path-mode streams without a jerk limit: a row flagged infeasible with an acceleration above the
  /// limit fails when its next length lies on the part of the path that was known (up to s_end, and
  /// unchanged since) at the last row whose path speed rose. A sample that reveals a sharp turn
  /// only after the platform stopped speeding up can still make a row genuinely infeasible.
  /// `allowed` [-]: such a row fails above this multiple of the limit (1: at the limit).
  void judge_braking_on_known_path(bool on, double allowed = 1.0) noexcept {
    known_path_braking_ = on;
    known_path_allowed_ = allowed;
  }
  /// Forget the history (after a reset(), which may start anywhere).
  void restart() noexcept { n_ = 0; }

  const MotionStats& stats() const noexcept { return stats_; }

 private:
  /// True when some next length on the current path from s keeps every leg within both limits and
  /// the stroke (the stroke is hard: a length beyond it is no admissible way out).
  bool next_length_exists(double s, double s_end, const LegVector& l1, const LegVector& l0,
                          const LegVector& lm1) const;

  const planner::Planner* p_;
  LegVector l_prev2_ = LegVector::Zero(), l_prev_ = LegVector::Zero(), l_cur_ = LegVector::Zero();
  double s_cur_ = 0;
  std::uint32_t path_cur_ = 0;
  bool flag_cur_ = false;
  bool known_path_braking_ = false;
  double known_path_allowed_ = 1.0;
  double sdot_cur_ = 0;
  double known_at_rise_ = 0;  // end of the path known (and unchanged since) when sdot last rose
  std::uint64_t n_ = 0;  // rows seen since restart
  MotionStats stats_;
};

}  // namespace stewart::test
