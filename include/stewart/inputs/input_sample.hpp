// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// What a decoder makes of one packet: a target (neutral-relative axis values, or an absolute pose),
// or an engage / park request. Trivially copyable, fixed size.

#include <array>
#include <cstdint>

#include "stewart/inputs/decode_error.hpp"
#include "stewart/kinematics/motion_axis.hpp"

namespace stewart::inputs {

/// Offsets from the neutral pose, indexed by axis_index(Axis): [surge, sway, heave] m, [roll, pitch, yaw]
/// rad.
using AxisValues = std::array<double, kAxes>;

struct InputSample {
  enum class Kind : std::uint8_t {
    kAxisValues,    ///< `values` are AxisValues: offsets from the neutral pose [m, rad]
    kAbsolutePose,  ///< `values` are a pose [x, y, z, roll, pitch, yaw] in the base frame [m, rad]
    kEngage,        ///< the configured start string
    kPark,          ///< the configured stop string
  };
  Kind kind = Kind::kAxisValues;
  AxisValues values{};
  bool has_sequence = false;  ///< DOF packet: `sequence` is the sender's counter
  std::uint32_t sequence = 0;
  bool has_time = false;  ///< JSON datagram: `time` is the sender's sample time [s]
  double time = 0.0;
};

/// A decoder's answer: `error == kNone` and `sample`, or the reason.
struct DecodeResult {
  DecodeError error = DecodeError::kNone;
  InputSample sample;
  bool ok() const noexcept { return error == DecodeError::kNone; }
};

}  // namespace stewart::inputs
