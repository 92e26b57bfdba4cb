// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/virtual/simulation_config.hpp"

#include "hal/canopen/canopen_config.hpp"

namespace stewart::sim {

SimulationConfig parse_simulation_config(const ConfigNode& section) {
  if (!section.is_map()) throw section.error("expected a map (the simulation section)");
  section.expect_only({"natural_frequency", "damping", "max_velocity", "max_acceleration", "following_error_limit",
                       "initial_length", "vendor_id", "product_code", "revision", "home_switch",
                       "negative_limit_switch", "index_phase", "power_on_counts"});
  SimulationConfig s;
  s.servo.natural_frequency = section.get_positive("natural_frequency", s.servo.natural_frequency);
  s.servo.damping = section.get_positive("damping", s.servo.damping);
  s.servo.max_velocity = section.get_positive("max_velocity", s.servo.max_velocity);
  s.servo.max_acceleration = section.get_positive("max_acceleration", s.servo.max_acceleration);
  s.following_error_limit = section.get_positive("following_error_limit", s.following_error_limit);
  if (section.has("initial_length")) s.initial_length = section.get_double("initial_length");
  if (auto v = section.find("vendor_id")) s.vendor_id = canopen::u32_of(*v);
  if (auto v = section.find("product_code")) s.product_code = canopen::u32_of(*v);
  if (auto v = section.find("revision")) s.revision = canopen::u32_of(*v);
  s.home_switch = section.get_double("home_switch", s.home_switch);
  s.negative_limit_switch = section.get_double("negative_limit_switch", s.negative_limit_switch);
  s.index_phase = section.get_double("index_phase", s.index_phase);
  if (auto v = section.find("power_on_counts"))
    s.power_on_counts = static_cast<std::int32_t>(canopen::integer_of(*v, -2147483648ll, 2147483647ll));
  return s;
}

}  // namespace stewart::sim
