// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Forward kinematics by Newton-Raphson on the pose vector: find x with F(x) = l from a seed (normally
// the previous cycle's pose). RT-safe: noexcept, no allocation, failure is a status.

#include "stewart/kinematics/kinematics.hpp"

namespace stewart {

enum class FkStatus {
  kConverged,      ///< |dx| and |F(x) - l| below tolerance
  kMaxIterations,  ///< no convergence within max_iterations (out holds the last iterate)
  kSingular,       ///< the pose Jacobian became singular (or the iterate left the valid range)
  kInvalidInput,   ///< NaN / infinite / non-positive lengths or a non-finite seed
};

const char* to_string(FkStatus status) noexcept;

struct FkOptions {
  int max_iterations = 10;
  double tolerance = 1e-9;  ///< on every step component [m or rad] and every leg residual [m]
};

class ForwardKinematics {
 public:
  /// Set-up. Keeps a reference: `kinematics` must outlive this object.
  explicit ForwardKinematics(const Kinematics& kinematics, FkOptions options = {});

  /// RT-safe. Solves F(out) = lengths starting at seed. On anything but kConverged `out` holds the last
  /// iterate (or the seed) and must not be trusted.
  FkStatus solve(const LegVector& lengths, const Pose& seed, Pose& out) noexcept;

  int iterations() const noexcept { return iterations_; }  ///< Newton steps of the last solve
  double residual() const noexcept { return residual_; }   ///< max |F(out) - l| of the last solve [m]
  const FkOptions& options() const noexcept { return options_; }

 private:
  const Kinematics* kinematics_;
  FkOptions options_;
  int iterations_ = 0;
  double residual_ = 0;
};

}  // namespace stewart
