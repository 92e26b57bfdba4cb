// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Reference time laws o(t) for a path s in [0, s_end] (inputs of the scaling filter). RT-safe, inline.

#include <cmath>
#include <numbers>

namespace stewart::planner {

/// Reference position o [-] and velocity odot [1/s] of the path parameter.
struct Reference {
  double o = 0;
  double odot = 0;
};

/// Paper eq 67 stretched to a duration T [s] and a path length s_end: o = s_end (1 - cos(pi t / T)) / 2
/// for t < T, then s_end. duration <= 0 means "as fast as allowed": the reference sits at the end of the
/// path from t = 0 (o = s_end, odot = 0), so the filter runs in minimum time within the bounds.
inline Reference cosine_law(double t, double duration, double s_end) noexcept {
  if (duration <= 0 || t >= duration) return {s_end, 0.0};
  if (t <= 0) return {0.0, 0.0};
  const double w = std::numbers::pi / duration;
  return {0.5 * s_end * (1.0 - std::cos(w * t)), 0.5 * s_end * w * std::sin(w * t)};
}

}  // namespace stewart::planner
