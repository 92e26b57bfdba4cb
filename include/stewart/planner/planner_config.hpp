// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Settings of the online planner: the `planner:` section of a rig file. Set-up only (allocates, throws
// ConfigError naming file:line:key); the planner then trusts the values.

#include <cstdint>

#include "stewart/config/config_node.hpp"

namespace stewart::planner {

/// Which velocity bound regulation runs (paper section 2.4).
enum class VelocityScaling {
  kPaper,  ///< lambda_v from the workspace level and kappa (eqs 62-66), the default
  kNone,   ///< lambda_v = 1 everywhere (the paper's comparison run)
};

/// How a pose stream is followed (chosen per stream; the default is PlannerConfig::stream_mode).
enum class StreamMode : std::uint8_t {
  /// The geometric path through the samples is kept and time scales (a B-spline played back
  /// stream_delay behind the timestamps). Samples that would put playback more than stream_max_lag
  /// behind are refused (counted, with the reason).
  kPath,
  /// For live inputs (motion cueing, game telemetry): the platform heads for the newest sample as fast
  /// as the limits allow and never builds a backlog. Older samples not yet reached are dropped (counted);
  /// samples outside the stroke or workspace are clipped to a feasible pose (counted).
  kFollow,
};

struct PlannerConfig {
  double ts = 0.002;                 ///< sampling period [s]
  VelocityScaling velocity_scaling = VelocityScaling::kPaper;
  /// Fraction of the acceleration bounds the filter's switching surface plans with (0, 1]. Below 1 it
  /// brakes a little early, which leaves room when the state-dependent bounds tighten while braking.
  double braking_margin = 0.85;
  /// Stream playback delay [s]: the reference runs this far behind the sample timestamps, so that part
  /// of the path ahead is known. The planner must be able to stop within the known path, so a stream
  /// is followed at full speed only while the lookahead covers the stopping distance: about
  /// v <= 2 * a_leg * delay for leg speed v (0.2 s on the paper's rig gives 0.24 m/s > its 0.2 m/s).
  double stream_delay = 0.2;
  /// Default stream mode of a stream whose start does not name one.
  StreamMode stream_mode = StreamMode::kPath;
  /// Path mode: a sample is refused (SampleResult::kTooFarBehind) when playback is this far behind
  /// its timestamp [s] (the lag includes stream_delay).
  double stream_max_lag = 1.0;
  /// Follow mode: the stream ends (the platform holds the last target at rest, status finished) after
  /// this long without samples [s].
  double follow_end_after = 1.0;
  /// Targets (and stream samples) must keep this distance from both stroke ends [m]; the paths between
  /// them are checked against the exact stroke at path_check_samples points.
  double stroke_margin = 0.001;
  int path_check_samples = 64;
  /// A leg acceleration counts as a violation above limit * (1 + tolerance) (round-off) [-].
  double violation_tolerance = 1e-6;
  /// Accept a finite LegLimits::jerk and enforce it (third-order filter, docs/jerk.md) on moves,
  /// retargets, stops and follow-mode streams. Path-mode streams are not jerk-limited: with a finite
  /// jerk limit their samples are refused (SampleResult::kJerkLimitNoStreams). load_planner_config sets
  /// it when the rig file has a finite limits.jerk. Without it the Planner constructor refuses a
  /// finite jerk (a limit in the kinematics that nothing asked for).
  bool jerk_limited_moves = false;
  /// With jerk_limited_moves: retargets while moving blend from the current state (a quintic matching
  /// pose, pose velocity and pose acceleration) instead of stopping first, and follow-mode streams are
  /// taken (each sample such a blend). Off (for comparison): retargets stop first and follow samples
  /// are refused (SampleResult::kJerkLimitNoStreams).
  bool jerk_blends = true;
  /// With jerk_limited_moves: path-mode streams are taken and jerk-limited (docs/jerk.md, "Path-mode
  /// streams"), the default. Off: their samples are refused (SampleResult::kJerkLimitNoStreams).
  bool jerk_path_streams = true;
};

/// Parses the optional `planner:` section of a rig file's root node (defaults when absent). Keys:
/// ts, velocity_scaling (paper | none), braking_margin, stream_delay, stroke_margin,
/// path_check_samples, violation_tolerance, stream_mode (path | follow), stream_max_lag,
/// follow_end_after, jerk_path_streams (bool). Unknown keys and out-of-range values are errors.
PlannerConfig load_planner_config(const ConfigNode& root);

const char* to_string(VelocityScaling scaling) noexcept;
const char* to_string(StreamMode mode) noexcept;

}  // namespace stewart::planner
