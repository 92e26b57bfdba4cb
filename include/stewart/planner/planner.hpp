// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// The online planner (paper sections 2.1, 2.3, 2.4): one step() per control cycle turns the current
// target (a move or a pose stream) into the commanded pose and the six leg lengths, within the leg
// velocity and acceleration limits.
//
// Threads. The planner object belongs to the loop (RT) thread: reset(), submit(), push_sample(),
// end_stream(), request_stop() and step() are noexcept, never allocate, never lock, never log.
// Targets are validated and prepared OFF the RT thread with validate_move() / validate_sample(), which
// are const, touch only immutable state (kinematics, workspace map, config) and may allocate (they
// return a reason string). What they return (PreparedMove, PreparedSample) are small trivially
// copyable values: pass them through a lock-free queue and hand them to submit() / push_sample() on the
// RT thread. Only validated values can be submitted (their constructors are private).
//
// Streams come in two modes (StreamMode, per stream; the first sample's mode starts it): `path` keeps
// the B-spline through the samples and plays their timestamps back; `follow` heads for the newest
// sample as fast as the limits allow (each newest sample becomes the target of a blend from the current
// state, older unreached ones are dropped). For the UDP or socket input: validate_sample(sample, mode)
// on the receiving thread, hand the PreparedSample over through the lock-free queue, push_sample() it
// on the RT thread; the SampleResult says why a sample was refused.
//
// One cycle (step), each phase a member function of that name:
//   1. adopt_handed_over: a stop request, a new move (a line from rest, or a Hermite blend from the
//      current pose and pose velocity when moving: pose and leg velocities stay continuous), the newest
//      follow sample (the same blend), the end of a stream (end_stream() or follow_end_after of silence).
//      At most one blend candidate per cycle gets the full check (stroke, braking profile); when it
//      fails, the current path runs on and the search resumes next cycle from that cycle's state;
//   2. bounds v+, va+, V+, a-, a+ from T', T'' at the current s (Kinematics::path_derivatives);
//   3. velocity_scaling: workspace level and kappa of the current pose -> lambda_v (paper mode) or 1;
//   4. reference o(t): cosine law of eq 67 stretched to the move's duration ("as fast as allowed" when
//      the duration is 0), or a path-mode stream's timestamps played back with a fixed delay;
//   5. path_acceleration: the improved scaling filter (scaling_filter.hpp) under min(lambda_v V+,
//      braking profile: the speed from which the end of the known path is reachable at rest,
//      braking_profile.hpp) and [a-, a+] (least violation when a+ < a-), and the exact two-period landing;
//   6. commit_next: integrate s (never backwards, never past the known end); lower sdot_k+1 if the leg
//      velocities T'(s_k+1) sdot_k+1 would exceed the limit; then the commanded-length guard: the next
//      command T(s_k+1) is checked against the two commanded before it, and s_k+1 is corrected until
//      its finite differences (l_k+1 - l_k) / Ts and (l_k+1 - 2 l_k + l_k-1) / Ts^2 are within the limits.
//      Only when no s_k+1 >= s_k on the path allows that is the cycle flagged infeasible (the least
//      acceleration excess is then commanded, the velocity limit and the stroke still hold);
//   7. write_row: the output row k;
//   8. advance: the state moves to k+1, mode transitions (arrival, stop, end of a stream).
// Row k: pose P(s_k), lengths l_k = T(s_k), velocities (l_k - l_k-1) / Ts, accelerations
// (l_k+1 - 2 l_k + l_k-1) / Ts^2 and jerks (l_k+1 - 3 l_k + 3 l_k-1 - l_k-2) / Ts^3 of the commanded
// lengths (l_k+1 is decided in cycle k), and the planner's own model of them, path_velocities T' sdot
// and path_accelerations T' sddot + T'' sdot^2. Send `lengths` to the drives.
//
// Jerk limit (docs/jerk.md). With a finite LegLimits::jerk (accepted only with
// PlannerConfig::jerk_limited_moves) the path acceleration s'' is state: phase 2 adds the jerk bounds
// (jerk_bounds.hpp), phase 5 runs the third-order filter (jerk_filter.hpp) under the speed cap seen
// ahead over the distance of a jerk-limited stop, and phase 6 judges the third difference of the
// commanded lengths too. With PlannerConfig::jerk_blends (the default) retargets and follow-mode
// samples blend along a quintic that matches the current pose acceleration; without it retargets stop
// on the current path first and then move from rest, and follow samples are refused. Path-mode streams
// (PlannerConfig::jerk_path_streams, the default; refused when it is off) carry the jerk caps in the
// stream's profile, and the filter follows the sample time law onto an end of the known path that moves. Velocity and acceleration are hard, the jerk soft: where the jerk-limited motion would
// lose them, the period is the second-order step (PlannerOutput::jerk_relaxed). With an infinite jerk
// limit none of this runs.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "stewart/kinematics/forward_kinematics.hpp"
#include "stewart/kinematics/kinematics.hpp"
#include "stewart/planner/bounds.hpp"
#include "stewart/planner/braking_profile.hpp"
#include "stewart/planner/jerk_bounds.hpp"
#include "stewart/planner/jerk_braking.hpp"
#include "stewart/planner/jerk_filter.hpp"
#include "stewart/planner/path.hpp"
#include "stewart/planner/planner_config.hpp"
#include "stewart/planner/scaling_filter.hpp"
#include "stewart/planner/time_law.hpp"
#include "stewart/types.hpp"
#include "stewart/workspace/velocity_regulation.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace stewart::planner {

/// Result of step(). Positive: working or done (output valid). Negative: error.
enum class Status : std::int8_t {
  kIdle = 1,             ///< at rest, no target yet (after reset) or after a completed stop
  kMoving = 2,           ///< following a move
  kFinished = 3,         ///< at rest at the end of the last move, holding it
  kStreaming = 4,        ///< following a pose stream
  kStreamWaiting = 5,    ///< stream: at rest at the end of the known path, waiting for samples
  kStopping = 6,         ///< braking on the current path after request_stop()
  kNotReset = -1,        ///< step() before a successful reset(): nothing to command, output not valid
  kTargetRejected = -2,  ///< this cycle: a submitted move could not be followed from the current state
                         ///< (its path leaves the stroke); the planner stops on the current path instead
  kNumericalError = -3,  ///< a non-finite value appeared; the last good command is held (reset needed)
};
const char* to_string(Status status) noexcept;
inline bool is_error(Status status) noexcept {
  return static_cast<int>(status) < 0;
}

/// A move request: go to `pose` in `duration` seconds (cosine law of eq 67, stretched), or as fast as
/// the limits allow when duration <= 0. `id` is echoed in the output (0 = none).
struct MoveRequest {
  Pose pose = Pose::Zero();
  double duration = 0;  ///< [s]
  std::uint64_t id = 0;
  /// Fraction (0, 1] of the leg velocity and acceleration limits this move is planned with (a gentle
  /// park); braking after a stop keeps it. Streams and reset() plan with the full limits.
  double limit_scale = 1.0;
};

/// A validated move (made by Planner::validate_move only). Trivially copyable, fixed size.
class PreparedMove {
 public:
  PreparedMove() = default;  ///< an invalid move; submit() ignores it
  bool valid() const noexcept { return valid_; }
  const MoveRequest& request() const noexcept { return request_; }

 private:
  friend class Planner;
  MoveRequest request_;
  bool valid_ = false;
};

/// One streamed pose with its timestamp in the sender's clock [s] (strictly increasing).
struct StreamSample {
  double time = 0;
  Pose pose = Pose::Zero();
};

/// A validated stream sample (made by Planner::validate_sample only), with the mode of the stream it
/// belongs to. In follow mode a pose outside the stroke or workspace is clipped to a feasible pose by
/// the validator (clipped() true); in path mode it is refused.
class PreparedSample {
 public:
  PreparedSample() = default;
  bool valid() const noexcept { return valid_; }
  const StreamSample& sample() const noexcept { return sample_; }
  StreamMode mode() const noexcept { return mode_; }
  bool clipped() const noexcept { return clipped_; }

 private:
  friend class Planner;
  StreamSample sample_;
  StreamMode mode_ = StreamMode::kPath;
  bool clipped_ = false;
  bool valid_ = false;
};

/// What push_sample() did with a sample.
enum class SampleResult : std::uint8_t {
  kAccepted = 0,
  kInvalid,            ///< not made by validate_sample, or the planner is not reset / in fault
  kBusy,               ///< path mode: a new stream needs the platform at rest (a move or stop runs)
  kTimeNotIncreasing,  ///< path mode: the time is not after the previous sample's
  kBufferFull,         ///< path mode: no room for the sample in the stream ring
  kLeavesStroke,       ///< path mode: the path segment through the sample leaves the stroke
  kTooFarBehind,       ///< path mode: playback is more than stream_max_lag behind the sample
  kModeMismatch,       ///< the sample's mode differs from the running stream's
  /// The planner runs with a jerk limit, which it does not enforce on this stream: path mode when
  /// PlannerConfig::jerk_path_streams is off, follow mode when PlannerConfig::jerk_blends is off
  kJerkLimitNoStreams,
};
const char* to_string(SampleResult result) noexcept;

/// Validation result (not RT: holds a string).
template <class Prepared>
struct Checked {
  Prepared value;      ///< valid() only when ok
  std::string reason;  ///< empty when ok; otherwise what was wrong, with the numbers
  bool ok() const noexcept { return value.valid(); }
};

/// Counters since reset() (monotonic).
struct PlannerCounters {
  std::uint64_t cycles = 0;
  /// No next commanded length within both limits existed (see planner.hpp, phase 6; docs/planner.md)
  std::uint64_t infeasible_cycles = 0;
  std::uint64_t empty_bounds_cycles = 0;    ///< a+ < a- at (s, sdot) (the filter used least violation)
  std::uint64_t length_guard_cycles = 0;    ///< s_k+1 corrected by the commanded-length guard
  std::uint64_t converted_cycles = 0;       ///< same-signed bounds handled by the converter
  std::uint64_t velocity_guard_cycles = 0;  ///< sdot lowered so that the next leg velocities stay in limit
  std::uint64_t acceleration_violation_cycles =
      0;  ///< commanded |a_i| above the limit (all on infeasible cycles)
  std::uint64_t velocity_violation_cycles = 0;  ///< commanded |v_i| above the limit (stays 0)
  std::uint64_t empty_jerk_bounds_cycles = 0;   ///< jerk limit: j+ < j- at (s, sdot, sddot) (least violation used)
  std::uint64_t jerk_violation_cycles = 0;  ///< jerk limit: commanded |j_i| above it (all on infeasible cycles)
  std::uint64_t jerk_relaxed_cycles = 0;    ///< jerk limit: second-order steps (PlannerOutput::jerk_relaxed)
  std::uint64_t end_clamp_cycles = 0;  ///< s would have passed the end of the known path and was clamped
  std::uint64_t moves = 0;             ///< moves adopted
  std::uint64_t retargets = 0;         ///< moves adopted while moving (blend paths)
  std::uint64_t rejected_moves = 0;    ///< submitted moves rejected at adoption
  std::uint64_t deferred_moves = 0;    ///< retargets that stopped first (no feasible blend), then moved
  /// Cycles on which a target waited for the adoption budget (one full blend check per cycle): the
  /// current path ran on, and the search went on from the next candidate at the next cycle's state.
  std::uint64_t adoption_waits = 0;
  std::uint64_t neutral_detours = 0;  ///< follow: the line to a sample left the stroke, so via the neutral pose
  std::uint64_t stream_samples = 0;    ///< samples appended to the stream path
  std::uint64_t rejected_samples = 0;  ///< samples refused, every reason (SampleResult other than kAccepted)
  std::uint64_t refused_lag = 0;       ///< of those: kTooFarBehind (path mode fell behind)
  std::uint64_t refused_buffer_full = 0;  ///< of those: kBufferFull
  std::uint64_t dropped_samples = 0;  ///< follow mode: samples superseded by a newer one before being reached
  std::uint64_t clipped_samples = 0;  ///< follow mode: samples clipped to a feasible pose by the validator
  std::uint64_t stops = 0;            ///< request_stop() calls honoured
};

/// Everything about one cycle (also the telemetry snapshot). Units: s [-], sdot [1/s], sddot [1/s^2].
struct PlannerOutput {
  Status status = Status::kNotReset;
  double time = 0;         ///< planner time of this row [s] since reset
  double o = 0, odot = 0;  ///< reference (after the eq 31 saturation of odot)
  double s = 0, sdot = 0, sddot = 0;
  double sdddot = 0;    ///< jerk limit: mean s''' over the period [1/s^3] (0 without one)
  double s_end = 0;     ///< end of the known local path
  PathBounds bounds;    ///< v+, va+, V+, a-, a+ at (s, sdot)
  JerkBounds jerk_bounds;  ///< jerk limit: j-, j+ at (s, sdot, sddot) (+-kNoJerkBound without one)
  double v_scaled = 0;  ///< lambda_v min(v+, 0.95 va+) (planned_speed_bound, bounds.hpp) [1/s]
  double v_filter = 0;  ///< velocity bound given to the filter: min(v_scaled, stopping bound) [1/s]
  double lambda_v = 1;  ///< velocity scaling coefficient (eq 66)
  double kappa = 0;     ///< dimensionless condition number at the pose (eq 58)
  WorkspaceLevel level = WorkspaceLevel::kOutside;
  Pose pose = Pose::Zero();               ///< commanded pose P(s)
  LegVector lengths = LegVector::Zero();  ///< commanded leg lengths T(s) [m]
  /// Commanded: (l_k - l_k-1) / Ts, the backward difference of the commanded lengths [m/s]
  LegVector velocities = LegVector::Zero();
  /// Commanded: (l_k+1 - 2 l_k + l_k-1) / Ts^2, the second difference of the commanded lengths [m/s^2]
  LegVector accelerations = LegVector::Zero();
  /// Commanded: (l_k+1 - 3 l_k + 3 l_k-1 - l_k-2) / Ts^3, the third difference of the commanded
  /// lengths [m/s^3] (computed with or without a jerk limit)
  LegVector jerks = LegVector::Zero();
  LegVector path_velocities = LegVector::Zero();     ///< the planner's model: T'(s) sdot [m/s]
  LegVector path_accelerations = LegVector::Zero();  ///< the planner's model: T' sddot + T'' sdot^2 [m/s^2]
  double velocity_ratio = 0;                         ///< max_i |velocities_i| / limit (commanded)
  double acceleration_ratio = 0;                     ///< max_i |accelerations_i| / limit (commanded)
  double jerk_ratio = 0;  ///< max_i |jerks_i| / jerk limit (commanded); 0 without a jerk limit
  bool infeasible = false;              ///< no next commanded length within both limits existed (phase 6)
  bool converted = false;               ///< converter active this cycle
  bool velocity_guarded = false;        ///< sdot_k+1 lowered this cycle (leg velocity model)
  bool length_guarded = false;          ///< s_k+1 corrected by the commanded-length guard this cycle
  bool acceleration_violation = false;  ///< acceleration_ratio above 1 (+ tolerance) this cycle
  bool jerk_violation = false;          ///< jerk_ratio above 1 (+ tolerance) this cycle
  /// Jerk limit: this period was the second-order step (the jerk-limited motion could no longer stop
  /// on the end of the path, or stay below V+, within the acceleration limit); only the jerk may be
  /// above its limit, and the row is flagged infeasible when it is.
  bool jerk_relaxed = false;
  std::uint32_t path_id = 0;            ///< increments whenever a new local path is adopted
  std::uint64_t target_id = 0;          ///< MoveRequest::id of the current move (0 for streams / none)
  StreamMode stream_mode = StreamMode::kPath;  ///< mode of the current (or last) stream
  /// Streaming lag [s]. Path mode: newest sample time minus the sample time at s (includes
  /// stream_delay). Follow mode: arrival of the newest sample minus arrival of the recent sample
  /// nearest to the commanded pose. 0 when not streaming.
  double lag_time = 0;
  /// Distance from the commanded pose to the newest sample [m] (angles weighted by the platform's
  /// joint radius); 0 when not streaming.
  double lag_distance = 0;
  PlannerCounters counters;
};

class Planner {
 public:
  /// Set-up (not RT; allocates nothing afterwards). The kinematics, map and regulation must outlive the
  /// planner. `map` may be null: every pose is then classified kRated (lambda_v = 1, no reachable check).
  Planner(const Kinematics& kinematics, const WorkspaceMap* map, const VelocityRegulation& regulation,
          const PlannerConfig& config);

  // ---- off the RT thread (const, thread-safe against the RT calls; may allocate) ----
  /// Empty when the pose may be commanded: finite, stroke with config().stroke_margin, joint limits,
  /// and reachable in the workspace map; otherwise the reason.
  std::string check_pose(const Pose& pose) const;
  /// Validates a move from `from` (normally the latest commanded pose from telemetry): the target pose
  /// (check_pose), the duration, and the straight segment from `from` sampled against the stroke.
  Checked<PreparedMove> validate_move(const MoveRequest& request, const Pose& from) const;
  /// Validates one stream sample (finite time, check_pose).
  Checked<PreparedSample> validate_sample(const StreamSample& sample) const {
    return validate_sample(sample, config_.stream_mode);
  }
  /// Validates one sample of a stream of the given mode: finite time; path mode: check_pose; follow
  /// mode: a pose that fails check_pose is clipped to the feasible pose nearest to it on the segment
  /// from the neutral pose (bisection, 1e-5 of the segment).
  Checked<PreparedSample> validate_sample(const StreamSample& sample, StreamMode mode) const;

  // ---- RT thread: noexcept, no allocation ----
  /// Starts at rest at `pose` (for example forward kinematics of the drive feedback at enable; see
  /// reset_from_lengths). Clears targets, stream and counters. False (and not reset) when the pose is
  /// not finite or outside the stroke.
  bool reset(const Pose& pose) noexcept;
  /// reset() at the pose whose leg lengths are `lengths` (forward kinematics from `seed`, normally the
  /// neutral pose or the last command). False when FK does not converge or the pose is infeasible.
  bool reset_from_lengths(const LegVector& lengths, const Pose& seed) noexcept;
  /// Hands over a move; it is adopted at the next step() (a later submit() replaces an unadopted one).
  /// Ends a stream in progress (the move blends from the current state). Invalid moves are ignored.
  void submit(const PreparedMove& move) noexcept;
  /// Appends a stream sample. The first sample while not streaming starts a stream, which needs the
  /// platform at rest (idle / finished / stream waiting); otherwise the sample is refused (false).
  /// False also when the time does not increase, the ring is full, or the new segment leaves the stroke.
  SampleResult push_sample(const PreparedSample& sample) noexcept;
  /// The stream has ended: the path is extended to the last sample, where the platform comes to rest.
  void end_stream() noexcept;
  /// Brake to rest on the current path within the limits (faults, stream time-out, SIGTERM). Any
  /// pending move is dropped; status kStopping, then kIdle at rest.
  void request_stop() noexcept;
  /// One control cycle. Fills `out` (see PlannerOutput) and returns out.status.
  Status step(PlannerOutput& out) noexcept;

  const LocalPath& path() const noexcept { return path_; }  ///< the current local path
  const PlannerCounters& counters() const noexcept { return counters_; }
  const PlannerConfig& config() const noexcept { return config_; }
  const Kinematics& kinematics() const noexcept { return *kin_; }
  bool at_rest() const noexcept { return state_.sdot == 0.0; }
  /// The jerk limit is enforced (finite LegLimits::jerk with PlannerConfig::jerk_limited_moves).
  bool jerk_limited() const noexcept { return jerk_limited_; }

 private:
  enum class Mode : std::uint8_t { kUninitialised, kIdle, kMove, kFinished, kStream, kStopping, kFault };

  struct Eval {  // the path and the legs at one s
    PathPoint p;
    LegVector T, dT, ddT;
  };
  struct Cycle {  // what one step() works out, phase by phase
    PathBounds bounds;
    double lambda = 1, kappa = 0, v_scaled = 0, v_filter = 0;
    WorkspaceLevel level = WorkspaceLevel::kOutside;
    Reference ref;
    double sddot = 0;   // what happens to sdot over the period
    FilterState state;  // (s, sdot) at k+1
    // jerk limit only
    LegVector dddT = LegVector::Zero();  // T''' at s_k
    JerkBounds jerk_bounds;
    JerkFilterState jerk_next;  // the third-order filter's state at k+1
    double sddot_next = 0;      // s'' at k+1 after the guards
    double sdddot = 0;          // (s''_k+1 - s''_k) / Ts
    Eval next;          // the path and legs at s_k+1
    bool converted = false, velocity_guarded = false, length_guarded = false, infeasible = false;
    bool end_clamped = false;
    bool jerk_relaxed = false;  // jerk limit: the second-order step (PlannerOutput::jerk_relaxed)
    bool path_return = false;   // jerk limit: the guard's length lies past a turn of the path
    // jerk limit, path-mode stream: the bound a landing from s_k fits within [1/s^2] (0: none), its end
    double landing_decel = 0, landing_end = 0;
  };
  struct FollowState {
    bool active = false;      // a follow stream runs
    bool ending = false;      // end_stream() or silence: finish at the last target
    PreparedSample pending;   // newest sample, not adopted yet
    bool via_neutral = false; // heading for the neutral pose because the line to `pending` left the stroke
    double last_arrival = 0;  // planner time of the newest sample [s]
  };
  struct RecentSample {
    Pose pose = Pose::Zero();
    double arrival = 0;  // planner time [s]
  };
  static constexpr std::size_t kRecentSamples = 256;  // follow lag: the samples searched for the pose
  static constexpr int kMoveProfileNodes = 33;        // braking profile of a move or blend
  /// Braking profile of a path-mode stream: a node every 3 mm of leg travel (up to 129 nodes: 0.38 m
  /// ahead, several stopping distances).
  static constexpr double kStreamProfileLegStep = 0.003;
  static constexpr int kSegmentStrokeChecks = 4;  // points checked on each new stream segment
  /// Jerk limit, path-mode stream: control point intervals the reference's speed ahead is averaged
  /// over (sample times jitter: one interval's rate can be several times the next one's).
  static constexpr int kStreamRatePoints = 8;
  // A follow target is adopted every few cycles, so its blend is checked more coarsely (the
  // commanded-length guard keeps the stroke hard on every cycle anyway).
  static constexpr int kFollowStrokeChecks = 8;  // points checked on a follow blend
  static constexpr int kFollowProfileNodes = 9;  // braking profile of a follow blend
  /// A blend's check points (after its start) keep this fraction of config().stroke_margin inside the
  /// stroke, so that the cubic between them does not reach a stroke end.
  static constexpr double kBlendStrokeMargin = 0.5;
  static constexpr int kGuardIterations = 8;    // Newton steps of the commanded-length guard
  static constexpr int kGoldenIterations = 40;  // least-excess search when none is admissible
  static constexpr int kJerkGuardScan = 8;  // jerk limit: window-intersection steps before the least-excess search
  /// Jerk limit: steps of the march along the path for a return into the windows (return_into_windows).
  static constexpr int kReturnScan = 64;
  /// ... each this share of the step over which the leg furthest from its window cannot reach it.
  static constexpr double kReturnStepShare = 0.5;
  static constexpr int kReturnRefine = 16;  // regula-falsi (Illinois) tries on the brackets of one march
  /// ... and a return counts only while the path stays within this many velocity windows of l_k (what
  /// it skips is no more than the legs travel in that many periods at the velocity limit).
  static constexpr double kReturnReach = 2.0;
  /// The guard aims this far inside the limits (relative), so that round-off never crosses them.
  static constexpr double kGuardMargin = 1e-7;
  /// Newton aims this fraction of one cycle's acceleration window inside the violated bound.
  static constexpr double kGuardAim = 1e-4;
  /// Jerk limit: the filter plans with this share of it. A constant-jerk arc sampled on the grid has a
  /// third difference of exactly its jerk, and the bounds move with the state within a period; the
  /// rest is the commanded-length guard's room.
  static constexpr double kJerkPlanningShare = 0.98;
  /// Jerk limit: the filter's speed cap and acceleration bounds are this share of the planner's (the
  /// bounds move with s and sdot within a period; at the bound exactly the guard would trim every cycle).
  static constexpr double kJerkModeShare = 0.99;
  /// Jerk limit: fixed-point passes of the speed range the planning jerk bounds are taken over (the top
  /// speed depends on the fall rate, the rate on the range).
  static constexpr int kJerkRangePasses = 3;
  /// Jerk limit: a guard correction up to this fraction of the filter's step keeps the filter's state;
  /// a larger one re-estimates sdot and sddot from the commanded steps.
  static constexpr double kSmallCorrection = 1e-3;
  static constexpr double kVelocityPenalty = 1e3;    // velocity excess weight in the least-excess search
  /// Jerk limit: weight of the velocity and acceleration excess against the jerk excess (each in units
  /// of its own window) in the least-excess search; above the ratio of their windows, a / (J Ts), at
  /// any limits the rig files allow, so that no jerk is bought with acceleration.
  static constexpr double kHardPenalty = 1e9;
  /// Jerk limit: a third difference of the commanded lengths beyond the jerk window by at most this
  /// much is round-off (eight round-offs of a ~2 m length), not flagged [m].
  static constexpr double kJerkRoundOff = 8e-13;
  /// Jerk limit: the period is the second-order step when the constant deceleration that stops on the
  /// end of the path, sdot^2 / (2 (s_end - s)), exceeds this share of the deceleration bound (a
  /// jerk-limited stop planned with the braking margin stays below it; a stop that fell behind, because
  /// the jerk bounds narrowed under it, would soon need more than the acceleration limit).
  static constexpr double kRelaxedLandingShare = 0.99;
  /// Jerk limit: points along the way left (the last at the end) where the deceleration bound of that
  /// stop is taken, once the constant deceleration passes half the bound here.
  static constexpr int kRelaxedLandingPoints = 4;
  /// Jerk limit: the stop onto the end is looked at (the points above) once the constant deceleration
  /// onto it passes this share of the deceleration bound here; before, the braking profile's curve
  /// onto the caps ahead is the criterion of the second-order step.
  static constexpr double kRelaxedLookOutShare = 0.5;
  /// Jerk limit: ... and already when it exceeds this share while the jerk-limited stop with the full
  /// bounds no longer fits before the end (the second-order stop still has room then).
  static constexpr double kRelaxedBehindShare = 0.8;
  static constexpr double kArrivalTolerance = 1e-9;  // |s_end - s| and sdot below this: arrived [-], [1/s]
  static constexpr double kEndRoundOff = 1e-12;      // relative slack of the end-of-path landing test
  static constexpr double kMovingSpeed = 1e-12;      // pose speed below this counts as at rest [m/s]
  static constexpr double kMinBlendTangent = 1e-6;   // shortest blend start tangent [m]
  static constexpr double kAlongChord = 0.99;  // |cosine| above which a pose velocity is along the chord line
  static constexpr double kRegularStartSlack =
      1e-9;  // a blend start at V+ (1 + this) still counts as regular
  /// Jerk limit: a quintic blend starts at the current state (sdot a little above the speed bound is
  /// slowed at the jerk bound, as on the current path), up to this much above it.
  static constexpr double kJerkStartSlack = 0.02;
  /// Jerk limit: a blend's jerk-limited stop from its start (braking margin of the start bounds) must
  /// take at most this share of the blend, which leaves room for the bounds to tighten on the way.
  static constexpr double kJerkBlendStopShare = 0.5;
  /// Jerk limit: a blend's speed caps keep the leg jerk of its own curvature at constant speed within
  /// this share of the limit (BrakingProfile::apply_jerk_caps).
  static constexpr double kJerkCapShare = 0.35;
  /// Jerk limit: the same on a path-mode stream's profile nodes. A stream is played back near a steady
  /// speed (the sample rate), where the path's own jerk and acceleration at that speed are most of what
  /// the legs do: a blend's share would hold a stream that the limits allow below its sample rate.
  static constexpr double kJerkStreamCapShare = 0.7;
  /// Jerk limit: the largest node spacing of a path-mode stream's profile [-] (control points). The
  /// cap look-ahead needs the profile over a jerk-limited stop's reach, hundreds of samples at a high
  /// sample rate; the leg-travel rule (kStreamProfileLegStep) still places the nodes where legs move.
  static constexpr double kJerkStreamProfileStep = 1.0;
  /// Jerk limit, path-mode stream: the deceleration bound a stop plans with (the smallest over its
  /// way) keeps at least this share of the bound here.
  static constexpr double kStreamDecelerationFloor = 0.25;
  /// Jerk limit, path-mode stream: that way ends at the first node whose speed cap is below this share
  /// of the current speed (behind such a wall of V+ the bounds at rest are tiny where T' is large; the
  /// braking curve brings the speed down to the wall; seed 7 case 625 had |a| 1.78 times the limit).
  static constexpr double kStreamStopCapShare = 0.25;
  /// Jerk limit, path-mode stream: the rates the cap look-ahead's reach is taken with keep at least
  /// this share of the jerk bounds at rest here (s' = s'' = 0, J / |T'|): where the offsets nearly
  /// close the bounds (j- -> 0 near a reversal), the reach of a slow-down at those momentary rates
  /// spans the stream far ahead, and the cap there pulled the speed down at full deceleration.
  static constexpr double kStreamReachRateFloor = 0.25;
  /// Jerk limit: over the first part of a blend, the jerk bounds keep at least this share of the s'''
  /// that moves the fastest leg's jerk by the whole limit on both sides of zero.
  static constexpr double kJerkBlendRoom = 0.25;
  /// Jerk blends: a speed-up keeps the leg jerk offset 3 |T''| s' s'' within this share of the limit.
  static constexpr double kJerkAccelerationShare = 0.2;
  /// Jerk limit: a blend's |P'| stays above this share of the smaller end tangent at
  /// kJerkBlendTangentChecks - 1 inner points.
  static constexpr double kJerkBlendTangentShare = 0.3;
  static constexpr int kJerkBlendTangentChecks = 16;
  /// A follow blend begun on a detour through the neutral pose stays within the per-coordinate box of
  /// its start, the neutral pose and its target, widened by this much [m; angles at angle_radius_].
  static constexpr double kDetourBoxSlack = 0.01;

  void evaluate(double s, Eval& e) const noexcept;
  /// The path bounds at s for the path speed sdot [1/s], under the planning limits. RT-safe.
  PathBounds bounds_at(double s, double sdot) const noexcept;
  /// True when the cubic Hermite blend (x0, m0) -> (target, m1) on u in [0, 1] keeps every pose
  /// coordinate within [lo - slack, hi + slack] (closed form: the extremes of each cubic). RT-safe.
  bool blend_within(const Pose& x0, const Vec6& m0, const Pose& target, const Vec6& m1, const Pose& lo,
                    const Pose& hi) const noexcept;
  /// Samples `path` at n + 1 evenly spaced points of [a, b]: the index of the first point outside the
  /// stroke or the joint limits (its leg lengths in `l`), or -1. The one stroke-sampling loop.
  /// Points after the first must also keep `margin` [m] inside both stroke ends, and so must the legs
  /// between the points (a cubic through their lengths and T', near the stroke ends).
  int first_outside_stroke(const LocalPath& path, double a, double b, int n, LegVector& l,
                           double margin = 0.0) const noexcept;
  static constexpr double kSagBand = 0.05;  // [m] intervals this near a stroke end are judged between points
  /// The rig's leg limits with velocity and acceleration times `scale` (MoveRequest::limit_scale).
  LegLimits scaled_limits(double scale) const noexcept;
  /// The limits the current path is planned and guarded with: scaled_limits(limit_scale_).
  LegLimits planning_limits() const noexcept { return scaled_limits(limit_scale_); }
  enum class Adoption : std::uint8_t {
    kAdopted,  ///< the new path runs from this cycle on
    kWaiting,  ///< this cycle's budget is spent: the current path runs on, the search resumes next cycle
    kNone,     ///< no candidate stays in the stroke and starts regular
  };
  /// A line (at rest) or a blend (moving) from the current state to `target`, planned with the leg
  /// limits times limit_scale, with its braking profile. The blend candidates are tried from
  /// search_next_ on; at most one of them per call gets the full check (stroke and braking profile,
  /// the costly part), so that one cycle's share of an adoption is bounded. Every check judges the
  /// candidate from this cycle's state, so a blend adopted after waiting still starts exactly there.
  Adoption adopt_target(const Pose& target, double duration, std::uint64_t id, double limit_scale,
                        int stroke_checks, int profile_nodes) noexcept;
  /// Jerk limit: the deceleration bound a- at rest at the end of the path [1/s^2], where T' is all that
  /// is left (the narrowest towards the end of a move); evaluated once per path and end. RT-safe.
  double end_rest_deceleration() noexcept;
  /// Jerk limit: the start of a blend candidate and the jerk-limited stop from it.
  struct BlendStart {
    bool regular = false;  ///< no near-stop of |P'|, jerk room at the start, the stop fits the blend
    BrakingRates rates;    ///< the stop's rates (with the braking margin)
    double reach = 0;      ///< the stop's distance [-]
    LegVector dddT = LegVector::Zero();  ///< T'''(0) [m]
  };
  /// Jerk limit: the start (u, u_acc) of the blend candidate in probe_, with start derivatives dT, ddT
  /// and bounds b: |P'| does not nearly vanish on the way, the jerk bounds keep room both ways at the
  /// start, and the jerk-limited stop from it reaches rest within kJerkBlendStopShare of the blend.
  /// Needs no braking profile (a few path and kinematics evaluations), so it runs before the costly
  /// checks.
  BlendStart jerk_blend_start(const LegVector& dT, const LegVector& ddT, const PathBounds& b, double u,
                              double u_acc, double j_limit) const noexcept;
  /// Jerk limit: over the stop of a regular `start`, the speed u within the spare profile's jerk caps
  /// and the jerk bounds with room at the states the stop passes. After the profile's build and caps.
  bool jerk_blend_stops(const BlendStart& start, double u, double u_acc, double j_limit) noexcept;
  /// Continues the adoption of adopting_ (a move handed over by submit()).
  void adopt_move() noexcept;
  BrakingProfile& profile() noexcept { return profiles_[static_cast<std::size_t>(active_profile_)]; }
  BrakingProfile* spare_profile() noexcept {
    return &profiles_[static_cast<std::size_t>(active_profile_ ^ 1)];
  }
  void adopt_follow_target() noexcept;
  /// The current path at s points away from the move's target (weighted dot product below zero).
  bool heads_away_from_target() const noexcept;
  /// Follow mode: the pose velocity points away from the target, or braking on a line at the leg
  /// acceleration limit from it would not stop short of the target's projection on it.
  bool must_brake_for_target() const noexcept;
  void remember_sample(const Pose& pose, double time) noexcept;
  SampleResult refuse(SampleResult why) noexcept;
  Reference stream_reference() noexcept;
  double stream_time_at(double s) const noexcept;
  /// Path-mode stream: the reference's mean speed [1/s] over the next kStreamRatePoints control point
  /// intervals known from the cursor (0 when none is known). RT-safe.
  double stream_rate_ahead() const noexcept;
  void update_lag(const Pose& pose) noexcept;
  Status fail_numerical(PlannerOutput& out) noexcept;
  // the phases of step()
  void adopt_handed_over() noexcept;
  double velocity_scaling(double& kappa, WorkspaceLevel& level) const noexcept;
  Reference reference() noexcept;
  /// Where filter_speed_bound reads the braking profile: at the look-ahead point half a period beyond
  /// s_k+1 (the jerk-limited step's return under the curve), or its smallest value from s_k+1 to that
  /// point (the second-order filter's speed bound).
  enum class ProfileReading { kAtLookAheadPoint, kSmallestOverWindow };
  /// The speed bound given to the filter: min(v_scaled, the braking profile read as `reading` says).
  /// RT-safe.
  double filter_speed_bound(double v_scaled, ProfileReading reading) const noexcept;
  /// Path-mode stream: the braking profile extended to the known end (with the jerk caps when
  /// jerk-limited). Both filters.
  void extend_stream_profile() noexcept;
  double path_acceleration(const PathBounds& b, const Reference& ref, double v_scaled, Cycle& c) noexcept;
  /// Jerk bounds at s that hold for s' in [sdot, v_high] and s'' in [a-, a+] (corners; phase 2).
  JerkBounds planning_jerk_bounds(const PathBounds& b, double v_high, const LegVector& dddT,
                                  double j_limit) const noexcept;
  /// Phase 5 with a jerk limit: the third-order filter's next state into c.jerk_next.
  void path_jerk(const PathBounds& b, const Reference& ref, double v_scaled, Cycle& c) noexcept;
  void commit_next(double a, Cycle& c) noexcept;
  // The second-order step's state at k+1 from s_k at a2 [1/s^2]; `lands`: a landing onto s_end. RT-safe.
  JerkFilterState second_order_next(double a2, bool lands, double s_end) const noexcept;
  /// s_k+1 near s_try whose T(s_k+1) has finite differences within `lim` (c.next evaluated there).
  double commanded_length_guard(double s_try, double s_end, const LegLimits& lim, Cycle& c) noexcept;
  // The steps of the commanded-length guard.
  /// Windows of the next commanded length l_k+1 of each leg [m], from the lengths commanded before it.
  struct LengthWindows {
    LegVector vel_lo, vel_hi;  // the velocity limit and the stroke
    LegVector va_lo, va_hi;    // ... and the acceleration limit
    LegVector lo, hi;          // every limit the guard keeps (with `jerk`, the jerk limit too)
    LegVector zero_acceleration;  // 2 l_k - l_k-1: zero second difference
    LegVector zero_jerk;          // 3 (l_k - l_k-1) + l_k-2: zero third difference
    double dv = 0, da = 0, dj = 0;  // half-widths of the velocity, acceleration and jerk windows [m]
    bool jerk = false;              // the jerk window applies (a jerk limit, not a second-order step)
  };
  /// Excess of a next length over the windows, in units of each window's half-width.
  struct LengthExcess {
    double velocity = 0;  // over the velocity window and the stroke [m]
    double hard = 0;      // jerk window: velocity and acceleration excess
    double jerk = 0;      // jerk window: jerk excess
    double weighted = 0;  // what the least-excess search minimises (the hard part weighted first)
  };
  LengthWindows length_windows(const LegLimits& lim, bool jerk) const noexcept;
  /// Newton steps from s (c.next evaluated there) into w.lo..w.hi; true when found (c.next at s).
  bool newton_into_windows(const LengthWindows& w, double s_end, double& s, Cycle& c) noexcept;
  /// The excess at s = x (c.next evaluated there).
  LengthExcess length_excess(const LengthWindows& w, double x, Cycle& c) noexcept;
  /// Steps x (c.next evaluated there) to the middle of the linearised intersection [from, to] of the
  /// windows lo..hi; true when c.next is inside every window.
  bool step_into_windows(const LegVector& lo, const LegVector& hi, double s_end, double& x, double& from,
                         double& to, Cycle& c) noexcept;
  /// Marches from s_k towards s_end for where the path comes back into the windows lo..hi (it turns
  /// back along itself: the only next lengths near a state at rest whose leg accelerations are not zero
  /// can lie past such a turn), while it stays within kReturnReach velocity windows of l_k; true when
  /// found (x, c.next there). At most kReturnScan steps and kReturnRefine tries in all.
  bool return_into_windows(const LengthWindows& w, double s_end, double& x, Cycle& c) noexcept;
  /// Golden-section search of the least weighted excess over [from, to].
  double golden_least_excess(const LengthWindows& w, double from, double to, Cycle& c) noexcept;
  /// Halves the step from s_k until the velocity limit and the stroke hold (s_k as the last resort); e
  /// is the excess at best on entry and on return.
  double back_off_towards_rest(const LengthWindows& w, double best, LengthExcess& e, Cycle& c) noexcept;
  /// Where Newton failed with the jerk window: all three windows, else the least jerk excess that keeps
  /// velocity and acceleration, else the least acceleration excess that keeps the velocity; flags c.
  double least_jerk_excess(const LengthWindows& w, double s, double x_hi, double s_end, Cycle& c) noexcept;
  /// Where Newton failed without it: the least acceleration excess that keeps the velocity; flags c.
  double least_acceleration_excess(const LengthWindows& w, double x_hi, Cycle& c) noexcept;
  void write_row(PlannerOutput& out, const Cycle& c) noexcept;
  Status advance(const Cycle& c) noexcept;

  const Kinematics* kin_;
  const WorkspaceMap* map_;
  const VelocityRegulation* regulation_;
  PlannerConfig config_;
  ScalingFilter filter_;
  JerkFilter jerk_filter_;
  bool jerk_limited_ = false;  // finite jerk limit, enforced
  bool jerk_blends_ = false;   // and retargets / follow samples blend (PlannerConfig::jerk_blends)
  ForwardKinematics fk_;

  Mode mode_ = Mode::kUninitialised;
  LocalPath path_;
  LocalPath probe_;  // scratch for checking candidate paths (no stream data used)
  // Speed limit from which the end of path_ is reachable at rest (profiles_[active_profile_]; a blend
  // candidate's profile is built in the other one, which becomes the active one when it is adopted).
  std::array<BrakingProfile, 2> profiles_{};
  int active_profile_ = 0;
  FilterState state_;
  double sddot_ = 0;         // jerk limit: s'' at k (the third-order filter's state; 0 otherwise)
  Eval cur_;                 // evaluation at state_.s on path_
  double time_ = 0;          // planner time of the next row [s]
  double move_start_ = 0;    // planner time at which the current move's reference started [s]
  double law_shift_ = 0;     // retarget with a duration: the cosine law starts at this time [s]
  double law_duration_ = 0;  // duration of the cosine law played (the move's, plus law_shift_) [s]
  MoveRequest move_;         // current move
  PreparedMove pending_;     // handed over, not yet adopted
  PreparedMove adopting_;    // taken from pending_, its blend search under way (adopt_target)
  std::size_t search_next_ = 0;  // first blend candidate the search tries next cycle
  bool stop_requested_ = false;
  bool stream_end_requested_ = false;
  bool rejected_this_cycle_ = false;
  bool deferred_ = false;           // pending_ waits for the stop that its blend needed
  double angle_radius_ = 1;         // weight of angles against positions when sizing blend tangents [m/rad]
  double stream_clock_offset_ = 0;  // stream time = planner time + offset
  std::int64_t stream_cursor_ = 0;  // control point whose time interval holds the reference
  std::uint32_t path_id_ = 0;
  std::uint32_t end_braking_path_ = 0;      // jerk limit: the move's path whose end the filter brakes onto
  std::uint32_t stream_stop_path_ = 0;      // jerk limit: the path-mode stream's path whose filter stops onto
                                            // a target at or behind s (the last period)
  std::uint32_t relaxed_landing_path_ = 0;  // jerk limit: the path whose end is landed on second order
  double relaxed_landing_end_ = 0;          // and that end (a stream's known end moves on)
  std::uint32_t end_rest_bound_path_ = 0;   // jerk limit: the path and end end_rest_bound_ was taken at
  double end_rest_bound_end_ = -1;
  double end_rest_bound_ = 0;               // a- at rest at the end of the path [1/s^2] (end_rest_deceleration)
  LegVector l_prev_ = LegVector::Zero();  // commanded lengths of the previous row, l_k-1 [m]
  LegVector l_prev2_ = LegVector::Zero(); // l_k-2 [m]
  double s_prev_ = 0;                     // s_k-1 in the current path's parameter
  StreamMode stream_mode_ = StreamMode::kPath;
  FollowState follow_;
  std::array<RecentSample, kRecentSamples> recent_{};
  std::size_t recent_count_ = 0;
  Pose newest_pose_ = Pose::Zero();  // newest accepted stream sample
  double newest_time_ = 0;           // its sample time [s]
  double lag_time_ = 0, lag_distance_ = 0;
  double limit_scale_ = 1.0;  // MoveRequest::limit_scale of the current move
  PlannerCounters counters_;
  PlannerOutput last_good_;
};

}  // namespace stewart::planner
