// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Braking profile: the largest path speed at each s from which the platform can still come to rest at
// the end of the known path, braking at margin * |a-(s, sdot)| and never above planned_speed_bound
// (bounds.hpp) (a backward pass over the path, as in time-optimal path parameterisation). The filter's
// switching surface assumes that the bounds it sees now hold for the rest of the motion; a-(s, sdot) does not
// (it changes with s and sdot, by factors of several on curved paths), so this profile, built from the bounds
// along the path ahead, is what makes arrival exact and keeps the speed down before V+ drops.
//
// build() evaluates the path and kinematics at evenly spaced nodes (moves, blends); build_adaptive()
// spaces them so that no leg moves more than a given length between two (streams, whose spline
// segments can differ in length by orders of magnitude after gaps or refused samples, so that the
// bounds change within a fraction of a segment). build() and a full build_adaptive() take a few tens
// of microseconds; the planner builds when it adopts a path, and for streams extends the profile when
// the known end moves (extend_adaptive: only the new nodes and the part of the backward pass that
// changes; with a jerk limit the new nodes also get the jerk caps). noexcept, no allocation (RT-safe).

#include <array>

#include "stewart/types.hpp"

#include "stewart/kinematics/kinematics.hpp"
#include "stewart/planner/bounds.hpp"
#include "stewart/planner/path.hpp"

namespace stewart::planner {

/// Jerk limit: the caps of BrakingProfile::apply_jerk_caps (j_limit [m/s^3], acceleration [m/s^2],
/// share); j_limit at kNoVelocityBound or above applies none.
struct JerkCaps {
  double j_limit = kNoVelocityBound;
  double acceleration = 0;
  double share = 1;
};

class BrakingProfile {
 public:
  static constexpr int kMaxNodes = 129;
  static constexpr double kMaxAdaptiveStep = 0.25;  ///< largest node spacing of build_adaptive [-]

  /// The deceleration of one point of the path as lines in x = sdot^2, D(x) = max(0, min_j (rest_j +
  /// slope_j x)): rest_j = A / |T'_j| [1/s^2] and slope_j = T''_j / T'_j [-] (a leg with |T'_j| <=
  /// kZeroTangent: infinity and 0, it never binds). Kept per node and middle, so that the backward pass
  /// reads a point's deceleration without a division (it divides only for a line that binds).
  struct Lines {
    LegVector rest = LegVector::Zero();
    LegVector slope = LegVector::Zero();
  };

  /// Backward pass over [s_a, s_b] of `path` with `nodes` evenly spaced nodes (2..kMaxNodes), at rest at
  /// s_b. margin in (0, 1] scales the deceleration used; limit_scale in (0, 1] the leg velocity and
  /// acceleration limits (MoveRequest::limit_scale).
  void build(const LocalPath& path, const Kinematics& kin, double s_a, double s_b, double margin,
             int nodes, double limit_scale = 1.0) noexcept;
  /// Nodes from s_a on, each at most leg_step [m] of leg travel (and kMaxAdaptiveStep of s) after the
  /// previous, up to s_b or kMaxNodes (then the last node counts as the end of the path). Full leg
  /// limits (streams). Without jerk caps (a second-order stream) the path is also evaluated in the
  /// middle of every interval, and the interval brakes with the smallest deceleration and is capped by
  /// the smallest speed bound of its start, middle and end (with jerk caps, and in build(): its start's
  /// deceleration, both ends' bounds), and with a step period (set_step_period) also within the
  /// deceleration of the nodes and middles up to kStepLookBack periods of travel before it.
  void build_adaptive(const LocalPath& path, const Kinematics& kin, double s_a, double s_b, double margin,
                      double leg_step, const JerkCaps& jerk = {}, double max_step = kMaxAdaptiveStep) noexcept;
  /// build_adaptive(path, kin, s_a, s_b, ...) reusing the nodes of the last build_adaptive() or
  /// extend_adaptive() over [s_a, old s_b] (nodes keep the spacing rule, counted from the old start):
  /// only nodes beyond them are evaluated, and the backward pass stops where it meets its old values. The caller guarantees that the path over
  /// the old nodes is unchanged since then (a stream spline that only grew at its end or was discarded
  /// behind s_a). Falls back to a full build when s_a or s_b moved backwards or nothing was built.
  /// With finite `jerk` caps, the nodes it evaluates get the caps of apply_jerk_caps (kept through
  /// every later extension; the braking speeds are not changed by them); max_step [-] replaces
  /// kMaxAdaptiveStep as the largest node spacing.
  void extend_adaptive(const LocalPath& path, const Kinematics& kin, double s_a, double s_b, double margin,
                       double leg_step, const JerkCaps& jerk = {}, double max_step = kMaxAdaptiveStep) noexcept;
  /// Jerk limit: lowers the speed caps (min_cap) to the speed up to which the path's own leg jerks at
  /// constant speed, |T'''_i| s'^3, stay within `share` of `j_limit` [m/s^3] (T''' by
  /// path_third_derivative_from, from the nodes' T'': for a path without joins, such as a blend). A curved path (a blend) asks a leg jerk that grows with s'^3; the rest of
  /// the limit is left for changing s' and s'' (both ways). The braking speeds
  /// (limit) are not changed. The caps also keep, on every leg whose T'' sdot^2 works against braking,
  /// (1 - share) of `acceleration` [m/s^2] for braking. Call after build(). RT-safe.
  void apply_jerk_caps(const LocalPath& path, const Kinematics& kin, double j_limit, double acceleration,
                       double share) noexcept;
  /// No constraint (before the first build). s_a() and s_b() read 0 again: a caller that skips an
  /// extension while s_b() equals the known end would otherwise skip the first build of a path whose
  /// end equals the old profile's (a stream's first segment ends at 1, as every move does).
  void clear() noexcept {
    n_ = 0;
    s_a_ = s_b_ = 0;
  }

  /// Speed limit at s [1/s]: kNoVelocityBound before s_a (or when not built), 0 at and beyond s_b,
  /// v^2 interpolated linearly between nodes (exact for constant deceleration).
  double limit(double s) const noexcept;
  /// Smallest limit(s) [1/s] over [a, b] (b >= a). RT-safe.
  double min_limit(double a, double b) const noexcept;

  /// Smallest speed cap [1/s] (planned_speed_bound at both ends of a node interval, without the braking
  /// part) over the node intervals that meet [a, b]: what a jerk-limited speed has to be below before
  /// it gets there (it cannot follow a falling cap at once). Continuous in a (a stepped cap made the
  /// filter pulse at the jerk bound at every node): the interval holding a rises linearly towards a
  /// higher next one as a crosses it. kNoVelocityBound when not built. RT-safe.
  double min_cap(double a, double b) const noexcept;

  /// Smallest deceleration [1/s^2] available at the nodes in [a, b] (and the last node before b, when
  /// b is beyond the profile's end) for any speed up to min(v, the node's cap) [1/s], max(0, min_j (A /
  /// |T'_j| + (T''_j / T'_j) x)) at x = 0 and x = that speed squared (concave in x: its smallest value
  /// on [0, x] is at an end), with `acceleration` A [m/s^2]. kNoVelocityBound when no node is in the
  /// window. RT-safe.
  /// The window ends before the first node whose speed cap (the larger of its two intervals' caps) is
  /// below cap_floor [1/s]: a wall of V+ the speed has to come down to anyway.
  double min_deceleration(double a, double b, double v, double acceleration, double cap_floor = 0) const noexcept;

  /// Jerk limit: whether the constant deceleration from speed v [1/s] at s onto rest at s_end,
  /// v^2 (s_end - x) / (s_end - s) at x, passes every node interval that meets [s, s_end] below its
  /// speed bound (at its highest speed there, where it enters the interval). A second-order landing's
  /// look-out: a wall of V+ narrower than its look-out points lies between them, not between nodes.
  /// The bound of an interval of a jerk-capped adaptive build is planned_speed_bound at its ends and
  /// inner points, without the jerk caps (the landing gives up the jerk limit, not the acceleration
  /// limit); of any other build, its speed cap. true when not built. RT-safe.
  bool constant_stop_below_caps(double s, double v, double s_end) const noexcept;

  /// Largest |T''_j| [m] at the nodes of the intervals that meet [a, b]: how much curvature a speed-up
  /// from a meets before it can have come down again. 0 when not built. RT-safe.
  double max_curvature(double a, double b) const noexcept;

  /// Second-order stream (an adaptive build without jerk caps): the period [s] of the step that follows
  /// the profile. Braking over an interval then also stays within the path's deceleration up to
  /// kStepLookBack periods of travel before the interval (0, the default: no look-back). Set before the
  /// build or extension that it is to apply to. RT-safe.
  void set_step_period(double seconds) noexcept { step_period_ = seconds; }

  double s_a() const noexcept { return s_a_; }
  double s_b() const noexcept { return s_b_; }

 private:
  /// Speeds from the last node back; stops at a node below `unchanged_below` whose old speed it
  /// reproduces exactly (0: the whole profile).
  void backward_pass(const Kinematics& kin, double margin, double limit_scale, int unchanged_below = 0) noexcept;
  /// T', T'' and the speed bound in the middle of interval i. RT-safe.
  void place_middle(const LocalPath& path, const Kinematics& kin, int i) noexcept;
  /// Lowers the interval caps from interval `from` on by the nodes' jerk caps (node_jerk_cap_). RT-safe.
  void fold_jerk_caps(int from) noexcept;
  /// Jerk caps of a stream's profile: the smallest speed cap planned_speed_bound [1/s] at
  /// kJerkCapInnerPoints points evenly inside (a, b) (the nodes of a jerk-capped profile are up to a
  /// control point apart, and V+ can dip between two). RT-safe.
  static double speed_cap_between(const LocalPath& path, const Kinematics& kin, double a, double b) noexcept;
  static constexpr int kJerkCapInnerPoints = 3;
  /// Periods of travel before an interval whose deceleration it brakes within (set_step_period): a
  /// second-order step brakes with the deceleration where its period begins, and its speed bound reads
  /// the curve up to half a period beyond the end of that period.
  static constexpr double kStepLookBack = 1.5;
  /// lines_[i] (or mid_lines_[i], middle) from dT_/ddT_ (mid_dT_/mid_ddT_) with acceleration A [m/s^2].
  void set_lines(int i, bool middle, double acceleration) noexcept;
  /// The jerk cap of node i (apply_jerk_caps) from T''' [m] there. RT-safe.
  double jerk_node_cap(int i, const LegVector& dddT, const JerkCaps& jerk) const noexcept;

  std::array<double, kMaxNodes> s_{};              // node positions (increasing)
  std::array<double, kMaxNodes> v2_{};             // limit^2 at the nodes
  std::array<double, kMaxNodes> cap_{};            // speed cap over [s_i, s_i+1] (the last: its interval's)
  std::array<LegVector, kMaxNodes> dT_{}, ddT_{};  // T', T'' at the nodes
  // whole_interval(): T', T'' in the middle of [s_i, s_i+1]; planned_speed_bound (at rest: it does not
  // depend on the speed) at the nodes and the middles
  std::array<LegVector, kMaxNodes> mid_dT_{}, mid_ddT_{};
  std::array<double, kMaxNodes> node_bound_{}, mid_bound_{};
  // the deceleration lines at the nodes and (whole_interval()) the middles, with the acceleration limit
  // of the build (limit_scale included)
  std::array<Lines, kMaxNodes> lines_{}, mid_lines_{};
  // jerk caps at the nodes (apply_jerk_caps, or an adaptive build with finite jerk caps), folded into
  // cap_ by fold_jerk_caps
  std::array<double, kMaxNodes> node_jerk_cap_{};
  // a jerk-capped adaptive build: the speed bound planned_speed_bound (at rest) at the nodes, and the
  // smallest at the kJerkCapInnerPoints points inside the interval that ends at the node (node 0:
  // kNoVelocityBound), without the jerk caps (constant_stop_below_caps)
  std::array<double, kMaxNodes> speed_bound_at_{}, speed_bound_inside_{};
  // What the last build made of the profile.
  enum class Kind {
    kUniform,            // build(): an interval brakes with its first node's deceleration
    kUniformJerkCapped,  // build() then apply_jerk_caps: node_jerk_cap_ holds the nodes' caps
    // a second-order adaptive build: an interval brakes with the smallest deceleration (and caps the
    // speed by the smallest bound) of its start, middle and end
    kStream,
    // an adaptive build with jerk caps: node_jerk_cap_, speed_bound_at_ and speed_bound_inside_ hold
    kStreamJerkCapped,
  };
  Kind kind_ = Kind::kUniform;
  bool jerk_capped() const noexcept {
    return kind_ == Kind::kUniformJerkCapped || kind_ == Kind::kStreamJerkCapped;
  }
  bool whole_interval() const noexcept { return kind_ == Kind::kStream; }
  double step_period_ = 0;  // [s], set_step_period
  double s_a_ = 0, s_b_ = 0;
  int n_ = 0;
};

}  // namespace stewart::planner
