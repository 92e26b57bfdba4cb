// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Dimensionless condition number of the twist Jacobian (paper eqs 55-58). RT-safe.

#include "stewart/types.hpp"

namespace stewart {

/// l_c = sqrt(tr(Jp^T Jp) / tr(Jr^T Jr)) (eq 57) of the twist Jacobian J = [Jp Jr] [m].
double characteristic_length(const Mat6& twist_jacobian) noexcept;

/// kappa = sigma_max(Jn) / sigma_min(Jn) with Jn = [Jp, l_c Jr] (eqs 55-58). >= 1; +infinity at a
/// singularity (numerically: kappa above ~1e6, or a non-finite J). Pass the twist Jacobian
/// (Kinematics::twist_jacobian), not the pose Jacobian.
double condition_number(const Mat6& twist_jacobian) noexcept;

}  // namespace stewart
