#include "stewart/planner/planner_config.hpp"

namespace stewart::planner {

const char* to_string(VelocityScaling scaling) noexcept {
  switch (scaling) {
    case VelocityScaling::kPaper: return "paper";
    case VelocityScaling::kNone: return "none";
  }
  return "?";
}

PlannerConfig load_planner_config(const ConfigNode& root) {
  PlannerConfig c;
  const auto section = root.find("planner");
  if (!section) return c;
  const ConfigNode& n = *section;
  if (!n.is_map()) throw n.error("expected a map");
  n.expect_only({"ts", "velocity_scaling", "braking_margin", "stream_delay", "stroke_margin",
                 "path_check_samples", "violation_tolerance"});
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
  c.violation_tolerance = n.get_double_in("violation_tolerance", 0.0, 0.1, c.violation_tolerance);
  return c;
}

}  // namespace stewart::planner
