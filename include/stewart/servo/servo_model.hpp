// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Model of one position-controlled servo axis (an electric cylinder behind a CSP drive): a critically
// damped-or-not second-order lag from the commanded position to the actual position, with the drive's own
// velocity and acceleration saturation. Shared by the planner experiments (tracking error of the planned
// commands) and by the simulated CiA 402 drives in hal/virtual, so both see the same drive.

namespace stewart {

struct ServoParams {
  double natural_frequency = 60.0;  ///< omega_n of the lag [rad/s]
  double damping = 1.0;             ///< zeta of the lag [-]; 1 = critically damped
  double max_velocity = 0.25;       ///< drive velocity saturation [m/s]
  double max_acceleration = 1.0;    ///< drive acceleration saturation [m/s^2]
  int substeps = 4;                 ///< integration substeps per update (semi-implicit Euler)
};

struct ServoState {
  double position = 0.0;      ///< [m]
  double velocity = 0.0;      ///< [m/s]
  double acceleration = 0.0;  ///< last applied acceleration [m/s^2]
};

/// RT-safe: no allocation, no exceptions.
class ServoModel {
 public:
  explicit ServoModel(const ServoParams& params = {}) noexcept : params_(params) {}

  void reset(double position) noexcept { state_ = ServoState{position, 0.0, 0.0}; }
  /// Sets position [m] and velocity [m/s] directly (a drive's own stopping ramp moves the axis).
  void set_state(double position, double velocity) noexcept { state_ = ServoState{position, velocity, 0.0}; }
  /// Changes the velocity saturation [m/s] (a drive's configured velocity cap).
  void set_max_velocity(double max_velocity) noexcept { params_.max_velocity = max_velocity; }

  /// Advances the axis by dt [s] towards the commanded position [m]. The command is held over dt
  /// (zero-order hold, as a CSP drive between two SYNCs without interpolation).
  void update(double commanded_position, double dt) noexcept;

  const ServoState& state() const noexcept { return state_; }
  const ServoParams& params() const noexcept { return params_; }

 private:
  ServoParams params_;
  ServoState state_;
};

}  // namespace stewart
