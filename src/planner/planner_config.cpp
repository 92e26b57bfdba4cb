// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/planner_config.hpp"

#include <cmath>

#include "stewart/config/rig_config.hpp"

namespace stewart::planner {

const char* to_string(VelocityScaling scaling) noexcept {
  switch (scaling) {
    case VelocityScaling::kPaper: return "paper";
    case VelocityScaling::kNone: return "none";
  }
  return "?";
}

const char* to_string(StreamMode mode) noexcept {
  switch (mode) {
    case StreamMode::kPath: return "path";
    case StreamMode::kFollow: return "follow";
  }
  return "?";
}

PlannerConfig load_planner_config(const ConfigNode& root) {
  PlannerConfig c;
  // A finite limits.jerk (parsed with the geometry too) makes the planner jerk-limited, with the
  // jerk blends: moves, retargets, stops and both stream modes (path-mode samples are refused with
  // planner.jerk_path_streams: false).
  if (const auto limits = root.find("limits"); limits && limits->is_map() && limits->has("jerk")) {
    c.jerk_limited_moves = std::isfinite(parse_jerk_limit(*limits));
  }
  const auto section = root.find("planner");
  if (!section) return c;
  const ConfigNode& n = *section;
  if (!n.is_map()) throw n.error("expected a map");
  n.expect_only({"ts", "velocity_scaling", "braking_margin", "stream_delay", "stroke_margin",
                 "path_check_samples", "violation_tolerance", "stream_mode", "stream_max_lag", "follow_end_after",
                 "jerk_path_streams"});
  c.ts = n.get_double_in("ts", 1e-4, 0.1, c.ts);
  if (const auto v = n.find("velocity_scaling")) {
    const std::string s = v->as_string();
    if (s == "paper") {
      c.velocity_scaling = VelocityScaling::kPaper;
    } else if (s == "none") {
      c.velocity_scaling = VelocityScaling::kNone;
    } else {
      throw v->error("expected 'paper' (lambda_v of eqs 62-66) or 'none' (lambda_v = 1), got '" + s + "'");
    }
  }
  c.braking_margin = n.get_double_in("braking_margin", 0.1, 1.0, c.braking_margin);
  c.stream_delay = n.get_double_in("stream_delay", 0.0, 1.0, c.stream_delay);
  c.stroke_margin = n.get_double_in("stroke_margin", 0.0, 0.1, c.stroke_margin);
  c.path_check_samples = n.get_int("path_check_samples", c.path_check_samples);
  if (c.path_check_samples < 2 || c.path_check_samples > 4096) {
    throw n.error_at("path_check_samples", "expected an integer in [2, 4096]");
  }
  if (const auto v = n.find("stream_mode")) {
    const std::string s = v->as_string();
    if (s == "path") {
      c.stream_mode = StreamMode::kPath;
    } else if (s == "follow") {
      c.stream_mode = StreamMode::kFollow;
    } else {
      throw v->error("expected 'path' (keep the path through the samples) or 'follow' (head for the newest sample), got '" + s + "'");
    }
  }
  c.stream_max_lag = n.get_double_in("stream_max_lag", 0.01, 60.0, c.stream_max_lag);
  c.follow_end_after = n.get_double_in("follow_end_after", 0.01, 3600.0, c.follow_end_after);
  c.violation_tolerance = n.get_double_in("violation_tolerance", 0.0, 0.1, c.violation_tolerance);
  c.jerk_path_streams = n.get_bool("jerk_path_streams", c.jerk_path_streams);
  return c;
}

}  // namespace stewart::planner
