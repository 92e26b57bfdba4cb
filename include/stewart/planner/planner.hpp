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
// One cycle (step):
//   1. adopt what was handed over: a stop request, a new move (a line from rest, or a Hermite blend
//      from the current pose and pose velocity when moving: pose and leg velocities stay continuous),
//      stream samples;
//   2. T, T', T'' at the current s (Kinematics::path_derivatives), bounds v+, va+, V+, a-, a+;
//   3. workspace level and kappa of the current pose -> lambda_v (paper mode) or 1;
//   4. reference o(t): cosine law of eq 67 stretched to the move's duration ("as fast as allowed" when
//      the duration is 0), or the stream's timestamps played back with a fixed delay;
//   5. the improved scaling filter (scaling_filter.hpp) under min(lambda_v V+, braking profile: the speed
//      from which the end of the known path is reachable at rest, braking_profile.hpp) and [a-, a+]
//      (least violation when a+ < a-);
//   6. integrate s; the next leg velocities T'(s_k+1) sdot_k+1 are checked against the leg velocity
//      limit and sdot_k+1 is lowered if needed (such cycles are counted as velocity-guarded).
// The output row k is consistent: pose P(s_k), lengths T(s_k), velocities T'(s_k) sdot_k, accelerations
// T'(s_k) sddot_k + T''(s_k) sdot_k^2 with the sddot_k chosen in this cycle. Send `lengths` to the drives.

#include <cstdint>
#include <string>

#include "stewart/kinematics/forward_kinematics.hpp"
#include "stewart/kinematics/kinematics.hpp"
#include "stewart/planner/bounds.hpp"
#include "stewart/planner/braking_profile.hpp"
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
  kIdle = 1,           ///< at rest, no target yet (after reset) or after a completed stop
  kMoving = 2,         ///< following a move
  kFinished = 3,       ///< at rest at the end of the last move, holding it
  kStreaming = 4,      ///< following a pose stream
  kStreamWaiting = 5,  ///< stream: at rest at the end of the known path, waiting for samples
  kStopping = 6,       ///< braking on the current path after request_stop()
  kNotReset = -1,      ///< step() before a successful reset(): nothing to command, output not valid
  kTargetRejected = -2,  ///< this cycle: a submitted move could not be followed from the current state
                         ///< (its path leaves the stroke); the planner stops on the current path instead
  kNumericalError = -3,  ///< a non-finite value appeared; the last good command is held (reset needed)
};
const char* to_string(Status status) noexcept;
inline bool is_error(Status status) noexcept { return static_cast<int>(status) < 0; }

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

/// A validated stream sample (made by Planner::validate_sample only).
class PreparedSample {
 public:
  PreparedSample() = default;
  bool valid() const noexcept { return valid_; }
  const StreamSample& sample() const noexcept { return sample_; }

 private:
  friend class Planner;
  StreamSample sample_;
  bool valid_ = false;
};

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
  /// a+ < a- (least-violation acceleration used), or the velocity guard needed an acceleration
  /// outside [a-, a+] to keep the next leg velocities within their limit
  std::uint64_t infeasible_cycles = 0;
  std::uint64_t converted_cycles = 0;    ///< same-signed bounds handled by the converter
  std::uint64_t velocity_guard_cycles = 0;  ///< sdot lowered so that the next leg velocities stay in limit
  std::uint64_t acceleration_violation_cycles = 0;  ///< some |lddot_i| above the limit (must all be infeasible ones)
  std::uint64_t velocity_violation_cycles = 0;      ///< some |ldot_i| above the limit (should stay 0)
  std::uint64_t end_clamp_cycles = 0;    ///< s would have passed the end of the known path and was clamped
  std::uint64_t moves = 0;               ///< moves adopted
  std::uint64_t retargets = 0;           ///< moves adopted while moving (blend paths)
  std::uint64_t rejected_moves = 0;      ///< submitted moves rejected at adoption
  std::uint64_t deferred_moves = 0;      ///< retargets that stopped first (no feasible blend), then moved
  std::uint64_t stream_samples = 0;      ///< samples appended to the stream path
  std::uint64_t rejected_samples = 0;    ///< samples refused (time not increasing, buffer full, path check)
  std::uint64_t stops = 0;               ///< request_stop() calls honoured
};

/// Everything about one cycle (also the telemetry snapshot). Units: s [-], sdot [1/s], sddot [1/s^2].
struct PlannerOutput {
  Status status = Status::kNotReset;
  double time = 0;          ///< planner time of this row [s] since reset
  double o = 0, odot = 0;   ///< reference (after the eq 31 saturation of odot)
  double s = 0, sdot = 0, sddot = 0;
  double s_end = 0;         ///< end of the known local path
  PathBounds bounds;        ///< v+, va+, V+, a-, a+ at (s, sdot)
  double v_scaled = 0;      ///< lambda_v V+ [1/s]
  double v_filter = 0;      ///< velocity bound given to the filter: min(v_scaled, stopping bound) [1/s]
  double lambda_v = 1;      ///< velocity scaling coefficient (eq 66)
  double kappa = 0;         ///< dimensionless condition number at the pose (eq 58)
  WorkspaceLevel level = WorkspaceLevel::kOutside;
  Pose pose = Pose::Zero();  ///< commanded pose P(s)
  LegVector lengths = LegVector::Zero();        ///< commanded leg lengths T(s) [m]
  LegVector velocities = LegVector::Zero();     ///< T'(s) sdot [m/s]
  LegVector accelerations = LegVector::Zero();  ///< T'(s) sddot + T''(s) sdot^2 [m/s^2]
  double velocity_ratio = 0;      ///< max_i |ldot_i| / limit
  double acceleration_ratio = 0;  ///< max_i |lddot_i| / limit
  bool infeasible = false;        ///< this cycle's acceleration could not satisfy every limit (see counters)
  bool converted = false;         ///< converter active this cycle
  bool velocity_guarded = false;  ///< sdot_k+1 lowered this cycle
  bool acceleration_violation = false;  ///< acceleration_ratio above 1 (+ tolerance) this cycle
  std::uint32_t path_id = 0;      ///< increments whenever a new local path is adopted
  std::uint64_t target_id = 0;    ///< MoveRequest::id of the current move (0 for streams / none)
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
  Checked<PreparedSample> validate_sample(const StreamSample& sample) const;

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
  bool push_sample(const PreparedSample& sample) noexcept;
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

 private:
  enum class Mode : std::uint8_t { kUninitialised, kIdle, kMove, kFinished, kStream, kStopping, kFault };

  struct Eval {  // the path and the legs at one s
    PathPoint p;
    LegVector T, dT, ddT;
  };
  void evaluate(double s, Eval& e) const noexcept;
  bool path_within_stroke(const LocalPath& path) const noexcept;
  void adopt_move(const PreparedMove& move) noexcept;
  void adopt_stream_start(const StreamSample& first) noexcept;
  Reference stream_reference() noexcept;
  Status fail_numerical(PlannerOutput& out) noexcept;

  const Kinematics* kin_;
  const WorkspaceMap* map_;
  const VelocityRegulation* regulation_;
  PlannerConfig config_;
  ScalingFilter filter_;
  ForwardKinematics fk_;

  Mode mode_ = Mode::kUninitialised;
  LocalPath path_;
  LocalPath probe_;          // scratch for checking candidate paths (no stream data used)
  BrakingProfile profile_;   // speed limit from which the end of path_ is reachable at rest
  FilterState state_;
  Eval cur_;                 // evaluation at state_.s on path_
  double time_ = 0;          // planner time of the next row [s]
  double move_start_ = 0;    // planner time at which the current move's reference started [s]
  double law_shift_ = 0;     // retarget with a duration: the cosine law starts at this time [s]
  double law_duration_ = 0;  // duration of the cosine law played (the move's, plus law_shift_) [s]
  MoveRequest move_;         // current move
  PreparedMove pending_;     // handed over, not yet adopted
  bool stop_requested_ = false;
  bool stream_end_requested_ = false;
  bool rejected_this_cycle_ = false;
  bool deferred_ = false;    // pending_ waits for the stop that its blend needed
  double angle_radius_ = 1;  // weight of angles against positions when sizing blend tangents [m/rad]
  double stream_clock_offset_ = 0;  // stream time = planner time + offset
  std::int64_t stream_cursor_ = 0;  // control point whose time interval holds the reference
  std::uint32_t path_id_ = 0;
  double limit_scale_ = 1.0;  // MoveRequest::limit_scale of the current move
  PlannerCounters counters_;
  PlannerOutput last_good_;
};

}  // namespace stewart::planner
