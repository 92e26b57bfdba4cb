// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon/stream_support.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace stewart::daemon {

std::string StreamSupport::refusal(planner::StreamMode mode) const {
  const planner::SampleResult why = result(mode);
  if (why == planner::SampleResult::kAccepted) return {};
  std::string text = fmt::format("the planner refuses {}-mode stream samples on this rig ({})",
                                 planner::to_string(mode), planner::to_string(why));
  if (why == planner::SampleResult::kJerkLimitNoStreams) {
    text += fmt::format(": the rig file's limits.jerk = {} m/s^3 is enforced on moves, retargets, stops and "
                        "follow-mode streams, and the rig file's planner.jerk_path_streams: false turns "
                        "jerk-limited path-mode streams off; stream in follow mode, remove that option (or set "
                        "it true), or set limits.jerk to .inf (or remove it) to stream in path mode",
                        jerk_limit);
  }
  return text;
}

std::string StreamSupport::summary() const {
  std::string accepted, refused;
  for (const planner::StreamMode mode : {planner::StreamMode::kPath, planner::StreamMode::kFollow}) {
    std::string& list = accepts(mode) ? accepted : refused;
    list += fmt::format("{}{}", list.empty() ? "" : ", ", planner::to_string(mode));
    if (!accepts(mode)) list += fmt::format(" ({})", planner::to_string(result(mode)));
  }
  return fmt::format("accepted: {}{}", accepted.empty() ? "none" : accepted,
                     refused.empty() ? "" : "; refused: " + refused);
}

StreamSupport probe_stream_support(const Kinematics& kinematics, const WorkspaceMap* map,
                                   const VelocityRegulation& regulation, const planner::PlannerConfig& config,
                                   const Pose& neutral) {
  StreamSupport support;
  support.jerk_limit = kinematics.limits().jerk;
  for (const planner::StreamMode mode : {planner::StreamMode::kPath, planner::StreamMode::kFollow}) {
    planner::Planner probe(kinematics, map, regulation, config);
    if (!probe.reset(neutral)) throw std::runtime_error("stream probe: the planner cannot start at the neutral pose");
    const auto checked = probe.validate_sample({config.ts, neutral}, mode);
    if (!checked.ok()) throw std::runtime_error("stream probe: the neutral pose is not a valid sample: " + checked.reason);
    (mode == planner::StreamMode::kFollow ? support.follow : support.path) = probe.push_sample(checked.value);
  }
  return support;
}

}  // namespace stewart::daemon
