// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/servo/servo_model.hpp"

#include <algorithm>

namespace stewart {

void ServoModel::update(double commanded_position, double dt) noexcept {
  const int n = std::max(1, params_.substeps);
  const double h = dt / n;
  const double wn = params_.natural_frequency;
  for (int i = 0; i < n; ++i) {
    double a = wn * wn * (commanded_position - state_.position) - 2.0 * params_.damping * wn * state_.velocity;
    a = std::clamp(a, -params_.max_acceleration, params_.max_acceleration);
    const double v = std::clamp(state_.velocity + a * h, -params_.max_velocity, params_.max_velocity);
    state_.acceleration = (v - state_.velocity) / h;
    state_.position += 0.5 * (state_.velocity + v) * h;
    state_.velocity = v;
  }
}

}  // namespace stewart
