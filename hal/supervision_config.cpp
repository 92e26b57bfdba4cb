// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/supervision_config.hpp"

#include <fmt/format.h>

namespace stewart::hal {

SupervisionConfig parse_supervision_config(const ConfigNode& node, const LegLimits& limits) {
  node.expect_only({"following_error_limit_mm", "following_error_time_ms", "stroke_margin_mm",
                    "velocity_tolerance", "send_failure_cycles", "overrun_cycles", "enabled_at_start",
                    "emcy_warnings"});
  SupervisionConfig c;
  c.limits = limits;
  c.following_error_limit = node.get_double_in("following_error_limit_mm", 0.01, 1000.0, 10.0) * 1e-3;
  c.following_error_time = node.get_double_in("following_error_time_ms", 0.0, 10000.0, 20.0) * 1e-3;
  c.stroke_margin = node.get_double_in("stroke_margin_mm", 0.0, 1000.0, 0.5) * 1e-3;
  if (limits.stroke_max - limits.stroke_min <= 2 * c.stroke_margin) {
    throw node.error_at("stroke_margin_mm",
                        fmt::format("{} mm on each end leaves nothing of the {} mm stroke",
                                    c.stroke_margin * 1e3, (limits.stroke_max - limits.stroke_min) * 1e3));
  }
  c.velocity_tolerance = node.get_double_in("velocity_tolerance", 1.0, 10.0, 1.2);
  const auto cycles = [&](const char* key, int fallback) {
    const int n = node.get_int(key, fallback);
    if (n < 1 || n > 10000) throw node.error_at(key, fmt::format("{}: must be 1..10000 cycles", n));
    return static_cast<std::uint32_t>(n);
  };
  c.send_failure_cycles = cycles("send_failure_cycles", 5);
  c.overrun_cycles = cycles("overrun_cycles", 5);
  const std::string mode = node.get_string("enabled_at_start", "hold");
  if (mode == "hold") {
    c.enabled_at_start = EnabledAtStart::kHold;
  } else if (mode == "refuse") {
    c.enabled_at_start = EnabledAtStart::kRefuse;
  } else {
    throw node.error_at("enabled_at_start", fmt::format("'{}': expected hold or refuse", mode));
  }
  if (const auto list = node.find("emcy_warnings")) {
    if (!list->is_sequence()) throw list->error("expected a list of EMCY error codes, e.g. [0x8120]");
    if (list->size() > SupervisionConfig::kMaxWarnings) {
      throw list->error(fmt::format("{} codes: at most {}", list->size(), SupervisionConfig::kMaxWarnings));
    }
    c.emcy_warning_count = 0;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const ConfigNode item = list->at(i);
      const int code = item.as_int();  // YAML integers: 0x8120 or 33056
      if (code < 1 || code > 0xFFFF)
        throw item.error(fmt::format("{}: an EMCY error code is 0x0001..0xFFFF", code));
      c.emcy_warnings[c.emcy_warning_count++] = static_cast<std::uint16_t>(code);
    }
  }
  return c;
}

}  // namespace stewart::hal
