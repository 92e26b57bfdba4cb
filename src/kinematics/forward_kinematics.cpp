// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/kinematics/forward_kinematics.hpp"

#include <Eigen/LU>
#include <cmath>

namespace stewart {

const char* to_string(FkStatus status) noexcept {
  switch (status) {
    case FkStatus::kConverged:
      return "converged";
    case FkStatus::kMaxIterations:
      return "max_iterations";
    case FkStatus::kSingular:
      return "singular";
    case FkStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

ForwardKinematics::ForwardKinematics(const Kinematics& kinematics, FkOptions options)
    : kinematics_(&kinematics), options_(options) {}

FkStatus ForwardKinematics::solve(const LegVector& lengths, const Pose& seed, Pose& out) noexcept {
  iterations_ = 0;
  residual_ = 0;
  out = seed;
  if (!lengths.allFinite() || !seed.allFinite() || (lengths.array() <= 0).any()) {
    return FkStatus::kInvalidInput;
  }
  LegVector l;
  Mat6 J;
  Pose x = seed;
  for (int k = 0; k < options_.max_iterations; ++k) {
    kinematics_->inverse(x, l);
    const LegVector r = l - lengths;
    kinematics_->pose_jacobian(x, J);
    const Eigen::PartialPivLU<Mat6> lu(J);
    if (!(lu.rcond() > 1e-12)) {
      residual_ = r.cwiseAbs().maxCoeff();
      return FkStatus::kSingular;
    }
    const Vec6 dx = lu.solve(r);
    x -= dx;
    iterations_ = k + 1;
    if (!x.allFinite() || std::abs(x[4]) >= 1.5) {  // pitch near 90 deg: Euler angles degenerate
      return FkStatus::kSingular;
    }
    if (dx.cwiseAbs().maxCoeff() <= options_.tolerance) {
      kinematics_->inverse(x, l);
      residual_ = (l - lengths).cwiseAbs().maxCoeff();
      if (residual_ <= options_.tolerance) {
        out = x;
        return FkStatus::kConverged;
      }
    }
  }
  kinematics_->inverse(x, l);
  residual_ = (l - lengths).cwiseAbs().maxCoeff();
  out = x;
  return FkStatus::kMaxIterations;
}

}  // namespace stewart
