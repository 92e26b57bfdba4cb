// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared by stewart-plan and the paper experiments (tools/experiments), over a rig loaded as a
// RigModel (stewart/rig/rig_model.hpp): the target script (moves, stream samples, stop), running the
// planner offline over a script, the per-cycle CSV and the summary. Offline tools: allocate and throw freely.

#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stewart/planner/planner.hpp"
#include "stewart/rig/rig_model.hpp"

namespace stewart::tools {

/// What to feed the planner, in planner time [s]. Angles are radians here (files use degrees).
struct TargetScript {
  struct Move {
    double at = 0;        ///< submitted at this time
    Pose pose = Pose::Zero();
    double duration = 0;  ///< 0 = as fast as allowed
    int line = 0;         ///< source line, for messages
  };
  std::optional<Pose> start;           ///< default: the rig's neutral pose
  std::vector<Move> moves;
  std::vector<planner::StreamSample> stream;  ///< pushed when planner time reaches their timestamp
  std::vector<int> stream_lines;
  std::optional<double> stop_at;
  std::optional<double> end_stream_at;
  std::optional<double> max_time;      ///< run at most this long [s]
};

/// Reads a target file: YAML (.yaml/.yml) or CSV (anything else). Formats in docs/planner.md.
/// Errors name file:line.
TargetScript load_target_script(const std::string& path);

/// Result of a run.
struct PlanSummary {
  double duration = 0;          ///< planner time when the run ended [s]
  double finished_at = -1;      ///< time of the first kFinished after the last move / stream end [s]
  std::uint64_t cycles = 0;
  planner::PlannerCounters counters;
  double worst_velocity_ratio = 0;      ///< max |v| / limit of the commanded lengths (finite differences)
  double worst_acceleration_ratio = 0;  ///< max |a| / limit of the commanded lengths (finite differences)
  double worst_jerk = 0;        ///< max |j| of the commanded lengths (third differences) [m/s^3]
  double worst_jerk_ratio = 0;  ///< max |j| / jerk limit (0 without a jerk limit)
  double min_stroke_margin = 1e9;       ///< smallest distance of any leg to a stroke end [m]
  std::vector<std::string> rejected;    ///< validation failures (target file line: reason)
  std::vector<double> lag_time;         ///< per streaming cycle: PlannerOutput::lag_time [s]
  std::vector<double> lag_distance;     ///< per streaming cycle: distance to the newest sample [m]
  bool numerical_error = false;
  planner::StreamMode stream_mode = planner::StreamMode::kPath;
};

/// Runs `script` on a fresh planner; calls `row` for every cycle (may be empty). Targets that fail
/// validation are reported in the summary and skipped.
PlanSummary run_script(const RigModel& rig, const planner::PlannerConfig& config, const TargetScript& script,
                       const std::function<void(const planner::PlannerOutput&)>& row);

/// CSV with one row per cycle (header names in docs/planner.md). Angles in degrees.
void write_csv_header(std::ostream& out);
void write_csv_row(std::ostream& out, const planner::PlannerOutput& row);

/// Human-readable summary (the last lines of stewart-plan's output).
void print_summary(std::ostream& out, const RigModel& rig, const PlanSummary& s);

}  // namespace stewart::tools
