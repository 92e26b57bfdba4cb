#pragma once
// Braking profile: the largest path speed at each s from which the platform can still come to rest at
// the end of the known path, braking at margin * |a-(s, sdot)| and never above V+(s) (a backward pass
// over the path, as in time-optimal path parameterisation). The filter's switching surface assumes
// that the bounds it sees now hold for the rest of the motion; a-(s, sdot) does not (it changes with s
// and sdot, by factors of several on curved paths), so this profile, built from the bounds along the
// path ahead, is what makes arrival exact and keeps the speed down before V+ drops.
//
// build() evaluates the path and kinematics at up to kMaxNodes points (a few tens of microseconds);
// the planner calls it when it adopts a path and, for streams, when the known end moves. noexcept,
// no allocation (RT-safe).

#include <array>

#include "stewart/kinematics/kinematics.hpp"
#include "stewart/planner/path.hpp"

namespace stewart::planner {

class BrakingProfile {
 public:
  static constexpr int kMaxNodes = 129;

  /// Backward pass over [s_a, s_b] of `path` with `nodes` evenly spaced nodes (2..kMaxNodes), at rest at
  /// s_b. margin in (0, 1] scales the deceleration used; limit_scale in (0, 1] the leg velocity and
  /// acceleration limits (MoveRequest::limit_scale).
  void build(const LocalPath& path, const Kinematics& kin, double s_a, double s_b, double margin,
             int nodes, double limit_scale = 1.0) noexcept;
  /// No constraint (before the first build).
  void clear() noexcept { n_ = 0; }

  /// Speed limit at s [1/s]: kNoVelocityBound before s_a (or when not built), 0 at and beyond s_b,
  /// v^2 interpolated linearly in between (exact for constant deceleration).
  double limit(double s) const noexcept;

  double s_a() const noexcept { return s_a_; }
  double s_b() const noexcept { return s_b_; }

 private:
  std::array<double, kMaxNodes> v2_{};  // limit^2 at the nodes
  double s_a_ = 0, s_b_ = 0, h_ = 0;
  int n_ = 0;
};

}  // namespace stewart::planner
