// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/planner/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "stewart/kinematics/condition_number.hpp"
#include "stewart/planner/jerk_braking.hpp"
#include "stewart/planner/time_law.hpp"

namespace stewart::planner {

const char* to_string(SampleResult result) noexcept {
  switch (result) {
    case SampleResult::kAccepted:
      return "accepted";
    case SampleResult::kInvalid:
      return "invalid";
    case SampleResult::kBusy:
      return "busy";
    case SampleResult::kTimeNotIncreasing:
      return "time_not_increasing";
    case SampleResult::kBufferFull:
      return "buffer_full";
    case SampleResult::kLeavesStroke:
      return "leaves_stroke";
    case SampleResult::kTooFarBehind:
      return "too_far_behind";
    case SampleResult::kModeMismatch:
      return "mode_mismatch";
    case SampleResult::kJerkLimitNoStreams:
      return "jerk_limit_no_streams";
  }
  return "?";
}

const char* to_string(Status status) noexcept {
  switch (status) {
    case Status::kIdle:
      return "idle";
    case Status::kMoving:
      return "moving";
    case Status::kFinished:
      return "finished";
    case Status::kStreaming:
      return "streaming";
    case Status::kStreamWaiting:
      return "stream_waiting";
    case Status::kStopping:
      return "stopping";
    case Status::kNotReset:
      return "not_reset";
    case Status::kTargetRejected:
      return "target_rejected";
    case Status::kNumericalError:
      return "numerical_error";
  }
  return "?";
}

namespace {

// Follow mode clips an outside sample by bisection on the segment from the neutral pose, to this
// fraction of the segment.
constexpr double kClipResolution = 1e-5;
// Converter offset as a fraction of (a+ - a-) (eq 25).
constexpr double kConverterEpsilon = 0.01;

bool finite(const Vec6& v) noexcept {
  return v.allFinite();
}

// Distance over which a pose-space tangent is compared with the chord: angles are weighted by the
// platform's joint radius, so that 1 rad counts like the arc its joints travel.
double weighted_norm(const Vec6& v, double radius) noexcept {
  return std::sqrt(v.head<3>().squaredNorm() + radius * radius * v.tail<3>().squaredNorm());
}

// The scalar product that weighted_norm belongs to.
double weighted_dot(const Vec6& a, const Vec6& b, double radius) noexcept {
  return a.head<3>().dot(b.head<3>()) + radius * radius * a.tail<3>().dot(b.tail<3>());
}

}  // namespace

Planner::Planner(const Kinematics& kinematics, const WorkspaceMap* map, const VelocityRegulation& regulation,
                 const PlannerConfig& config)
    : kin_(&kinematics),
      map_(map),
      regulation_(&regulation),
      config_(config),
      filter_(config.ts, FilterOptions{.braking_margin = config.braking_margin,
                                       .epsilon = kConverterEpsilon,
                                       .convert = true,
                                       .velocity_guard = true}),
      jerk_filter_(config.ts, JerkFilterOptions{.braking_margin = config.braking_margin}),
      fk_(kinematics) {
  if (!(config.ts > 0) || !(config.braking_margin > 0 && config.braking_margin <= 1) ||
      !(config.stream_delay >= 0) || config.path_check_samples < 2 || !(config.stroke_margin >= 0)) {
    throw std::invalid_argument("PlannerConfig out of range (see load_planner_config for the valid ranges)");
  }
  const LegLimits& lim = kinematics.limits();
  if (std::isfinite(lim.jerk) && !config.jerk_limited_moves) {
    throw std::invalid_argument(
        "a finite leg jerk limit needs PlannerConfig::jerk_limited_moves (docs/jerk.md; load_planner_config "
        "sets it for a finite limits.jerk), or leave LegLimits::jerk infinite");
  }
  if (!(lim.jerk > 0)) throw std::invalid_argument("the leg jerk limit must be > 0 (infinite: none)");
  jerk_limited_ = std::isfinite(lim.jerk);
  jerk_blends_ = jerk_limited_ && config.jerk_blends;
  if (!(lim.velocity > 0 && lim.acceleration > 0 && lim.stroke_min < lim.stroke_max)) {
    throw std::invalid_argument(
        "leg limits must have velocity > 0, acceleration > 0, stroke_min < stroke_max");
  }
  double r = 0;
  for (const Vec3& b : kinematics.geometry().platform_joints) r += b.norm() / 6.0;
  angle_radius_ = std::max(r, 1e-3);
}

// ---------------------------------------------------------------------------------------------------
// Validation (not RT)

std::string Planner::check_pose(const Pose& pose) const {
  if (!finite(pose)) return "pose has a non-finite coordinate";
  const LegLimits& lim = kin_->limits();
  LegVector l;
  kin_->inverse(pose, l);
  const double lo = lim.stroke_min + config_.stroke_margin, hi = lim.stroke_max - config_.stroke_margin;
  for (int i = 0; i < 6; ++i) {
    if (!(l[i] >= lo && l[i] <= hi)) {
      return fmt::format(
          "leg {} would be {:.4f} m, outside the stroke [{:.4f}, {:.4f}] m (limits {} .. {} m "
          "with a {} m margin)",
          i + 1, l[i], lo, hi, lim.stroke_min, lim.stroke_max, config_.stroke_margin);
    }
  }
  if (!kin_->within_joint_limits(pose)) {
    return fmt::format("a joint would deflect {:.2f} deg, above the limit of {:.2f} deg",
                       kin_->max_joint_angle(pose) * 180 / std::numbers::pi,
                       lim.joint_angle_max * 180 / std::numbers::pi);
  }
  if (map_ != nullptr && map_->classify(pose.head<3>()) == WorkspaceLevel::kOutside) {
    return fmt::format("position ({:.4f}, {:.4f}, {:.4f}) m is outside the reachable workspace", pose[0],
                       pose[1], pose[2]);
  }
  return {};
}

Checked<PreparedMove> Planner::validate_move(const MoveRequest& request, const Pose& from) const {
  Checked<PreparedMove> r;
  if (!std::isfinite(request.duration) || request.duration < 0 || request.duration > 3600) {
    r.reason = fmt::format("duration {} s is not in [0, 3600] s (0 = as fast as allowed)", request.duration);
    return r;
  }
  if (!(request.limit_scale > 0 && request.limit_scale <= 1)) {
    r.reason = fmt::format("limit scale {} is not in (0, 1]", request.limit_scale);
    return r;
  }
  if (std::string why = check_pose(request.pose); !why.empty()) {
    r.reason = "target rejected: " + why;
    return r;
  }
  if (!finite(from)) {
    r.reason = "current pose is not finite";
    return r;
  }
  LocalPath line;
  line.set_line(from, request.pose);
  const int n = config_.path_check_samples;
  LegVector l;
  if (const int i = first_outside_stroke(line, 0.0, 1.0, n, l); i >= 0) {
    r.reason = fmt::format(
        "target rejected: the straight path from the current pose leaves the stroke or "
        "joint limits at {:.0f} % of the way (legs {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} m)",
        100.0 * i / n, l[0], l[1], l[2], l[3], l[4], l[5]);
    return r;
  }
  r.value.request_ = request;
  r.value.valid_ = true;
  return r;
}

Checked<PreparedSample> Planner::validate_sample(const StreamSample& sample, StreamMode mode) const {
  Checked<PreparedSample> r;
  if (!std::isfinite(sample.time)) {
    r.reason = "stream sample time is not finite";
    return r;
  }
  r.value.sample_ = sample;
  r.value.mode_ = mode;
  if (std::string why = check_pose(sample.pose); !why.empty()) {
    const Pose home = kin_->geometry().neutral_pose;
    if (mode == StreamMode::kPath || !sample.pose.allFinite() || !check_pose(home).empty()) {
      r.reason = fmt::format("stream sample at t = {} s rejected: {}", sample.time, why);
      return r;
    }
    // Follow mode: the feasible pose nearest to the sample on the segment from the neutral pose.
    double lo = 0, hi = 1;
    while (hi - lo > kClipResolution) {
      const double mid = 0.5 * (lo + hi);
      (check_pose(home + mid * (sample.pose - home)).empty() ? lo : hi) = mid;
    }
    r.value.sample_.pose = home + lo * (sample.pose - home);
    r.value.clipped_ = true;
  }
  r.value.valid_ = true;
  return r;
}

// ---------------------------------------------------------------------------------------------------
// RT side

void Planner::evaluate(double s, Eval& e) const noexcept {
  path_.eval(s, e.p);
  kin_->path_derivatives(e.p.pose, e.p.d1, e.p.d2, e.T, e.dT, e.ddT);
}

PathBounds Planner::bounds_at(double s, double sdot) const noexcept {
  Eval e;
  evaluate(s, e);
  const LegLimits lim = planning_limits();
  return compute_bounds(e.dT, e.ddT, sdot, lim.velocity, lim.acceleration);
}

namespace {

// Smallest and largest value on [0, 1] of the cubic Hermite interpolant with values y0, y1 and
// derivatives m0, m1 (per unit of u) at the ends.
void hermite_range(double y0, double m0, double y1, double m1, double& lo, double& hi) noexcept {
  lo = std::min(y0, y1);
  hi = std::max(y0, y1);
  // p'(u) = a u^2 + b u + c
  const double a = 6 * y0 + 3 * m0 - 6 * y1 + 3 * m1, b = -6 * y0 - 4 * m0 + 6 * y1 - 2 * m1, c = m0;
  auto consider = [&](double u) {
    if (!(u > 0 && u < 1)) return;
    const double u2 = u * u, u3 = u2 * u;
    const double p = (2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * m1;
    lo = std::min(lo, p);
    hi = std::max(hi, p);
  };
  if (std::abs(a) < 1e-15) {
    if (std::abs(b) > 1e-15) consider(-c / b);
    return;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return;
  const double r = std::sqrt(disc);
  consider((-b + r) / (2 * a));
  consider((-b - r) / (2 * a));
}

}  // namespace

bool Planner::blend_within(const Pose& x0, const Vec6& m0, const Pose& target, const Vec6& m1, const Pose& lo,
                           const Pose& hi) const noexcept {
  for (int k = 0; k < 6; ++k) {
    const double slack = k < 3 ? kDetourBoxSlack : kDetourBoxSlack / angle_radius_;
    double low = 0, high = 0;
    hermite_range(x0[k], m0[k], target[k], m1[k], low, high);
    if (low < lo[k] - slack || high > hi[k] + slack) return false;
  }
  return true;
}

int Planner::first_outside_stroke(const LocalPath& path, double a, double b, int n, LegVector& l,
                                  double margin) const noexcept {
  const LegLimits& lim = kin_->limits();
  const double h = (b - a) / n;  // spacing of the checked points in s
  PathPoint p;
  LegVector dT, ddT, l_before, dT_before;
  bool tangent_before = false;  // dT_before holds T' at the point before
  // T' at the point of parameter s into `out` (the costly part, only for intervals near a stroke end).
  auto tangent_at = [&](double s, LegVector& out) {
    PathPoint q;
    LegVector T;
    path.eval(s, q);
    kin_->path_derivatives(q.pose, q.d1, q.d2, T, out, ddT);
  };
  for (int i = 0; i <= n; ++i) {
    const double s = a + (b - a) * i / n;
    path.eval(s, p);
    kin_->inverse(p.pose, l);
    if (!finite(l) || !kin_->within_stroke(l) || !kin_->within_joint_limits(p.pose)) return i;
    bool tangent = false;
    if (i > 0) {
      // A curved path can take a leg past a stroke end between two checked points. On intervals that
      // come within kSagBand of an end, each leg's length between the points is taken as the cubic
      // through their lengths and T' = dl/ds (exact to h^4 / 384 times the largest fourth derivative),
      // and its extremes must keep the margin too.
      const double low = l.cwiseMin(l_before).minCoeff(), high = l.cwiseMax(l_before).maxCoeff();
      if (low < lim.stroke_min + margin + kSagBand || high > lim.stroke_max - margin - kSagBand) {
        if (!tangent_before) tangent_at(a + (b - a) * (i - 1) / n, dT_before);
        tangent_at(s, dT);
        tangent = true;
        for (int j = 0; j < 6; ++j) {
          double lo = 0, hi = 0;
          hermite_range(l_before[j], dT_before[j] * h, l[j], dT[j] * h, lo, hi);
          if (lo < lim.stroke_min + margin || hi > lim.stroke_max - margin) return i;
        }
      }
    }
    l_before = l;
    dT_before = dT;
    tangent_before = tangent;
  }
  return -1;
}

bool Planner::reset(const Pose& pose) noexcept {
  if (!finite(pose)) return false;
  LegVector l;
  kin_->inverse(pose, l);
  if (!finite(l) || !kin_->within_stroke(l)) return false;
  path_.set_hold(pose);
  state_ = {};
  sddot_ = 0;
  s_prev_ = 0;
  mode_ = Mode::kIdle;
  time_ = 0;
  move_start_ = 0;
  law_shift_ = 0;
  law_duration_ = 0;
  move_ = {};
  pending_ = {};
  adopting_ = {};
  search_next_ = 0;
  follow_ = {};
  recent_count_ = 0;
  newest_pose_ = pose;
  newest_time_ = 0;
  stream_mode_ = config_.stream_mode;
  stop_requested_ = stream_end_requested_ = rejected_this_cycle_ = deferred_ = false;
  counters_ = {};
  limit_scale_ = 1.0;
  ++path_id_;
  evaluate(0.0, cur_);
  l_prev_ = cur_.T;
  l_prev2_ = cur_.T;
  lag_time_ = 0;
  profile().clear();
  last_good_ = {};
  return true;
}

bool Planner::reset_from_lengths(const LegVector& lengths, const Pose& seed) noexcept {
  Pose pose;
  if (fk_.solve(lengths, seed, pose) != FkStatus::kConverged) return false;
  return reset(pose);
}

void Planner::submit(const PreparedMove& move) noexcept {
  if (move.valid()) pending_ = move;
}

void Planner::end_stream() noexcept {
  stream_end_requested_ = true;
}

void Planner::request_stop() noexcept {
  stop_requested_ = true;
}

void Planner::remember_sample(const Pose& pose, double time) noexcept {
  newest_pose_ = pose;
  newest_time_ = time;
  recent_[recent_count_ % kRecentSamples] = {pose, time_};
  ++recent_count_;
}

SampleResult Planner::refuse(SampleResult why) noexcept {
  ++counters_.rejected_samples;
  if (why == SampleResult::kTooFarBehind) ++counters_.refused_lag;
  if (why == SampleResult::kBufferFull) ++counters_.refused_buffer_full;
  return why;
}

SampleResult Planner::push_sample(const PreparedSample& prepared) noexcept {
  if (!prepared.valid() || mode_ == Mode::kUninitialised || mode_ == Mode::kFault) {
    return refuse(SampleResult::kInvalid);
  }
  // (a jerk-limited follow stream blends into every sample, which needs the jerk blends; a path-mode
  // stream starts from rest on its own C2 spline and does not, but is taken only when asked for)
  if (jerk_limited_ && (prepared.mode() == StreamMode::kFollow ? !jerk_blends_ : !config_.jerk_path_streams))
    return refuse(SampleResult::kJerkLimitNoStreams);
  const bool path_streaming = mode_ == Mode::kStream && !path_.stream_closed();
  if (prepared.mode() == StreamMode::kFollow) {
    if (path_streaming) return refuse(SampleResult::kModeMismatch);
    // Only the newest sample is kept: one that was handed over and not yet adopted is dropped.
    if (follow_.pending.valid()) ++counters_.dropped_samples;
    follow_.pending = prepared;
    if (!follow_.active) {
      follow_.active = true;
      follow_.ending = false;
      search_next_ = 0;
      stream_end_requested_ = false;
      stream_mode_ = StreamMode::kFollow;
    }
    follow_.last_arrival = time_;
    if (prepared.clipped()) ++counters_.clipped_samples;
    ++counters_.stream_samples;
    remember_sample(prepared.sample().pose, prepared.sample().time);
    return SampleResult::kAccepted;
  }
  if (follow_.active) return refuse(SampleResult::kModeMismatch);
  const StreamSample& sample = prepared.sample();
  if (!path_streaming) {
    // A new path-mode stream starts at rest at the current pose.
    if (state_.sdot != 0.0 || mode_ == Mode::kMove || mode_ == Mode::kStopping || pending_.valid() ||
        adopting_.valid()) {
      return refuse(SampleResult::kBusy);
    }
    // The path from the start to the first sample (the segment close_stream adds when the stream ends
    // there) must stay inside the stroke; checked on the scratch path first, so that a refused first
    // sample starts no stream (the stream ring cannot drop its first sample).
    const Pose start = cur_.p.pose;
    probe_.set_stream(start, sample.pose, sample.time);
    probe_.append(sample.pose, sample.time);
    probe_.close_stream();
    LegVector l_first;
    if (first_outside_stroke(probe_, probe_.s_begin(), probe_.s_end(), kSegmentStrokeChecks, l_first) >= 0) {
      return refuse(SampleResult::kLeavesStroke);
    }
    // Control point c sits near s = c - 1: the start pose (point 1) at s = 0 is given the time
    // first sample - delay, the first sample (point 2, s = 1) keeps its own time.
    const double t0 = sample.time - config_.stream_delay;
    path_.set_stream(start, sample.pose, t0);
    stream_clock_offset_ = t0 - time_;  // the reference at the next row is at stream time t0
    stream_cursor_ = 1;
    state_ = {};
    sddot_ = 0;
    s_prev_ = 0;
    mode_ = Mode::kStream;
    stream_mode_ = StreamMode::kPath;
    limit_scale_ = 1.0;
    stream_end_requested_ = false;
    move_ = {};
    lag_time_ = 0;
    ++path_id_;
    evaluate(0.0, cur_);
    profile().clear();
  } else if (lag_time_ > config_.stream_max_lag && state_.s < path_.s_end()) {
    // (at rest at the end of the known path playback cannot catch up without the sample: accept it)
    return refuse(SampleResult::kTooFarBehind);
  }
  if (!(sample.time > path_.point_time(path_.end_point() - 1)))
    return refuse(SampleResult::kTimeNotIncreasing);
  const double old_end = path_.s_end();
  if (!path_.append(sample.pose, sample.time)) return refuse(SampleResult::kBufferFull);
  // Check the segment this sample completed (the spline lies near, not on, the samples).
  const double new_end = path_.s_end();
  LegVector l;
  if (new_end > old_end && first_outside_stroke(path_, old_end, new_end, kSegmentStrokeChecks, l) >= 0) {
    path_.drop_last();
    return refuse(SampleResult::kLeavesStroke);
  }
  // The stream may end at this sample (closed or cut off): the segment that closing it here adds
  // (close_stream: the final approach onto the sample) must stay inside the stroke too, or a closed
  // stream could not end on its last accepted sample (the length guard would hold it short for ever).
  path_.close_stream();
  const bool closing_leaves =
      path_.s_end() > new_end && first_outside_stroke(path_, new_end, path_.s_end(), kSegmentStrokeChecks, l) >= 0;
  path_.reopen_stream();
  if (closing_leaves) {
    path_.drop_last();
    return refuse(SampleResult::kLeavesStroke);
  }
  ++counters_.stream_samples;
  remember_sample(sample.pose, sample.time);
  return SampleResult::kAccepted;
}

LegLimits Planner::scaled_limits(double scale) const noexcept {
  LegLimits lim = kin_->limits();
  lim.velocity *= scale;
  lim.acceleration *= scale;
  lim.jerk *= scale;
  return lim;
}

Planner::Adoption Planner::adopt_target(const Pose& target, double duration, std::uint64_t id,
                                        double limit_scale, int stroke_checks, int profile_nodes) noexcept {
  const Pose x0 = cur_.p.pose;
  const Vec6 xd0 = cur_.p.d1 * state_.sdot;  // current pose velocity
  const double speed = weighted_norm(xd0, angle_radius_);
  const LegLimits lim = scaled_limits(limit_scale);  // the blend starts regular within the new move's limits
  // Candidates are checked on probe_ (a member: LocalPath holds the stream ring, too big to copy).
  double u0dot = 0;
  Vec6 m0 = Vec6::Zero();
  const Vec6 chord = target - x0;
  const bool moving = state_.sdot > 0 && speed > kMovingSpeed;
  // Jerk limit: a line from rest needs the state at rest with zero acceleration (anything else would
  // jump the leg accelerations); such a target waits for a stop.
  if (jerk_limited_ && !moving && (state_.sdot > 0 || sddot_ != 0.0)) {
    search_next_ = 0;
    return Adoption::kNone;
  }
  double u0ddot = 0;        // jerk limit: the blend's s'' at its start [1/s^2]
  Vec6 c0 = Vec6::Zero();   // jerk limit: the blend's P''(0)
  bool found = false;
  bool budget_spent = false;  // one candidate had its full check this call and failed it
  LegVector l;
  if (!moving) {
    probe_.set_line(x0, target);
    found = first_outside_stroke(probe_, 0.0, 1.0, stroke_checks, l) < 0;
    if (found)
      spare_profile()->build(probe_, *kin_, 0.0, 1.0, config_.braking_margin, profile_nodes, limit_scale);
  } else {
    // Blend: cubic Hermite from the current pose along the current pose velocity, ending on the target
    // along the chord; sdot is chosen so that P'(0) sdot is the current pose velocity (pose and leg
    // velocities continuous). The start tangent is lengthened from the candidates below (which lowers
    // sdot and the curvature term T'' sdot^2) until the bounds at the start are regular (sdot <=
    // planned_speed_bound, a- <= 0 <= a+), so the filter starts from a state it can handle. The cheap bounds
    // test comes first, the stroke check only for a regular candidate. If no candidate is regular and inside
    // the stroke, the target waits for a stop.
    const LegVector ldot = cur_.dT * state_.sdot;
    const double leg_stop = ldot.cwiseAbs2().maxCoeff() / (2.0 * lim.acceleration);
    // A start tangent of the chord's length makes the blend the straight line to the target when the
    // platform moves along the chord (either way: a reversal turns on the line). Off the chord line the
    // blend bulges sideways along the current velocity by about 0.15 of its start tangent, so shorter
    // ones are tried first there for a follow target, down to twice the legs' stopping distance: the
    // shortest regular one strays least from the chord. (A move keeps the longer tangents: its lower
    // sdot lets a retarget with a duration continue the cosine law at the current speed.)
    const double chord_length = std::max(weighted_norm(chord, angle_radius_), kMinBlendTangent);
    const double base = std::max({chord_length, 2.0 * leg_stop});
    const bool along_chord = std::abs(xd0.head<3>().dot(chord.head<3>()) +
                                      angle_radius_ * angle_radius_ * xd0.tail<3>().dot(chord.tail<3>())) >=
                             kAlongChord * speed * weighted_norm(chord, angle_radius_);
    // Start tangent lengths: fractions of the chord (the shorter ones off the chord line only), then
    // multiples of the base.
    // The candidates differ only in the start tangent m0 = xd0 / u. At s = 0 a Hermite blend has P = x0,
    // P' = m0 and P'' = 6 (p1 - p0) - 4 m0 - 2 m1 = 4 (chord - m0) (m1 = chord); T' is linear in P', and
    // T'' is a quadratic form Q in P' plus the Jacobian J applied to P''. So with J xd0, Q(xd0) and
    // J chord from two evaluations here, a candidate's start bounds need no kinematics:
    // T'(0) = J xd0 / u, T''(0) = Q(xd0) / u^2 + 4 J chord - 4 J xd0 / u.
    LegVector T, j_xd0, q_xd0, j_chord, unused;
    kin_->path_derivatives(x0, xd0, Vec6::Zero(), T, j_xd0, q_xd0);
    kin_->path_derivatives(x0, Vec6::Zero(), chord, T, unused, j_chord);
    // Jerk limit: the blend is a quintic Hermite that also matches the current pose acceleration
    // xdd0 = P'' sdot^2 + P' sddot, so that the leg accelerations are continuous too. Of xdd0, the
    // part along xd0 becomes the new path's acceleration u'' = along_rate u, the part across it the
    // curvature P''(0) = across / u^2 (the smallest P''(0) that matches; pose acceleration and leg
    // accelerations are the same as on the current path, so the start is as regular as the current
    // state). Then T'(0) = J xd0 / u, T''(0) = (Q(xd0) + J across) / u^2. The end is at rest on the
    // target along the chord with P''(1) = 0.
    double along_rate = 0;  // [1/s]
    Vec6 across = Vec6::Zero();
    LegVector j_across = LegVector::Zero();
    if (jerk_limited_) {
      const Vec6 xdd0 = cur_.p.d2 * (state_.sdot * state_.sdot) + cur_.p.d1 * sddot_;
      along_rate = weighted_dot(xdd0, xd0, angle_radius_) / (speed * speed);
      across = xdd0 - along_rate * xd0;
      kin_->path_derivatives(x0, Vec6::Zero(), across, T, unused, j_across);
    }
    // On a detour through the neutral pose the platform heads for the neutral pose because the line to
    // the sample left the stroke; a blend to the sample from there must not carry it past the neutral
    // pose (a long start tangent points at it): it stays within the box of start, neutral pose and sample.
    const bool on_detour = follow_.active && follow_.via_neutral;
    const Pose& neutral = kin_->geometry().neutral_pose;
    const Pose box_lo = x0.cwiseMin(neutral).cwiseMin(target), box_hi = x0.cwiseMax(neutral).cwiseMax(target);
    constexpr std::array<double, 4> kOfChord{0.125, 0.25, 0.5, 1.0};
    constexpr std::array<double, 7> kOfBase{1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 9.0};
    // The search resumes where the last cycle's budget ran out (the cheap bounds test runs for every
    // candidate tried, the full check for one per cycle).
    for (std::size_t i = search_next_; i < kOfChord.size() + kOfBase.size(); ++i) {
      if (budget_spent) {
        search_next_ = i;
        return Adoption::kWaiting;
      }
      const bool of_chord = i < kOfChord.size();
      const double length = of_chord ? kOfChord[i] * chord_length : kOfBase[i - kOfChord.size()] * base;
      if (of_chord && kOfChord[i] < 1.0 && (!follow_.active || along_chord || length < 2.0 * leg_stop))
        continue;
      const double u = speed / length;
      const LegVector dT = j_xd0 / u;
      const double u_acc = along_rate * u;
      const LegVector ddT = jerk_limited_ ? LegVector((q_xd0 + j_across) / (u * u))
                                          : LegVector(q_xd0 / (u * u) + 4.0 * j_chord - 4.0 * dT);
      const PathBounds b = compute_bounds(dT, ddT, u, lim.velocity, lim.acceleration);
      BlendStart start;
      if (jerk_limited_) {
        // (the start state is the current one in the new parameter: the filter returns a state a
        // little outside its bounds into them at the jerk bound, as on the current path; the detour
        // box of the cubic blends is not checked for the quintic)
        if (!(b.feasible() && u <= planned_speed_bound(b) * (1 + kJerkStartSlack))) continue;
        probe_.set_quintic(x0, xd0 / u, across / (u * u), target, chord, Vec6::Zero());
        // (the start's checks need no braking profile: cheap, so before the costly ones)
        start = jerk_blend_start(dT, ddT, b, u, u_acc, lim.jerk);
        if (!start.regular) continue;
      } else {
        if (!(b.a_minus <= 0 && b.a_plus >= 0 && u <= planned_speed_bound(b) * (1 + kRegularStartSlack)))
          continue;
        if (on_detour && !blend_within(x0, xd0 / u, target, chord, box_lo, box_hi)) continue;
        probe_.set_hermite(x0, xd0 / u, target, chord);
      }
      // (kept half the target's stroke margin inside the stroke: a blend bulges between its check points)
      budget_spent = true;
      if (first_outside_stroke(probe_, 0.0, 1.0, stroke_checks, l,
                               kBlendStrokeMargin * config_.stroke_margin) >= 0)
        continue;
      // The target must be reachable at rest from this speed (a longer start tangent gives more room).
      spare_profile()->build(probe_, *kin_, 0.0, 1.0, config_.braking_margin, profile_nodes, limit_scale);
      if (u > spare_profile()->limit(0.0)) continue;
      if (jerk_limited_) {
        spare_profile()->apply_jerk_caps(probe_, *kin_, lim.jerk, lim.acceleration, kJerkCapShare);
        if (!jerk_blend_stops(start, u, u_acc, lim.jerk)) continue;
      }
      u0dot = u;
      m0 = xd0 / u;
      u0ddot = jerk_limited_ ? u_acc : 0.0;
      c0 = across / (u * u);
      found = true;
      break;
    }
  }
  search_next_ = 0;
  if (!found) return Adoption::kNone;
  if (moving && jerk_limited_) {
    path_.set_quintic(x0, m0, c0, target, chord, Vec6::Zero());
  } else if (moving) {
    path_.set_hermite(x0, m0, target, chord);
  } else {
    path_.set_line(x0, target);
  }
  state_ = {0.0, u0dot};
  sddot_ = u0ddot;
  // the last step, in the new path's parameter
  s_prev_ = -u0dot * config_.ts + 0.5 * u0ddot * config_.ts * config_.ts;
  mode_ = Mode::kMove;
  move_ = {target, duration, id, limit_scale};
  limit_scale_ = limit_scale;
  move_start_ = time_;
  law_shift_ = 0;
  law_duration_ = duration;
  if (moving && duration > 0) {
    // A retarget with a duration: play the cosine law of eq 67 from the point t0 where its velocity,
    // renormalised to what remains (o = (law(t0 + t) - law(t0)) / (1 - law(t0))), equals the current
    // sdot, over a law of duration D + t0 so that the move still ends D after the retarget. Without
    // this the reference would restart from rest and the filter would first brake to it.
    const double d = duration;
    auto rate = [&](double t0) {
      const Reference r = cosine_law(t0, d + t0, 1.0);
      return r.odot / std::max(1e-12, 1.0 - r.o);
    };
    double lo = 0, hi = d;  // rate grows with t0 (to infinity as t0 -> the law's end)
    if (rate(hi) <= u0dot) {
      lo = hi;
    } else {
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (rate(mid) < u0dot ? lo : hi) = mid;
      }
    }
    law_shift_ = lo;
    law_duration_ = d + lo;
  }
  ++path_id_;
  ++counters_.moves;
  if (moving) ++counters_.retargets;
  evaluate(0.0, cur_);
  active_profile_ ^= 1;  // the spare one, built for this path above
  return Adoption::kAdopted;
}

Planner::BlendStart Planner::jerk_blend_start(const LegVector& dT, const LegVector& ddT, const PathBounds& b,
                                             double u, double u_acc, double j_limit) const noexcept {
  BlendStart start;
  // A quintic bent by a large start curvature can nearly stop in s on the way (|P'| -> 0): T' -> 0
  // there, the bounds in s grow without limit and T(s) is far from linear over one step, which the
  // commanded-length guard's steps assume. Such a candidate is not taken (a longer tangent is tried).
  {
    PathPoint q;
    probe_.eval(0.0, q);
    const double begin = weighted_norm(q.d1, angle_radius_);
    probe_.eval(1.0, q);
    const double least = kJerkBlendTangentShare * std::min(begin, weighted_norm(q.d1, angle_radius_));
    for (int k = 1; k < kJerkBlendTangentChecks; ++k) {
      probe_.eval(static_cast<double>(k) / kJerkBlendTangentChecks, q);
      if (weighted_norm(q.d1, angle_radius_) < least) return start;
    }
  }
  // The jerk bounds at the start (at the current s'' and at zero, between which a stop begins), from
  // T''' of the candidate.
  const double jl = kJerkPlanningShare * j_limit;
  start.dddT = path_third_derivative(probe_, *kin_, 0.0);
  JerkBounds jb = compute_jerk_bounds(dT, ddT, start.dddT, u, u_acc, jl);
  const JerkBounds at_zero = compute_jerk_bounds(dT, ddT, start.dddT, u, 0.0, jl);
  jb.j_minus = std::max(jb.j_minus, at_zero.j_minus);
  jb.j_plus = std::min(jb.j_plus, at_zero.j_plus);
  if (!(jb.j_minus < 0 && jb.j_plus > 0 && b.a_minus < 0)) return start;
  const double m = config_.braking_margin;
  start.rates = {-m * jb.j_minus, m * jb.j_plus, -m * b.a_minus};
  const Stop stop = stop_profile(u, u_acc, start.rates);
  start.reach = stop.distance;
  // (a state braking so hard that its speed would reach zero before its acceleration is no start: the
  // current path's stop was planned with its own bounds, which the blend's do not keep)
  start.regular = stop.reaches_rest && start.reach <= kJerkBlendStopShare * probe_.s_end();
  return start;
}

bool Planner::jerk_blend_stops(const BlendStart& start, double u, double u_acc, double j_limit) noexcept {
  // The speed is within the jerk caps over the stop's distance: a stop cannot begin at once.
  if (!(u <= spare_profile()->min_cap(0.0, start.reach) * (1 + kJerkStartSlack))) return false;
  // Over the first part of the blend (where a stop from the start would end) the jerk bounds must keep
  // room both ways at the states the motion passes (the speed a ramp-down of s'' reaches, s'' from the
  // current one to 0): a blend whose curvature changes fast there would leave the leg jerk no room to
  // bring s'' down (the bounds turn same-signed, then empty, and the guard flags the cycle).
  const double jl = kJerkPlanningShare * j_limit;
  const double u_top = speed_after_ramp_down(u, u_acc, start.rates.jerk_down);
  for (const double at : {0.0, 0.5 * start.reach, start.reach}) {
    Eval e;
    probe_.eval(at, e.p);
    kin_->path_derivatives(e.p.pose, e.p.d1, e.p.d2, e.T, e.dT, e.ddT);
    const LegVector d3 = at == 0.0 ? start.dddT : path_third_derivative(probe_, *kin_, at);
    const double room = kJerkBlendRoom * jl / std::max(e.dT.cwiseAbs().maxCoeff(), kZeroTangent);
    for (const double v : {u, u_top}) {
      for (const double a : {u_acc, 0.0}) {
        const JerkBounds here = compute_jerk_bounds(e.dT, e.ddT, d3, v, a, jl);
        if (!(here.j_minus <= -room && here.j_plus >= room)) return false;
      }
    }
  }
  return true;
}

void Planner::adopt_move() noexcept {
  const PreparedMove move = adopting_;
  const MoveRequest& req = move.request();
  const bool moving = state_.sdot > 0 || (jerk_limited_ && sddot_ != 0.0);
  if (jerk_limited_ && !jerk_blends_ && moving) {
    // Without jerk blends: stop on the current path within the jerk limit, then move from rest.
    adopting_ = {};
    ++counters_.deferred_moves;
    pending_ = move;
    deferred_ = true;
    mode_ = Mode::kStopping;
    return;
  }
  const Adoption result = adopt_target(req.pose, req.duration, req.id, req.limit_scale,
                                       config_.path_check_samples, kMoveProfileNodes);
  if (result == Adoption::kWaiting) {
    ++counters_.adoption_waits;
    return;
  }
  adopting_ = {};
  if (result == Adoption::kAdopted) return;
  if (moving) {
    // No blend is both inside the stroke and regular: stop on the current path, then go from rest.
    ++counters_.deferred_moves;
    pending_ = move;
    deferred_ = true;
    mode_ = Mode::kStopping;
  } else {
    ++counters_.rejected_moves;
    rejected_this_cycle_ = true;
  }
}

bool Planner::heads_away_from_target() const noexcept {
  const Vec6 to_target = move_.pose - cur_.p.pose;
  const Vec6& d = cur_.p.d1;
  const double w2 = angle_radius_ * angle_radius_;
  return d.head<3>().dot(to_target.head<3>()) + w2 * d.tail<3>().dot(to_target.tail<3>()) < 0.0;
}

bool Planner::must_brake_for_target() const noexcept {
  const double sdot = state_.sdot;
  if (!(sdot > 0)) return false;
  const Vec6 v = cur_.p.d1 * sdot;  // pose velocity
  const Vec6 to_target = move_.pose - cur_.p.pose;
  const double w2 = angle_radius_ * angle_radius_;
  const double speed2 = v.head<3>().squaredNorm() + w2 * v.tail<3>().squaredNorm();
  // |v| times the distance to the target along v (below zero: moving away from it)
  const double along = v.head<3>().dot(to_target.head<3>()) + w2 * v.tail<3>().dot(to_target.tail<3>());
  if (along < 0) return true;
  // Braking on a line, the legs slow at most at their acceleration limit: the stop takes
  // max |ldot| / a_max and travels half of that at |v|; one more period for the cycle it starts in.
  const LegLimits lim = planning_limits();
  double t_stop = (cur_.dT * sdot).cwiseAbs().maxCoeff() / lim.acceleration;
  if (jerk_limited_) {
    // With a jerk limit the leg accelerations ramp to -a_max and back (a_max / j more, as a symmetric
    // double-S stop takes), after the current ones have been brought down (counted twice: the speed
    // still grows meanwhile).
    const double a_now = leg_accelerations(cur_.dT, cur_.ddT, sdot, sddot_).cwiseAbs().maxCoeff();
    t_stop += (lim.acceleration + 2.0 * a_now) / lim.jerk;
  }
  return speed2 * (0.5 * t_stop + config_.ts) >= along;
}

void Planner::adopt_follow_target() noexcept {
  const Pose target = follow_.pending.sample().pose;
  const bool moving = state_.sdot > 0 || (jerk_limited_ && sddot_ != 0.0);
  // A newer sample arriving while the search waits replaces the target; the search goes on from its
  // candidate index (it only grows, so that an adoption ends within a bounded number of cycles even at
  // a new sample every cycle).
  const Adoption result = adopt_target(target, 0.0, 0, 1.0, kFollowStrokeChecks, kFollowProfileNodes);
  if (result == Adoption::kWaiting) {
    ++counters_.adoption_waits;
    return;
  }
  if (result == Adoption::kAdopted) {
    follow_.pending = {};
    follow_.via_neutral = false;
    return;
  }
  if (moving) {
    // No blend. On the way to the neutral pose (below) keep going and try again next cycle; otherwise
    // stop on the current path and adopt the sample from rest.
    if (!follow_.via_neutral) mode_ = Mode::kStopping;
    return;
  }
  // At rest, the straight line to the sample leaves the stroke. Two feasible poses can have such a line
  // between them (a leg's length is convex along a translation, so it can dip below stroke_min on the
  // way): go through the neutral pose, mid-stroke, and head for the sample from there (or on the way).
  if (!follow_.via_neutral) {
    const Pose home = kin_->geometry().neutral_pose;
    if (adopt_target(home, 0.0, 0, 1.0, kFollowStrokeChecks, kFollowProfileNodes) == Adoption::kAdopted) {
      follow_.via_neutral = true;  // the sample stays pending
      ++counters_.neutral_detours;
      return;
    }
  }
  follow_.via_neutral = false;
  follow_.pending = {};  // not reachable from here, nor through the neutral pose
  ++counters_.dropped_samples;
}

Reference Planner::stream_reference() noexcept {
  const double tau = time_ + stream_clock_offset_;
  const std::int64_t end = path_.end_point();
  stream_cursor_ = std::max(stream_cursor_, path_.first_point());
  while (stream_cursor_ + 1 < end && path_.point_time(stream_cursor_ + 1) <= tau) ++stream_cursor_;
  Reference r;
  // Control point c sits near s = c - 1 (B-spline point (C_{c-1} + 4 C_c + C_{c+1}) / 6).
  r.o = static_cast<double>(stream_cursor_ - 1);
  if (stream_cursor_ + 1 < end) {
    const double t0 = path_.point_time(stream_cursor_), t1 = path_.point_time(stream_cursor_ + 1);
    if (t1 > t0 && tau >= t0) {
      r.o += (tau - t0) / (t1 - t0);
      r.odot = 1.0 / (t1 - t0);
    }
  }
  const double s_end = path_.s_end();
  if (r.o >= s_end) r = {s_end, 0.0};
  r.o = std::max(r.o, 0.0);
  return r;
}

double Planner::stream_rate_ahead() const noexcept {
  const std::int64_t c = std::max(stream_cursor_, path_.first_point());
  const std::int64_t last = std::min(path_.end_point() - 1, c + kStreamRatePoints);
  if (last <= c) return 0.0;
  const double dt = path_.point_time(last) - path_.point_time(c);
  return dt > 0 ? static_cast<double>(last - c) / dt : 0.0;
}

double Planner::stream_time_at(double s) const noexcept {
  // Control point c sits near s = c - 1: interpolate the sample times of the points around s + 1.
  const auto j = static_cast<std::int64_t>(std::floor(s)) + 1;
  const std::int64_t last = path_.end_point() - 1;
  if (j >= last) return path_.point_time(last);
  const double f = s - std::floor(s);
  const std::int64_t g = std::max(j, path_.first_point());
  return path_.point_time(g) + f * (path_.point_time(g + 1) - path_.point_time(g));
}

void Planner::update_lag(const Pose& pose) noexcept {
  lag_distance_ = 0;
  lag_time_ = 0;
  if (mode_ == Mode::kStream && stream_mode_ == StreamMode::kPath) {
    lag_time_ = std::max(0.0, newest_time_ - stream_time_at(state_.s));
    lag_distance_ = weighted_norm(newest_pose_ - pose, angle_radius_);
  } else if (follow_.active) {
    // Age of the recent sample nearest to the commanded pose, relative to the newest one (squared
    // weighted distances: the comparison needs no square root).
    lag_distance_ = weighted_norm(newest_pose_ - pose, angle_radius_);
    const std::size_t n = std::min<std::size_t>(recent_count_, kRecentSamples);
    // (runs every cycle over up to 256 samples: written out in scalars, without vector temporaries)
    const double w2 = angle_radius_ * angle_radius_;
    const double q0 = pose[0], q1 = pose[1], q2 = pose[2], q3 = pose[3], q4 = pose[4], q5 = pose[5];
    const double newest_arrival = recent_[(recent_count_ - 1) % kRecentSamples].arrival;
    double best = lag_distance_ * lag_distance_, arrival = newest_arrival;
    for (std::size_t k = 1; k < n; ++k) {
      const RecentSample& r = recent_[(recent_count_ - 1 - k) % kRecentSamples];
      const double* x = r.pose.data();
      const double d0 = x[0] - q0, d1 = x[1] - q1, d2 = x[2] - q2;
      const double d3 = x[3] - q3, d4 = x[4] - q4, d5 = x[5] - q5;
      const double d = (d0 * d0 + d1 * d1 + d2 * d2) + w2 * (d3 * d3 + d4 * d4 + d5 * d5);
      if (d < best) best = d, arrival = r.arrival;
    }
    lag_time_ = newest_arrival - arrival;
  }
}

Status Planner::fail_numerical(PlannerOutput& out) noexcept {
  mode_ = Mode::kFault;
  out = last_good_;
  out.status = Status::kNumericalError;
  return out.status;
}

// ---------------------------------------------------------------------------------------------------
// One cycle, phase by phase (the list in planner.hpp)

void Planner::adopt_handed_over() noexcept {
  if (stop_requested_) {
    stop_requested_ = false;
    pending_ = {};
    adopting_ = {};
    search_next_ = 0;
    follow_ = {};
    deferred_ = false;
    ++counters_.stops;
    if (mode_ == Mode::kMove || mode_ == Mode::kStream || mode_ == Mode::kStopping) {
      mode_ = state_.sdot > 0 ? Mode::kStopping : Mode::kIdle;
    }
  }
  if (pending_.valid() && mode_ != Mode::kStopping) {
    adopting_ = pending_;  // a newer move replaces one whose search is under way
    pending_ = {};
    search_next_ = 0;
    deferred_ = false;
    follow_ = {};  // a move ends a follow stream
  }
  if (adopting_.valid() && mode_ != Mode::kStopping) adopt_move();
  if (follow_.active && !follow_.pending.valid() && mode_ == Mode::kMove && state_.sdot == 0.0 &&
      state_.s < path_.s_end() && heads_away_from_target()) {
    // Braked to rest on the way out of a blend (heading away from the target, see path_acceleration):
    // head for the target again, on a line from here.
    follow_.pending.sample_.pose = move_.pose;
    follow_.pending.valid_ = true;
  }
  if (follow_.active && follow_.pending.valid() && mode_ != Mode::kStopping) adopt_follow_target();
  if (follow_.active && !follow_.ending && time_ - follow_.last_arrival > config_.follow_end_after) {
    stream_end_requested_ = true;  // silence: the follow stream ends at its last target
  }
  if (stream_end_requested_) {
    stream_end_requested_ = false;
    if (mode_ == Mode::kStream) path_.close_stream();
    if (follow_.active) follow_.ending = true;
  }
}

double Planner::velocity_scaling(double& kappa, WorkspaceLevel& level) const noexcept {
  const Vec3 position = cur_.p.pose.head<3>();
  level = map_ != nullptr ? map_->classify(position) : WorkspaceLevel::kRated;
  Mat6 J;
  kin_->twist_jacobian(cur_.p.pose, J);
  kappa = condition_number(J);
  return config_.velocity_scaling == VelocityScaling::kNone ? 1.0 : regulation_->lambda_v(level, kappa);
}

Reference Planner::reference() noexcept {
  if (mode_ == Mode::kMove) {
    if (law_shift_ > 0) {
      const Reference base = cosine_law(law_shift_, law_duration_, 1.0);
      const Reference r = cosine_law(time_ - move_start_ + law_shift_, law_duration_, 1.0);
      const double scale = path_.s_end() / (1.0 - base.o);
      return r.o >= 1.0 ? Reference{path_.s_end(), 0.0} : Reference{(r.o - base.o) * scale, r.odot * scale};
    }
    return cosine_law(time_ - move_start_, law_duration_, path_.s_end());
  }
  if (mode_ == Mode::kStream) return stream_reference();
  return {state_.s, 0.0};
}

double Planner::filter_speed_bound(double v_scaled, ProfileReading reading) const noexcept {
  const double ts = config_.ts;
  const double sdot = state_.sdot;
  // The profile is a continuous-time braking curve; braking in whole periods travels up to half a
  // period further at speed v, so the bound for sdot_k+1 is read that much beyond s_k+1 = s_k +
  // (sdot_k + sdot_k+1) Ts / 2, which depends on the bound itself: fixed-point iterations from the
  // guess sdot_k+1 = sdot_k.
  // Near the end of the profile the extra look-ahead is at most half the distance left, so that the
  // bound stays positive until the two-period landing takes over.
  // kSmallestOverWindow: the smallest limit from s_k+1 to there. Where the caps dip and rise again (a
  // valley of V+) the far end can lie past the valley while s_k+1 lies in it: a 966 Hz stream moving s
  // by 1.6 per period read 882 1/s at 0.88 past s_k+1, where the profile allowed 544 and V+ was 568,
  // and arrived there at 882 with empty bounds (|a| 1.52 times the limit).
  const BrakingProfile& profile = profiles_[static_cast<std::size_t>(active_profile_)];
  auto profile_bound = [&](double v_next) {
    const double s_next = state_.s + 0.5 * (sdot + v_next) * ts;
    const double s_read = s_next + std::min(0.5 * v_next * ts, 0.5 * std::max(0.0, profile.s_b() - s_next));
    return reading == ProfileReading::kSmallestOverWindow ? profile.min_limit(s_next, s_read)
                                                          : profile.limit(s_read);
  };
  double v_filter = std::min(v_scaled, profile_bound(sdot));
  v_filter = std::min(v_scaled, profile_bound(std::max(v_filter, 0.0)));
  v_filter = std::min(v_filter, profile_bound(std::max(v_filter, 0.0)));
  return v_filter;
}

void Planner::extend_stream_profile() noexcept {
  // A stream's spline only grows at its end (and is discarded behind s), so its profile is extended,
  // not rebuilt. With a jerk limit the new nodes get the jerk caps (apply_jerk_caps), which the
  // third-order filter's cap look-ahead (min_cap) sees.
  const double s_end = path_.s_end();
  if (s_end == profile().s_b() && path_.s_begin() <= profile().s_a()) return;
  const double from = std::max(path_.s_begin(), state_.s);
  JerkCaps caps;
  double max_step = BrakingProfile::kMaxAdaptiveStep;
  if (jerk_limited_) {
    const LegLimits lim = planning_limits();
    caps = {lim.jerk, lim.acceleration, kJerkStreamCapShare};
    max_step = kJerkStreamProfileStep;
  }
  profile().extend_adaptive(path_, *kin_, from, s_end, config_.braking_margin, kStreamProfileLegStep, caps,
                            max_step);
}

JerkBounds Planner::planning_jerk_bounds(const PathBounds& b, double v_high, const LegVector& dddT,
                                         double j_limit) const noexcept {
  // The leg jerk offsets 3 T'' s' s'' + T''' s'^3 are linear in s'' and monotonic in s' term by term:
  // the bounds at the corners (s' in {sdot, v_high}, s'' in {sddot, 0, a-, a+}; a stop's own s'' range
  // below) hold, near enough, over the states the motion passes through next. The filter plans its
  // speed-up and its stops with them, so that a stop planned at one state still has its rates at the
  // states it passes later (the bounds at the current state alone shrink as the speed grows, and the
  // speed then overshoots).
  const double sdot = state_.sdot;
  JerkBounds jb = compute_jerk_bounds(cur_.dT, cur_.ddT, dddT, sdot, sddot_, j_limit);
  if (!jb.feasible()) return jb;
  // The speed a ramp-down of the current s'' reaches depends on the fall rate the stop plans with (the
  // braking margin of the bounds over the range), and the range on that speed: a few fixed-point
  // steps, each raising the top speed (a lower rate, a higher speed), from the current bounds' rate.
  const double margin = config_.braking_margin;
  // A motion that brakes towards a known lower speed keeps its s'' between that braking's peak
  // deceleration and max(s'', 0): a stop towards rest (requested, the follow braking, or the filter's
  // stop onto the end of a move's path or of a closed path-mode stream once begun), a path-mode stream
  // above the filter's cap of the last period towards that cap.
  // (The a- corner narrowed j+ of a move's stop onto its end to a fiftieth of the rate at s'': the stop
  // fell deeper than it planned, rode the full rise curve and ran into the end, seed 7 chain case 7,
  // |j| 89 times the limit. The stop onto the end stays a stop until the path changes: taken cycle by
  // cycle, the wider bounds of the stop put the state below its braking curve, the next cycle sped up
  // with the narrower ones, and the two alternated up to the end. The demo's heave and roll stream at
  // 5 m/s^3 planned its stop onto the last sample with the bounds at its current s'' and speed, and
  // where the samples converge onto the last one (T' going to 0) those swung from one cycle to the
  // next (j+ 9.6e5, 3.8e5, -1.9e5 1/s^3 within 4 ms at s' 88): the speed reached zero 0.009 control
  // points short of the end with s'' at -2700, |j| 1.31 times the limit on a flagged row. Seed
  // 20261213 case 8755 planned a slow-down from s' 92 to a cap of 12 with the a- corner at -4.6e4
  // against its s'' of -6000, its j+ fell to a tenth, and the speed reached zero with s'' at -3500.)
  // (A path-mode stream whose filter stops onto a target at or behind s, ahead of its reference, is a
  // stop towards rest too: seed 20261223 case 68638 slowed from s' 82 with s'' -1460 onto a target
  // behind it; once the speed fell below the last cap, the a- corner narrowed j+ from 2.1e4 to 6.9e3
  // 1/s^3 within a period, and the speed reached zero with s'' at -361.)
  const bool end_braking = end_braking_path_ == path_id_ && ((mode_ == Mode::kMove && !follow_.active) ||
                                                             (mode_ == Mode::kStream && path_.stream_closed()));
  // (a stop with no distance to keep, whose target is where it is or behind, rises at once and keeps no
  // reserve but its rates: JerkFilter's stop below its margin's rise curve)
  const bool stop_in_place = mode_ == Mode::kStopping || (follow_.active && must_brake_for_target()) ||
                             (mode_ == Mode::kStream && stream_stop_path_ == path_id_);
  const bool stopping = stop_in_place || end_braking;
  const double v_cap = last_good_.v_filter;
  const double v_lower = stopping ? 0.0 : v_cap;
  const bool brakes_to_lower_speed =
      jerk_blends_ && (stopping || (mode_ == Mode::kStream && v_cap > 0 && sdot > v_cap));
  // (a stop in place passes every speed down to zero, where the offsets that widened the bounds at
  // speed are gone, whatever s'': seed 20261224 follow stream case 4819 planned its rise with j+ 657
  // 1/s^3 at s' 1.43 against 525 at rest, the bounds narrowed to 488 on the way, and the speed reached
  // zero with s'' at -2.3. Not a stop onto the end, which keeps its margin's rise as the reserve:
  // planned with the rates at rest too, a move's stop onto a blend's end rode the full rise curve and
  // reached zero speed 1e-5 short of the end, JerkPlanner.RetargetBlendsFromTheCurrentAcceleration)
  JerkBounds base = jb;
  if (stop_in_place && sdot > 0) {
    const JerkBounds at_rest = compute_jerk_bounds(cur_.dT, cur_.ddT, dddT, 0.0, 0.0, j_limit);
    base.j_minus = std::max(base.j_minus, at_rest.j_minus);
    base.j_plus = std::min(base.j_plus, at_rest.j_plus);
  }
  JerkBounds result = jb;
  double fall_rate = -jb.j_minus;
  for (int pass = 0; pass < kJerkRangePasses; ++pass) {
    const double v_top = std::min(v_high, speed_after_ramp_down(sdot, sddot_, std::max(fall_rate, 1e-9)));
    JerkBounds over = base;
    // (a stop falls no lower than its peak deceleration, planned with the last range's rates as the
    // filter brakes: the full fall rate and deceleration, the rise at the margin; a stop already rising
    // stays between s'' and 0. The a- corner took the rates at a deceleration the stop never reaches,
    // far narrower at speed on a curved path: seed 20261223 follow stream case 3595 rose at j+ 32
    // instead of 834 1/s^3 and reached zero speed at s'' = -20; case 76106 fell from s'' > 0 at
    // 0.034 instead of 0.35 1/s^3 and ran on out of the envelope of its samples)
    const BrakingRates stop_rates{std::max(-result.j_minus, 1e-9), std::max(margin * result.j_plus, 1e-9),
                                  std::max(-b.a_minus, 1e-9)};
    const double a_low = brakes_to_lower_speed
                             ? std::min(sddot_, -stop_profile(sdot - v_lower, sddot_, stop_rates).peak)
                             : b.a_minus;
    // (jerk blends: the forward law raises s'' no higher than the fall onto the speed bound allows,
    // sqrt(2 |j-| (v_high - s')), which near the bound is far below a+; the a+ corner at speed on a
    // curved path would leave a stop almost no fall rate)
    // (braking towards a lower speed never rises: its s'' stays at or below max(s'', 0))
    const double a_top = !jerk_blends_ ? b.a_plus
                         : brakes_to_lower_speed
                             ? std::max(sddot_, 0.0)
                             : std::clamp(std::sqrt(2.0 * fall_rate * std::max(v_high - sdot, 0.0)),
                                          std::max(sddot_, 0.0), std::max(b.a_plus, 0.0));
    for (const double v : {sdot, std::max(sdot, v_top)}) {
      for (const double a : {sddot_, 0.0, a_low, a_top}) {
        const JerkBounds at = compute_jerk_bounds(cur_.dT, cur_.ddT, dddT, v, a, j_limit);
        over.j_minus = std::max(over.j_minus, at.j_minus);
        over.j_plus = std::min(over.j_plus, at.j_plus);
      }
    }
    // (empty over the whole range, e.g. where a- and a+ are wide apart at speed: the last usable one)
    if (!(over.j_minus < 0.0 && over.j_plus > 0.0)) break;
    result = over;
    fall_rate = -margin * over.j_minus;
  }
  return result;
}

namespace {

/// Jerk limit: intervals of the lower speed over which slow_down_reach bounds the travel.
constexpr int kSlowDownSteps = 8;

// The longest distance [-] a time-optimal jerk-limited slow-down from (v, a), a >= 0, to a lower speed w
// in [0, v] (ending with zero acceleration) travels: w T(v - w) plus the stop of the difference. It is
// longest for a w in between, a little longer than the stop to rest (1.09 times it with no hold), and
// half the duration of that stop at v: over each of kSlowDownSteps intervals of w the travel is at
// most the interval's top speed times the duration, plus the stop, of the largest difference in it.
// RT-safe.
double slow_down_reach(double v, double a, const BrakingRates& rates) noexcept {
  double reach = 0;
  for (int k = 0; k < kSlowDownSteps; ++k) {
    const double w_hi = v * (kSlowDownSteps - k) / kSlowDownSteps;
    const double w_lo = v * (kSlowDownSteps - k - 1) / kSlowDownSteps;
    const Stop slow = stop_profile(v - w_lo, a, rates);
    reach = std::max(reach, w_hi * slow.duration + slow.distance);
  }
  return reach;
}

}  // namespace

double Planner::end_rest_deceleration() noexcept {
  const double s_end = path_.s_end();
  if (end_rest_bound_path_ != path_id_ || end_rest_bound_end_ != s_end) {
    end_rest_bound_ = bounds_at(s_end, 0.0).a_minus;
    end_rest_bound_path_ = path_id_;
    end_rest_bound_end_ = s_end;
  }
  return end_rest_bound_;
}

void Planner::path_jerk(const PathBounds& b, const Reference& ref, double v_scaled, Cycle& c) noexcept {
  const JerkFilterState x{state_.s, state_.sdot, sddot_};
  // A path-mode stream: the profile follows the known end; the filter heads for the reference, the
  // sample time law, and never passes the end, which it treats as an end at rest until it moves on.
  // The end is where the profile ends, if that is before the end of the known path (out of nodes):
  // the caps beyond it have not been looked at.
  // (a stop on a stream's path, request_stop, keeps the stream's profile, so that its caps and braking
  // curve see a wall of V+ ahead as the stream's do; the deceleration look-ahead below stays the
  // stream's own: with it a stop at seed 20261213 case 222 ran into a wall at 1.01 times the limit)
  const bool on_stream =
      path_.kind() == LocalPath::Kind::kStream && (mode_ == Mode::kStream || mode_ == Mode::kStopping);
  if (on_stream) extend_stream_profile();
  const double s_end = on_stream ? std::min(path_.s_end(), profile().s_b()) : path_.s_end();
  if (mode_ != Mode::kMove && mode_ != Mode::kStopping && mode_ != Mode::kStream) {  // at rest, holding
    c.v_filter = 0;
    c.jerk_next = {x.s, 0.0, 0.0};
    return;
  }
  const JerkBounds jb = c.jerk_bounds;
  const double ts = config_.ts;
  // Empty acceleration bounds: the least violation is the only acceleration allowed.
  const double lv = b.feasible() ? 0.0 : least_violation_acceleration(cur_.dT, cur_.ddT, x.sdot);
  double a_minus = kJerkModeShare * (b.feasible() ? b.a_minus : lv);
  double a_plus = kJerkModeShare * (b.feasible() ? b.a_plus : lv);
  if (jerk_blends_ && x.sdot > 0) {
    // The leg jerk offset 3 T'' s' s'' grows with the acceleration as well as the speed: a speed-up
    // at a+ on a curved blend left the jerk bounds same-signed (s'' could no longer come down) before
    // the speed cap was reached. Speeding up is held to a share of the jerk limit in that term, with
    // the largest curvature over the way a slow-down from the top speed takes (where the path curves
    // more ahead, an s'' taken up at the curvature here left the bounds same-signed further on: seed
    // 20261223 chain case 80066, |a| 166.7 times the limit where the speed ran past V+).
    const BrakingRates here{std::max(-jb.j_minus * config_.braking_margin, 1e-9),
                            std::max(jb.j_plus * config_.braking_margin, 1e-9),
                            std::max(-a_minus * config_.braking_margin, 1e-9)};
    const double way = slow_down_reach(std::max(x.sdot, v_scaled), std::max(x.sddot, 0.0), here);
    const double curvature = std::max(cur_.ddT.cwiseAbs().maxCoeff(), profile().max_curvature(x.s, x.s + way));
    if (curvature > 0) {
      const double a_jerk = kJerkAccelerationShare * planning_limits().jerk / (3.0 * curvature * x.sdot);
      a_plus = std::max(std::min(a_plus, a_jerk), std::min(a_minus, 0.0));
    }
  }
  if (jerk_blends_ && b.feasible() && x.sddot > 0) {
    // The bounds move with s' (T'' s'^2, large on a curved blend): a jerk-limited s'' cannot follow a+
    // down at once, so while speeding up the filter plans with the bounds at the speed a ramp-down of
    // s'' reaches too (where they are not empty).
    const double v_top = speed_after_ramp_down(x.sdot, x.sddot, std::max(-config_.braking_margin * jb.j_minus, 1e-9));
    const LegLimits lim = planning_limits();
    const PathBounds top = compute_bounds(cur_.dT, cur_.ddT, v_top, lim.velocity, lim.acceleration);
    if (top.feasible() && top.a_plus > 0) {
      a_plus = std::min(a_plus, kJerkModeShare * top.a_plus);
      a_minus = std::max(a_minus, kJerkModeShare * top.a_minus);
      a_minus = std::min(a_minus, a_plus);
    }
  }
  // A jerk-limited speed cannot follow a falling cap at once: the speed given to the filter is below
  // the cap all the way over the longest distance a jerk-limited slow-down from here (with the braking
  // margin) to any lower speed travels, plus a period (slow_down_reach). (The
  // braking part of the profile is second order, v^2 = 2 D d, which a jerk-limited speed cannot follow
  // into the end; the filter's own third-order stop, planned with the braking margin and made firmer
  // up to the full bounds when they tighten, lands on the end.)
  constexpr double kTiny = 1e-9;
  const double margin = config_.braking_margin;
  // (the deceleration bound over the way of a stop from here; on a move's or blend's path at least the
  // one at rest at its end, so that the landing's look-out below is not begun too late where the bound
  // narrows towards the end by more than its share: seed 20261223 chain case 17683 had |a| 6.4 times
  // the limit. A path-mode stream's end moves on; its stop looks ahead along the profile below.)
  double decel_ahead = mode_ == Mode::kStream ? b.a_minus : std::max(b.a_minus, end_rest_deceleration());
  if (mode_ == Mode::kStream && x.sdot > 0 && a_minus < 0) {
    // A path-mode stream: the stop plans with the smallest deceleration bound over the way it would
    // take (the profile's nodes from here to the end of the stop from this state, plus a period), so
    // that it does not fall behind where the bounds narrow towards the end of the known path. At
    // least a quarter of the bound here is kept (a node whose speed already forbids braking would
    // forbid the stop itself).
    const BrakingRates here{std::max(-jb.j_minus * margin, kTiny), std::max(jb.j_plus * margin, kTiny),
                            -a_minus * margin};
    const double way = stopping_distance(x.sdot, std::max(x.sddot, 0.0), here) + x.sdot * ts;
    const double ahead = profile().min_deceleration(x.s, x.s + way, x.sdot, planning_limits().acceleration,
                                                   kStreamStopCapShare * x.sdot);
    a_minus = std::min(std::max(a_minus, -kJerkModeShare * ahead), kStreamDecelerationFloor * a_minus);
    decel_ahead = std::max(decel_ahead, -ahead);
  }
  const BrakingRates rates{std::max(-jb.j_minus * margin, kTiny), std::max(jb.j_plus * margin, kTiny),
                           std::max(-a_minus * margin, kTiny)};
  // (from the highest state the speed-up can reach, so that the window does not grow under a speed-up
  // and drop the cap below the speed)
  const double v_high = std::max(x.sdot, v_scaled), a_high = std::max(x.sddot, 0.0);
  // (a path-mode stream: with the rates floored by a share of the rates at rest here; seed 20261213
  // case 3989: j- -564 against -7.2e4 at rest, a reach of 106 control points, and the cap 5.7 found
  // there brought the speed of 31.8 down by a second-order step at the full deceleration, |j| 31.6
  // times the limit, ending at rest with the leg accelerations at the limit)
  BrakingRates reach_rates = rates;
  if (on_stream) {
    const JerkBounds at_rest =
        compute_jerk_bounds(cur_.dT, cur_.ddT, c.dddT, 0.0, 0.0, kJerkPlanningShare * planning_limits().jerk);
    const double floor = kStreamReachRateFloor * margin * std::min(-at_rest.j_minus, at_rest.j_plus);
    if (floor > 0) {
      reach_rates.jerk_down = std::max(reach_rates.jerk_down, floor);
      reach_rates.jerk_up = std::max(reach_rates.jerk_up, floor);
    }
  }
  const double reach = slow_down_reach(v_high, a_high, reach_rates) +
                       speed_after_ramp_down(v_high, a_high, reach_rates.jerk_down) * ts;
  double v_filter = kJerkModeShare * std::min(v_scaled, c.lambda * profile().min_cap(x.s, x.s + reach));
  // (a path-mode stream: and below the second-order braking curve onto the end, v^2 = 2 margin D d with
  // D along the path, so that the second-order landing always has room)
  if (on_stream) v_filter = std::min(v_filter, profile().limit(x.s + x.sdot * ts));
  c.v_filter = v_filter;
  // A stop (request_stop, or before a retarget) is the fastest jerk-limited stop on the path; so is the
  // follow-mode braking for a target the platform would otherwise run past (see path_acceleration).
  const bool brake = mode_ == Mode::kStopping || (follow_.active && must_brake_for_target());
  double target = brake ? x.s : ref.o;
  if (mode_ == Mode::kStream && ref.odot > 0) {
    // A path-mode stream's reference moves on: heading for it as for a point at rest would trail it by
    // a stopping distance. The target leads it by the stop from the reference's speed (the smaller of
    // its speed now and its mean speed ahead: sample times jitter; at the margin rates, from zero
    // acceleration), so that riding the braking curve at that speed keeps s on the reference; it never
    // passes the known end.
    const double u = std::min({ref.odot, stream_rate_ahead(), v_filter});
    target = std::min(ref.o + stopping_distance(u, 0.0, rates), s_end);
  }
  const double lvj = jb.feasible() ? 0.0 : least_violation_jerk(cur_.dT, cur_.ddT, c.dddT, x.sdot, x.sddot);
  auto filter_with = [&](const JerkBounds& bounds) {
    return jerk_filter_.step(x, {.o = target,
                                 .s_end = s_end,
                                 .v_max = v_filter,
                                 .a_minus = a_minus,
                                 .a_plus = a_plus,
                                 .j_minus = bounds.j_minus,
                                 .j_plus = bounds.j_plus,
                                 .infeasible_jerk = lvj});
  };
  const JerkFilterOutput f = filter_with(jb);
  c.jerk_next = f.next;
  // (a path-mode stream that stops onto a target at or behind s: planning_jerk_bounds takes it as a stop
  // towards rest next period)
  stream_stop_path_ = mode_ == Mode::kStream && f.braking && target <= x.s ? path_id_ : 0;
  if (f.braking && target >= s_end) end_braking_path_ = path_id_;
  // The second-order guarantee: the velocity and acceleration limits hold along a stop on the end of
  // the path at a constant deceleration within the bounds, and below V+. When the jerk-limited motion
  // is about to lose either (a stop that fell behind because the jerk bounds narrowed under it, a cap
  // that fell faster than a jerk-limited speed can follow), the period is the second-order step: the
  // velocity and acceleration limits hold, only the jerk limit is given up (and the row is flagged).
  const double rest = s_end - x.s;
  if (!b.feasible() || !(x.sdot > 0) || !(rest > 0)) return;
  const double v_plus = planned_speed_bound(b);
  const double a_land = -x.sdot * x.sdot / (2.0 * rest);
  // (the deceleration bound changes along the way left, narrowest towards the end of a move, where T'
  // is all that is left, or in between on a curved path: the smallest of the bounds here and at a
  // quarter, half, three quarters and the end of the way, at the speeds of the constant deceleration
  // there; looked at once that deceleration passes half the bound here)
  double decel = b.a_minus;
  // (a landing is on this path's end as it was: a stream's known end that moved on releases it)
  const bool landing_on = relaxed_landing_path_ == path_id_ && relaxed_landing_end_ == s_end;
  // (a path-mode stream: the constant deceleration onto the end is the second-order guarantee only where
  // it fits the bounds on its way; a wall of V+ before the end, where the bounds are narrow or empty at
  // the landing's speed, or that speed is above V+, leaves the profile's braking curve as the guarantee,
  // which brakes onto the wall: seed 20261213 case 3530 began a landing at -413 1/s^2 through a wall
  // whose bound was -87 and reached the wall with |a| 1.003 times the limit)
  bool land_fits = true;
  if (a_land < kRelaxedLookOutShare * decel_ahead || landing_on) {
    for (int k = 1; k <= kRelaxedLandingPoints; ++k) {
      const double u = static_cast<double>(k) / kRelaxedLandingPoints;
      const double v_land = x.sdot * std::sqrt(1.0 - u);
      const PathBounds bk = bounds_at(x.s + u * rest, v_land);
      if (bk.feasible()) decel = std::max(decel, bk.a_minus);
      if (!bk.feasible() || v_land > planned_speed_bound(bk)) land_fits = false;
    }
    // (and below the profile's caps on every node interval of the way: seed 20261223 case 28100 began a
    // landing at 432 Hz from s' 268 through a wall of V+ 7 narrower than a quarter of its way, between
    // two look-out points, and met it with |a| 2.14 times the limit)
    land_fits = land_fits && a_land >= decel && profile().constant_stop_below_caps(x.s, x.sdot, s_end);
  }
  land_fits = land_fits || !on_stream || landing_on;
  // (judged at the filter's next state, one period ahead: a landing can go wrong within one period)
  const double rest_next = s_end - f.next.s;
  // (an arrival within round-off, which commit_next lands exactly, is at rest: seed 20261213 follow
  // stream case 1604 reached the end with s' 1.3e-10 from a speed of 9.5e-26 short of it, and the
  // landing begun there, at -s'^2 / (2 (s_end - s)) = -2.9e-44 1/s^2, never arrived)
  const bool arrives = rest_next <= kArrivalTolerance && f.next.sdot <= kArrivalTolerance;
  const bool next_at_rest = rest_next >= 0 && (f.next.sdot <= 0 || arrives);
  // (a next state past the end, or on it still moving, is `late` below)
  const double a_land_next = !next_at_rest && rest_next > 0 ? -f.next.sdot * f.next.sdot / (2.0 * rest_next) : 0.0;
  // (once begun, the second-order landing goes on to the end: the jerk-limited stop cannot take over
  // from its acceleration)
  const bool late = !next_at_rest && rest_next <= 0;
  // (or, earlier, when the jerk-limited stop with the full bounds no longer fits before the end while
  // the constant deceleration still has room)
  const BrakingRates full{std::max(-jb.j_minus, kTiny), std::max(jb.j_plus, kTiny), std::max(-decel, kTiny)};
  const bool behind = a_land < kRelaxedBehindShare * decel && stopping_distance(x.sdot, x.sddot, full) > rest;
  const bool landing =
      landing_on || late ||
      (land_fits && (behind || std::min(a_land, a_land_next) < kRelaxedLandingShare * decel));
  if (landing) {
    relaxed_landing_path_ = path_id_;
    relaxed_landing_end_ = s_end;
  }
  // (V+ ahead: a speed above the caps over its jerk-limited slow-down's reach, c.v_filter, may not come
  // down at the jerk limit before V+ falls below it; the second-order guarantee then is the profile's
  // braking curve, v^2 = 2 margin |a-| d onto the caps ahead, which the second-order step follows once
  // the speed is above it now and next (the margin leaves room: one period above it is not taken over).
  // The curve brakes onto the end of the path too: it is the criterion only while the stop onto the end
  // is not looked at, a_land above half the deceleration bound, where the end's part of the curve is
  // above the speed)
  bool over_curve = (a_land >= kRelaxedLookOutShare * decel_ahead || !land_fits) &&
                    f.next.sdot * kJerkModeShare > v_filter && f.next.sdot > profile().limit(f.next.s);
  if (over_curve && !(x.sdot > profile().limit(x.s))) {
    // (the margin's room above the curve, about (1 / sqrt(margin) - 1) v, is smaller than the curve
    // falls in a period, margin |a-| Ts, at speeds below about 10 |a-| Ts (margin 0.85): there a next
    // state above the curve is taken over now unless one second-order period from it, at the
    // deceleration bound there, is back under the curve. Seed 20261223 case 93287: a stream's end moved
    // on past a wall of V+ just behind the old end, the filter's slow-down to the wall's cap, at -1.6e4
    // 1/s^2 against a curve falling at -5.8e4, crossed the curve from 4.4 below it to 91 above, and the
    // full deceleration that followed met the wall at s' 159 against a V+ of 30: |a| 1.01 times the
    // limit on a flagged row)
    const PathBounds at_next = bounds_at(f.next.s, f.next.sdot);
    over_curve = !at_next.feasible() ||
                 f.next.sdot + at_next.a_minus * ts > profile().limit(f.next.s + f.next.sdot * ts);
  }
  // (a path-mode stream: also when the jerk bounds force the speed up, j- > 0, while it is above the
  // filter's cap: near a reversal of the stream's path, where T''' s'^3 outgrows the limit, the speed
  // would run away above V+)
  const bool forced_up = mode_ == Mode::kStream && jb.j_minus > 0 && f.next.sdot > v_filter;
  const bool over_cap = f.next.sdot > v_plus || forced_up || over_curve;
  // (commit_next lands from here instead where the guard moves the filter's next state past the landing)
  if (on_stream && land_fits && a_land >= decel) {
    c.landing_decel = decel;
    c.landing_end = s_end;
  }
  if (!landing && !over_cap) return;
  double a2 = b.a_plus;
  if (landing) a2 = std::min(a2, a_land);
  const double cap = forced_up ? std::min(v_plus, v_filter) : v_plus;
  if (over_cap) a2 = std::min(a2, (cap - x.sdot) / ts);
  if (over_curve)
    a2 = std::min(a2, (filter_speed_bound(v_plus, ProfileReading::kAtLookAheadPoint) - x.sdot) / ts);
  a2 = std::max({a2, b.a_minus, -x.sdot / ts});
  c.jerk_relaxed = true;
  c.v_filter = std::min(v_filter, v_plus);
  c.jerk_next = second_order_next(a2, landing && a2 == a_land, s_end);
}

JerkFilterState Planner::second_order_next(double a2, bool lands, double s_end) const noexcept {
  const double ts = config_.ts;
  const FilterState& x = state_;
  if (lands && x.sdot / -a2 <= ts) return {s_end, 0.0, 0.0};
  // (a2 = -s' / Ts stops the speed within the period: exactly zero, not the round-off of s' + a2 Ts,
  // 1.4e-17 at seed 20261213 case 2784, from which a landing latched onto an end 4.8e-6 ahead took
  // the constant deceleration s'^2 / (2 (s_end - s)) = 2e-29 and never arrived)
  const double v_next = a2 == -x.sdot / ts ? 0.0 : std::max(x.sdot + a2 * ts, 0.0);
  return {x.s + x.sdot * ts + 0.5 * a2 * ts * ts, v_next, a2};
}

double Planner::path_acceleration(const PathBounds& b, const Reference& ref, double v_scaled,
                                  Cycle& c) noexcept {
  const double ts = config_.ts;
  const double sdot = state_.sdot;
  const double s_end = path_.s_end();
  // The braking profile bounds the speed at the end of this period (where s will be), so that the
  // platform can always come to rest at the end of the known path within the bounds ahead.
  // (the profile's look-back of the step's travel: see BrakingProfile::set_step_period)
  if (mode_ == Mode::kStream) {
    profile().set_step_period(ts);
    extend_stream_profile();
  }
  const double v_filter = filter_speed_bound(v_scaled, ProfileReading::kSmallestOverWindow);
  c.v_filter = v_filter;
  const double lv = b.feasible() ? 0.0 : least_violation_acceleration(cur_.dT, cur_.ddT, sdot);
  double a = 0;
  if (mode_ == Mode::kMove || mode_ == Mode::kStream) {
    const FilterOutput f = filter_.step(state_, {.o = ref.o,
                                                 .odot = ref.odot,
                                                 .v_max = v_filter,
                                                 .a_minus = b.a_minus,
                                                 .a_plus = b.a_plus,
                                                 .infeasible_acceleration = lv});
    a = f.sddot;
    c.converted = f.converted;
  }
  // Follow mode: while the platform moves away from its target, or towards it faster than it can stop
  // short of it, brake as hard as the bounds allow. A blend that starts along the current velocity
  // bulges past the target; time-optimal along it would speed up on the way out to its turn, and with a
  // new sample every few cycles the next blend starts before the turn along the faster velocity: the
  // platform would wind up away from the samples.
  if (mode_ == Mode::kStopping || (mode_ == Mode::kMove && follow_.active && must_brake_for_target())) {
    // Brake as hard as the bounds allow, never reversing.
    a = std::max(b.feasible() ? std::clamp(-sdot / ts, b.a_minus, b.a_plus) : lv, -sdot / ts);
  }
  // Exact arrival: within two periods of the end, land on it at rest with the two-period deadbeat pair
  // (a0 now, a1 = -sdot/Ts - a0 next) when both fit the bounds: s_k+2 = s_end, sdot_k+2 = 0.
  if ((mode_ == Mode::kMove || mode_ == Mode::kStream) && b.feasible()) {
    const double r = s_end - state_.s;
    if (r >= 0 && r <= 2.0 * sdot * ts + std::max(0.0, b.a_plus) * ts * ts) {
      const double a0 = (r - 1.5 * sdot * ts) / (ts * ts);
      const double a1 = -sdot / ts - a0;
      if (a0 >= b.a_minus && a0 <= b.a_plus) {
        // a1 is applied next period, from s_k+1 to s_end: check it against the bounds at both (at s_end
        // the current bounds can be meaningless, e.g. where a stream path starts with zero tangent). A
        // path that hardly moves the legs near its end has a+ of 10^4-10^5 1/s^2: the two periods then
        // reach far, and a0 > 0 leapt to a speed far above the bound at s_k+1 (5 -> 297 1/s against V+
        // 192), or to where a1 was outside the bounds there: flagged rows, |a| up to 1.5 times the
        // limit. So a landing that speeds up stays within V+ at s_k+1 too.
        const double v1 = sdot + a0 * ts;
        auto fits_at = [&](double s_at, bool speed) {
          const PathBounds be = bounds_at(s_at, v1);
          return a1 >= be.a_minus && a1 <= be.a_plus && (!speed || v1 <= std::max(sdot, be.V_plus));
        };
        const double s1 = std::min(s_end, state_.s + (sdot + 0.5 * a0 * ts) * ts);
        if (fits_at(s_end, false) && fits_at(s1, true)) a = a0;
      }
    }
  }
  return a;
}

void Planner::commit_next(double a, Cycle& c) noexcept {
  const LegLimits lim = planning_limits();
  const double ts = config_.ts;
  const double sdot = state_.sdot;
  const double s_end = path_.s_end();
  const bool following = mode_ == Mode::kMove || mode_ == Mode::kStream;
  FilterState next;
  double next_sddot = 0;
  if (jerk_limited_) {
    // The third-order filter integrated the period exactly and never passes the end (if it did, the
    // end is clamped and counted). Its speed is not lowered here: a jump of sdot would be a jerk; the
    // commanded-length guard below judges velocity, acceleration and jerk of what is commanded.
    next = {c.jerk_next.s, std::max(c.jerk_next.sdot, 0.0)};
    next_sddot = c.jerk_next.sddot;
    if (next.s > s_end) {
      c.end_clamped = next.s > s_end + kEndRoundOff * std::max(1.0, std::abs(s_end));
      next = {s_end, 0.0};
      next_sddot = 0;
    }
    evaluate(next.s, c.next);
  } else {
    // Integrate; never below zero speed, never past the known end of the path.
    a = std::max(a, -sdot / ts);
    next = filter_.integrate(state_, a);
    next.sdot = std::max(next.sdot, 0.0);  // sdot + (-sdot / Ts) Ts can round below zero
    if (next.s > s_end) {
      // Landing: stopping within this period ends within rounding of s_end (not counted), or s would
      // really have passed the end of the known path (counted: the braking profile failed).
      c.end_clamped = state_.s + 0.5 * sdot * ts > s_end + kEndRoundOff * std::max(1.0, std::abs(s_end));
      next = {s_end, 0.0};
    }
    // The next leg velocities T'(s_k+1) sdot_k+1 stay within their limit (the speed is lowered if not).
    evaluate(next.s, c.next);
  }
  for (int iter = 0; iter < 3 && !jerk_limited_; ++iter) {
    const double max_tangent = c.next.dT.cwiseAbs().maxCoeff();
    const double v_next =
        max_tangent > kZeroTangent ? lim.velocity / max_tangent * (1.0 - kGuardMargin) : kNoVelocityBound;
    if (next.sdot <= v_next) break;
    c.velocity_guarded = true;
    next.sdot = v_next;
    next.s = std::min(state_.s + 0.5 * (sdot + next.sdot) * ts, s_end);
    evaluate(next.s, c.next);
  }
  // Arrival within round-off: land exactly (the commanded-length check below still judges it).
  if (following && s_end - next.s <= kArrivalTolerance && next.sdot <= kArrivalTolerance && next.s != s_end) {
    next = {s_end, 0.0};
    next_sddot = 0;
    evaluate(next.s, c.next);
  }
  // What goes to the drives is T(s_k+1): its finite differences with the two commanded lengths before
  // it must be within the limits, whatever the arithmetic above assumed. Correct s_k+1 if not. With a
  // limit_scale < 1 the scaled limits are asked for first; where they cannot hold (the first row of a
  // scaled move after a motion at the full limits, whose last step is still in the second difference),
  // the rig's limits are the hard bound, and only a row beyond those is flagged infeasible.
  double s_new = commanded_length_guard(next.s, s_end, planning_limits(), c);
  if (c.infeasible && limit_scale_ < 1.0) {
    c.infeasible = false;
    evaluate(next.s, c.next);
    s_new = commanded_length_guard(next.s, s_end, kin_->limits(), c);
  }
  const double ds_filter = next.s - state_.s;
  // (jerk limit: a guarded step more than twice the filter's is a leap along the path, across a turn of
  // the legs, as a return is: seed 7 stream case 1999, a stream's last samples, where a step of 0.33 in
  // s from rest read by the steps in s as s' 248 against a V+ of 100, and |a| 1.46 times the limit
  // followed)
  constexpr double kGuardLeapShare = 2.0;
  const bool leapt_ahead = jerk_limited_ && s_new - state_.s > kGuardLeapShare * std::max(ds_filter, 0.0);
  if (s_new != next.s && jerk_limited_ &&
      std::abs(s_new - next.s) <= kSmallCorrection * std::max(ds_filter, 0.0)) {
    // Jerk limit, a small correction (round-off of the bounds moving within the period): the filter's
    // (sdot, sddot) stay; an estimate from the corrected steps would be worse than the filter's state.
    c.length_guarded = true;
    next.s = s_new;
  } else if (s_new != next.s && (c.path_return || leapt_ahead)) {
    // Past a turn of the path the steps in s say nothing of the motion: the speed is the legs' step along
    // the tangent there, and the filter starts that part at zero s''.
    c.length_guarded = true;
    next.s = s_new;
    const double tangent2 = c.next.dT.squaredNorm();
    next.sdot = tangent2 > 0 ? std::max(0.0, (c.next.T - cur_.T).dot(c.next.dT) / (tangent2 * ts)) : 0.0;
    next_sddot = 0;
  } else if (s_new != next.s) {
    c.length_guarded = true;
    next.s = s_new;
    // The speed at k+1 extrapolated from the last two steps, (3 ds_k - ds_k-1) / (2 Ts): exact for
    // constant acceleration, and unlike 2 ds_k / Ts - sdot_k it does not carry a corrected step's
    // error into an oscillating sdot.
    const double ds = s_new - state_.s, ds_before = state_.s - s_prev_;
    next.sdot = std::max(0.0, (3.0 * ds - ds_before) / (2.0 * ts));
    // (jerk limit: the filter goes on from the acceleration of the last two steps)
    if (jerk_limited_) next_sddot = next.sdot > 0 ? (ds - ds_before) / (ts * ts) : 0.0;
  }
  // (jerk limit: a guarded state past the landing the filter's own next state left room for is the
  // second-order landing from s_k instead: seed 20261226 case 3938, the guard's jerk window after a
  // return under the braking curve took back half its deceleration, and the next state was 3530 1/s^2
  // from the end against a bound of 3400; docs/jerk.md, "Path-mode streams" item 16)
  if (jerk_limited_ && !c.jerk_relaxed && c.landing_decel < 0 && !c.path_return && next.sdot > 0) {
    const double rest_next = c.landing_end - next.s;
    const bool arrives = std::abs(rest_next) <= kArrivalTolerance && next.sdot <= kArrivalTolerance;
    if (!arrives && (rest_next <= 0 || -next.sdot * next.sdot / (2.0 * rest_next) <
                                           kRelaxedLandingShare * c.landing_decel)) {
      const double a_land = -sdot * sdot / (2.0 * (c.landing_end - state_.s));
      const double a2 = std::max({a_land, c.bounds.a_minus, -sdot / ts});
      relaxed_landing_path_ = path_id_;
      relaxed_landing_end_ = c.landing_end;
      c.jerk_relaxed = true;
      c.length_guarded = c.infeasible = c.end_clamped = c.velocity_guarded = false;
      c.jerk_next = second_order_next(a2, a2 == a_land, c.landing_end);
      commit_next(a, c);
      return;
    }
  }
  if (c.jerk_relaxed) {
    // (the second-order step: flagged when its jerk is above the limit)
    const double j = (c.next.T - 3.0 * (cur_.T - l_prev_) - l_prev2_).cwiseAbs().maxCoeff();
    if (j > kin_->limits().jerk * ts * ts * ts * (1.0 - kGuardMargin)) c.infeasible = true;
  }
  if (jerk_limited_) {
    c.sddot = sddot_;
    c.sddot_next = next_sddot;
    c.sdddot = (next_sddot - sddot_) / ts;
  } else {
    c.sddot = (next.sdot - sdot) / ts;
  }
  c.state = next;
}

namespace {

constexpr int kLegCount = static_cast<int>(kLegs);
constexpr double kGoldenRatio = 0.6180339887498949;  // (sqrt(5) - 1) / 2

}  // namespace

Planner::LengthWindows Planner::length_windows(const LegLimits& lim, bool jerk) const noexcept {
  const double ts = config_.ts;
  const LegVector& l1 = cur_.T;  // l_k
  LengthWindows w;
  w.jerk = jerk;
  w.zero_acceleration = 2.0 * l1 - l_prev_;
  w.zero_jerk = 3.0 * (l1 - l_prev_) + l_prev2_;
  w.dv = lim.velocity * ts * (1.0 - kGuardMargin);
  w.da = lim.acceleration * ts * ts * (1.0 - kGuardMargin);
  w.dj = jerk ? lim.jerk * ts * ts * ts * (1.0 - kGuardMargin) : 0.0;
  for (int i = 0; i < kLegCount; ++i) {
    w.vel_lo[i] = std::max(l1[i] - w.dv, lim.stroke_min);
    w.vel_hi[i] = std::min(l1[i] + w.dv, lim.stroke_max);
    w.va_lo[i] = std::max(w.vel_lo[i], w.zero_acceleration[i] - w.da);
    w.va_hi[i] = std::min(w.vel_hi[i], w.zero_acceleration[i] + w.da);
    w.lo[i] = jerk ? std::max(w.va_lo[i], w.zero_jerk[i] - w.dj) : w.va_lo[i];
    w.hi[i] = jerk ? std::min(w.va_hi[i], w.zero_jerk[i] + w.dj) : w.va_hi[i];
  }
  return w;
}

bool Planner::newton_into_windows(const LengthWindows& w, double s_end, double& s, Cycle& c) noexcept {
  // Newton steps on the most violated bound (T is monotonic in s over the few micrometres involved),
  // aiming a little inside the admissible window.
  const double aim = kGuardAim * (w.jerk ? std::min(w.da, w.dj) : w.da);
  for (int iter = 0; iter < kGuardIterations; ++iter) {
    double up = 0, down = 0;
    bool stuck = false, violated = false;
    for (int i = 0; i < kLegCount; ++i) {
      const double t = c.next.T[i];
      double want = 0;
      if (t > w.hi[i]) {
        want = std::max(w.hi[i] - aim, w.lo[i]) - t;
      } else if (t < w.lo[i]) {
        want = std::min(w.lo[i] + aim, w.hi[i]) - t;
      } else {
        continue;
      }
      violated = true;
      const double d = c.next.dT[i];
      if (std::abs(d) <= kZeroTangent) {
        stuck = true;
        continue;
      }
      const double step = want / d;
      (step > 0 ? up : down) = std::max(step > 0 ? up : down, std::abs(step));
    }
    if (!violated) return true;
    if (stuck || (up > 0 && down > 0)) return false;
    const double s_next = std::clamp(s + up - down, state_.s, s_end);
    if (s_next == s) return false;
    s = s_next;
    evaluate(s, c.next);
  }
  return false;
}

Planner::LengthExcess Planner::length_excess(const LengthWindows& w, double x, Cycle& c) noexcept {
  evaluate(x, c.next);
  double acc = 0, vel = 0, jrk = 0;
  for (int i = 0; i < kLegCount; ++i) {
    const double t = c.next.T[i];
    vel = std::max({vel, t - w.vel_hi[i], w.vel_lo[i] - t});
    if (w.jerk) {
      acc = std::max({acc, t - w.zero_acceleration[i] - w.da, w.zero_acceleration[i] - w.da - t});
      jrk = std::max({jrk, t - w.zero_jerk[i] - w.dj, w.zero_jerk[i] - w.dj - t});
    } else {
      acc = std::max({acc, t - w.hi[i], w.lo[i] - t});
    }
  }
  LengthExcess e;
  e.velocity = vel;
  if (w.jerk) {
    e.hard = std::max(acc, 0.0) / w.da + std::max(vel, 0.0) / w.dv;
    e.jerk = std::max(jrk, 0.0) / w.dj;
    e.weighted = kHardPenalty * e.hard + e.jerk;
  } else {
    e.weighted = std::max(acc, 0.0) / w.da + kVelocityPenalty * std::max(vel, 0.0) / w.dv;
  }
  return e;
}

bool Planner::step_into_windows(const LegVector& lo, const LegVector& hi, double s_end, double& x, double& from,
                                double& to, Cycle& c) noexcept {
  // Each leg's window, linearised in s at x (c.next evaluated there), is an interval of s: step to the
  // middle of their intersection [from, to].
  const double s0 = state_.s;
  for (int iter = 0; iter < kJerkGuardScan; ++iter) {
    from = s0, to = s_end;
    bool inside = true;
    for (int i = 0; i < kLegCount; ++i) {
      const double t = c.next.T[i], d = c.next.dT[i];
      if (t < lo[i] || t > hi[i]) inside = false;
      if (std::abs(d) <= kZeroTangent) {
        if (t < lo[i] || t > hi[i]) from = s_end, to = s0;  // cannot be moved into its window
        continue;
      }
      const double a1 = x + (lo[i] - t) / d, a2 = x + (hi[i] - t) / d;
      from = std::max(from, std::min(a1, a2));
      to = std::min(to, std::max(a1, a2));
    }
    if (inside) return true;
    if (!(from <= to)) return false;
    const double x_next = 0.5 * (from + to);
    if (x_next == x) return false;
    x = x_next;
    evaluate(x, c.next);
  }
  return false;
}

bool Planner::return_into_windows(const LengthWindows& w, double s_end, double& x, Cycle& c) noexcept {
  // March on in steps of kReturnStepShare of the largest one over which some leg cannot reach its
  // window (the leg's length moves by at most |T'| h + |T''| h^2 / 2 over h, T' and T'' taken at the
  // step's start). Where every leg's length has crossed the middle of its window between two steps (or
  // is within the window at one of them), a return lies between them: regula falsi on the leg with the
  // largest change, each point tried by the windows' linearised intersection.
  LegVector mid, half, off_a, off_b;
  for (int i = 0; i < kLegCount; ++i) {
    if (w.lo[i] > w.hi[i]) return false;  // the windows of this leg do not meet: nothing to find
    mid[i] = 0.5 * (w.lo[i] + w.hi[i]);
    half[i] = 0.5 * (w.hi[i] - w.lo[i]);
  }
  auto try_at = [&](double x_try) {
    double from = x_try, to = s_end;
    x = x_try;
    evaluate(x, c.next);
    return step_into_windows(w.lo, w.hi, s_end, x, from, to, c);
  };
  double a = state_.s;
  evaluate(a, c.next);
  off_a = c.next.T - mid;
  int tries = kReturnRefine;  // (over all brackets: the march's cost stays bounded)
  for (int iter = 0; iter < kReturnScan && a < s_end; ++iter) {
    double h = 0;
    for (int i = 0; i < kLegCount; ++i) {
      const double gap = std::abs(off_a[i]) - half[i];
      if (gap <= 0) continue;
      const double slope = std::abs(c.next.dT[i]), curve = std::abs(c.next.ddT[i]);
      h = std::max(h, 2.0 * gap / (slope + std::sqrt(slope * slope + 2.0 * curve * gap)));
    }
    if (!std::isfinite(h)) return false;
    const double b = std::min(s_end, a + kReturnStepShare * h);
    if (b <= a) return false;
    evaluate(b, c.next);
    const bool out_of_reach = (c.next.T - cur_.T).cwiseAbs().maxCoeff() > kReturnReach * w.dv;
    off_b = c.next.T - mid;
    bool crossed = true;
    int widest = 0;
    for (int i = 0; i < kLegCount; ++i) {
      const bool within = std::abs(off_a[i]) <= half[i] || std::abs(off_b[i]) <= half[i];
      if (!within && off_a[i] * off_b[i] > 0) crossed = false;
      if (std::abs(off_b[i] - off_a[i]) > std::abs(off_b[widest] - off_a[widest])) widest = i;
    }
    if (crossed) {
      double lo = a, hi = b, f_lo = off_a[widest], f_hi = off_b[widest];
      int side = 0;
      for (; tries > 0; --tries) {
        const double x_try =
            f_hi != f_lo ? std::clamp(lo - f_lo * (hi - lo) / (f_hi - f_lo), lo, hi) : 0.5 * (lo + hi);
        if (try_at(x_try)) return true;
        evaluate(x_try, c.next);
        const double f = c.next.T[widest] - mid[widest];
        // (Illinois: the end kept twice in a row has its value halved, so that the bracket closes)
        if ((f > 0) == (f_lo > 0)) {
          lo = x_try, f_lo = f;
          if (side == -1) f_hi *= 0.5;
          side = -1;
        } else {
          hi = x_try, f_hi = f;
          if (side == 1) f_lo *= 0.5;
          side = 1;
        }
      }
    }
    // (further out a return would skip more of the path than the legs travel in kReturnReach periods
    // at the velocity limit)
    if (out_of_reach || tries == 0) return false;
    a = b;
    off_a = off_b;
    if (crossed) evaluate(a, c.next);  // (the refinement moved c.next)
  }
  return false;
}

double Planner::golden_least_excess(const LengthWindows& w, double from, double to, Cycle& c) noexcept {
  double x1 = to - kGoldenRatio * (to - from), x2 = from + kGoldenRatio * (to - from);
  double f1 = length_excess(w, x1, c).weighted, f2 = length_excess(w, x2, c).weighted;
  for (int iter = 0; iter < kGoldenIterations; ++iter) {
    if (f1 <= f2) {
      to = x2, x2 = x1, f2 = f1;
      x1 = to - kGoldenRatio * (to - from);
      f1 = length_excess(w, x1, c).weighted;
    } else {
      from = x1, x1 = x2, f1 = f2;
      x2 = from + kGoldenRatio * (to - from);
      f2 = length_excess(w, x2, c).weighted;
    }
  }
  return f1 <= f2 ? x1 : x2;
}

double Planner::back_off_towards_rest(const LengthWindows& w, double best, LengthExcess& e, Cycle& c) noexcept {
  // The velocity limit and the stroke are hard: s_k always keeps them (holding the last length).
  // (with the jerk window: while a hard excess includes a velocity excess; without: while the
  // velocity's weight shows in the excess)
  const double s0 = state_.s;
  auto violated = [&] {
    return w.jerk ? e.hard > 0 && e.velocity > 0 : e.weighted >= kVelocityPenalty * kGuardMargin;
  };
  for (int iter = 0; iter < kGoldenIterations && violated(); ++iter) {
    best = s0 + 0.5 * (best - s0);
    e = length_excess(w, best, c);
  }
  if (violated()) {
    best = s0;
    e = length_excess(w, best, c);
  }
  return best;
}

double Planner::least_jerk_excess(const LengthWindows& w, double s, double x_hi, double s_end, Cycle& c) noexcept {
  const double s0 = state_.s;
  c.path_return = false;
  double x = s, from = s0, to = s_end;
  // (the windows of all three limits can still meet where Newton stops because two legs pull opposite
  // ways: the jerk window is J Ts^3 wide, nanometres at a low limit)
  if (jerk_blends_ && step_into_windows(w.lo, w.hi, s_end, x, from, to, c)) return x;
  // Infeasible for the jerk: the length within the velocity and acceleration windows and the stroke
  // (the second-order guarantee) with the least jerk excess, searched over the linearised
  // intersection of those windows; the least excess over the wide range where that misses.
  x = s;
  evaluate(x, c.next);
  const bool va_found = step_into_windows(w.va_lo, w.va_hi, s_end, x, from, to, c);
  const double x_va = x;
  // (lexicographic: the velocity and acceleration excess first, then the jerk excess)
  double best = x_va;
  LengthExcess best_e;
  bool any = false;
  auto consider = [&](double x_c) {
    const LengthExcess e = length_excess(w, x_c, c);
    if (!any || e.hard < best_e.hard || (e.hard == best_e.hard && e.jerk < best_e.jerk)) {
      best = x_c, best_e = e, any = true;
    }
  };
  // (candidates: the centre of the linearised intersection and the search over it, then the search
  // over the wide range, holding still (near rest it can keep all three), and the windows of all
  // three limits intersected again from the best point found)
  if (va_found) {
    consider(x_va);
    consider(golden_least_excess(w, std::max(std::min(from, x_va), s0),
                                 std::min(std::max(to, x_va), std::max(x_hi, x_va)), c));
  }
  if (!va_found || best_e.jerk > kGuardMargin) consider(golden_least_excess(w, s0, x_hi, c));
  if (best_e.jerk > kGuardMargin) consider(s0);
  if (best_e.jerk > kGuardMargin) {
    double x3 = best;
    evaluate(x3, c.next);
    if (step_into_windows(w.lo, w.hi, s_end, x3, from, to, c)) consider(x3);
  }
  // (the path can come back into all three windows further on, past a turn back along itself: a state
  // at rest whose leg accelerations are not zero keeps the jerk only by a length there)
  if (best_e.jerk > kGuardMargin) {
    double x4 = s0;
    if (return_into_windows(w, s_end, x4, c)) consider(x4);
    c.path_return = best == x4 && best_e.jerk <= kGuardMargin;
  }
  // No length keeps both velocity and acceleration (the state lost the second-order guarantee): the
  // velocity limit and the stroke stay hard, the least acceleration excess among the lengths that
  // keep them.
  LengthExcess e = length_excess(w, best, c);
  best = back_off_towards_rest(w, best, e, c);
  // (flagged when a limit itself is exceeded, not only the guard's margin inside it; the jerk window
  // is nanometres wide at a low limit: beyond the round-off of the third difference)
  c.infeasible = e.hard > kGuardMargin || e.jerk * w.dj > kJerkRoundOff;
  return best;
}

double Planner::least_acceleration_excess(const LengthWindows& w, double x_hi, Cycle& c) noexcept {
  // The least acceleration excess over the lengths the velocity limit and the stroke allow (golden
  // section; s_k itself is always allowed); flagged infeasible only if even the best one exceeds the
  // acceleration limit.
  double best = golden_least_excess(w, state_.s, x_hi, c);
  LengthExcess e = length_excess(w, best, c);
  best = back_off_towards_rest(w, best, e, c);
  c.infeasible = e.weighted > 0;
  return best;
}

double Planner::commanded_length_guard(double s_try, double s_end, const LegLimits& lim, Cycle& c) noexcept {
  // Jerk limit: the third difference is judged too (a second-order step has the second-order guard).
  const LengthWindows w = length_windows(lim, jerk_limited_ && !c.jerk_relaxed);
  const double s0 = state_.s;
  double s = std::clamp(s_try, s0, s_end);
  if (s != s_try) evaluate(s, c.next);
  if (newton_into_windows(w, s_end, s, c)) return s;
  // No admissible length found by Newton: the least excess, searched from s_k over twice the step
  // tried (or two velocity windows). Jerk limit: the velocity and acceleration limits and the stroke
  // are hard, the jerk is soft (an acceleration excess is a load on the rig, a jerk excess a matter of
  // comfort).
  const double max_tangent = std::max(cur_.dT.cwiseAbs().maxCoeff(), kZeroTangent);
  const double x_hi = std::min(s_end, s0 + std::max(2.0 * (s_try - s0), 2.0 * w.dv / max_tangent));
  return w.jerk ? least_jerk_excess(w, s, x_hi, s_end, c) : least_acceleration_excess(w, x_hi, c);
}

void Planner::write_row(PlannerOutput& out, const Cycle& c) noexcept {
  const LegLimits& lim = kin_->limits();  // ratios against the rig's limits, whatever the move's limit_scale
  const double ts = config_.ts;
  const double sdot = state_.sdot;
  out.time = time_;
  out.o = c.ref.o;
  out.odot = std::clamp(c.ref.odot, 0.0, std::max(c.v_filter, 0.0));
  out.s = state_.s;
  out.sdot = sdot;
  out.sddot = c.sddot;
  out.sdddot = c.sdddot;
  out.s_end = path_.s_end();
  out.bounds = c.bounds;
  out.jerk_bounds = c.jerk_bounds;
  out.v_scaled = c.v_scaled;
  out.v_filter = c.v_filter;
  out.lambda_v = c.lambda;
  out.kappa = c.kappa;
  out.level = c.level;
  out.pose = cur_.p.pose;
  out.lengths = cur_.T;
  // What the drives get: finite differences of the commanded lengths (l_k+1 is decided in this cycle).
  out.velocities = (cur_.T - l_prev_) / ts;
  out.accelerations = (c.next.T - 2.0 * cur_.T + l_prev_) / (ts * ts);
  out.jerks = (c.next.T - 3.0 * (cur_.T - l_prev_) - l_prev2_) / (ts * ts * ts);
  out.path_velocities = cur_.dT * sdot;
  out.path_accelerations = leg_accelerations(cur_.dT, cur_.ddT, sdot, c.sddot);
  out.velocity_ratio = out.velocities.cwiseAbs().maxCoeff() / lim.velocity;
  out.acceleration_ratio = out.accelerations.cwiseAbs().maxCoeff() / lim.acceleration;
  out.jerk_ratio = std::isfinite(lim.jerk) ? out.jerks.cwiseAbs().maxCoeff() / lim.jerk : 0.0;
  out.infeasible = c.infeasible;
  out.converted = c.converted;
  out.velocity_guarded = c.velocity_guarded;
  out.length_guarded = c.length_guarded;
  out.acceleration_violation = out.acceleration_ratio > 1.0 + config_.violation_tolerance;
  out.jerk_violation = out.jerk_ratio > 1.0 + config_.violation_tolerance;
  out.jerk_relaxed = c.jerk_relaxed;
  out.path_id = path_id_;
  out.target_id = mode_ == Mode::kMove && !follow_.active ? move_.id : 0;
  out.stream_mode = stream_mode_;
  out.lag_time = lag_time_;
  out.lag_distance = lag_distance_;
  ++counters_.cycles;
  if (c.infeasible) ++counters_.infeasible_cycles;
  if (!c.bounds.feasible()) ++counters_.empty_bounds_cycles;
  if (c.converted) ++counters_.converted_cycles;
  if (c.velocity_guarded) ++counters_.velocity_guard_cycles;
  if (c.length_guarded) ++counters_.length_guard_cycles;
  if (c.end_clamped) ++counters_.end_clamp_cycles;
  if (out.acceleration_violation) ++counters_.acceleration_violation_cycles;
  if (!c.jerk_bounds.feasible()) ++counters_.empty_jerk_bounds_cycles;
  if (out.jerk_violation) ++counters_.jerk_violation_cycles;
  if (c.jerk_relaxed) ++counters_.jerk_relaxed_cycles;
  if (out.velocity_ratio > 1.0 + config_.violation_tolerance) ++counters_.velocity_violation_cycles;
}

Status Planner::advance(const Cycle& c) noexcept {
  const double s_end = path_.s_end();
  Status status = Status::kIdle;
  switch (mode_) {
    case Mode::kMove:
      status = follow_.active ? Status::kStreaming : Status::kMoving;
      break;
    case Mode::kStream:
      status = (state_.sdot == 0.0 && state_.s >= s_end && !path_.stream_closed()) ? Status::kStreamWaiting
                                                                                   : Status::kStreaming;
      break;
    case Mode::kStopping:
      status = Status::kStopping;
      break;
    case Mode::kFinished:
      // (a target whose adoption waited for the budget while this path arrived is taken up next cycle)
      if (adopting_.valid()) {
        status = Status::kMoving;
      } else if (follow_.active && follow_.pending.valid()) {
        status = Status::kStreaming;
      } else {
        status = follow_.active && !follow_.ending ? Status::kStreamWaiting : Status::kFinished;
      }
      break;
    default:
      status = Status::kIdle;
      break;
  }
  if (rejected_this_cycle_) status = Status::kTargetRejected;

  const double s_row = state_.s;  // row k stays evaluable on path_ until the next step
  s_prev_ = s_row;
  l_prev2_ = l_prev_;
  l_prev_ = cur_.T;
  state_ = c.state;
  sddot_ = c.sddot_next;
  cur_ = c.next;
  time_ += config_.ts;
  // At rest: zero speed and a last step small enough that holding still is within the limits.
  const double last_step = (cur_.T - l_prev_).cwiseAbs().maxCoeff();
  const LegLimits lim = planning_limits();
  bool still =
      state_.sdot == 0.0 && last_step <= lim.acceleration * config_.ts * config_.ts * (1.0 - kGuardMargin);
  if (jerk_limited_ && still) {
    // and holding from here is within the jerk limit: |l_k+2 - 3 l_k+1 + 3 l_k - l_k-1| with l_k+2 = l_k+1
    const double hold_jerk = (-2.0 * (cur_.T - l_prev_) + (l_prev_ - l_prev2_)).cwiseAbs().maxCoeff();
    still = sddot_ == 0.0 && hold_jerk <= lim.jerk * config_.ts * config_.ts * config_.ts * (1.0 - kGuardMargin);
  }
  const bool arrived = state_.s == s_end && still;
  if (mode_ == Mode::kMove && arrived && c.ref.o >= s_end) {
    mode_ = Mode::kFinished;
  } else if (mode_ == Mode::kStream) {
    if (arrived && path_.stream_closed()) {
      mode_ = Mode::kFinished;
    } else {
      path_.discard_before(s_row - 1.0);
    }
  } else if (mode_ == Mode::kStopping && still) {
    mode_ = Mode::kIdle;
  }
  if (follow_.ending && (mode_ == Mode::kFinished || mode_ == Mode::kIdle) && !follow_.pending.valid()) {
    follow_ = {};  // the follow stream has ended at rest on its last target
    if (status == Status::kStreamWaiting) status = Status::kFinished;
  }
  return status;
}

Status Planner::step(PlannerOutput& out) noexcept {
  if (mode_ == Mode::kUninitialised) {
    out = PlannerOutput{};
    out.status = Status::kNotReset;
    return out.status;
  }
  if (mode_ == Mode::kFault) return fail_numerical(out);
  rejected_this_cycle_ = false;
  const LegLimits lim = planning_limits();  // the current move's limit_scale (streams: 1)
  Cycle c;
  adopt_handed_over();                                                                        // 1
  c.bounds = compute_bounds(cur_.dT, cur_.ddT, state_.sdot, lim.velocity, lim.acceleration);  // 2
  if (jerk_limited_) {
    c.dddT = path_third_derivative(path_, *kin_, state_.s);
  }
  c.lambda = velocity_scaling(c.kappa, c.level);                                              // 3
  c.ref = reference();                                                                        // 4
  c.v_scaled = c.lambda * planned_speed_bound(c.bounds);
  if (jerk_limited_) c.jerk_bounds = planning_jerk_bounds(c.bounds, c.v_scaled, c.dddT, kJerkPlanningShare * lim.jerk);
  double a = 0;
  if (jerk_limited_) {
    path_jerk(c.bounds, c.ref, c.v_scaled, c);  // 5 (third order)
  } else {
    a = path_acceleration(c.bounds, c.ref, c.v_scaled, c);  // 5
  }
  commit_next(a, c);  // 6
  if (!std::isfinite(c.state.s) || !std::isfinite(c.state.sdot) || !std::isfinite(c.sddot) ||
      !finite(c.next.T) || !finite(c.next.dT) || !finite(c.next.ddT)) {
    return fail_numerical(out);
  }
  update_lag(cur_.p.pose);
  write_row(out, c);        // 7
  out.status = advance(c);  // 8
  out.counters = counters_;
  last_good_ = out;
  return out.status;
}

}  // namespace stewart::planner
