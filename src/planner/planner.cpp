#include "stewart/planner/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "stewart/kinematics/condition_number.hpp"
#include "stewart/planner/time_law.hpp"

namespace stewart::planner {

const char* to_string(Status status) noexcept {
  switch (status) {
    case Status::kIdle: return "idle";
    case Status::kMoving: return "moving";
    case Status::kFinished: return "finished";
    case Status::kStreaming: return "streaming";
    case Status::kStreamWaiting: return "stream-waiting";
    case Status::kStopping: return "stopping";
    case Status::kNotReset: return "not-reset";
    case Status::kTargetRejected: return "target-rejected";
    case Status::kNumericalError: return "numerical-error";
  }
  return "?";
}

namespace {

bool finite(const Vec6& v) noexcept { return v.allFinite(); }

// Distance over which a pose-space tangent is compared with the chord: angles are weighted by the
// platform's joint radius, so that 1 rad counts like the arc its joints travel.
double weighted_norm(const Vec6& v, double radius) noexcept {
  return std::sqrt(v.head<3>().squaredNorm() + radius * radius * v.tail<3>().squaredNorm());
}

}  // namespace

Planner::Planner(const Kinematics& kinematics, const WorkspaceMap* map, const VelocityRegulation& regulation,
                 const PlannerConfig& config)
    : kin_(&kinematics),
      map_(map),
      regulation_(&regulation),
      config_(config),
      filter_(config.ts, FilterOptions{config.braking_margin, 0.01, true, true}),
      fk_(kinematics) {
  if (!(config.ts > 0) || !(config.braking_margin > 0 && config.braking_margin <= 1) ||
      !(config.stream_delay >= 0) || config.path_check_samples < 2 || !(config.stroke_margin >= 0)) {
    throw std::invalid_argument("PlannerConfig out of range (see load_planner_config for the valid ranges)");
  }
  const LegLimits& lim = kinematics.limits();
  if (!(lim.velocity > 0 && lim.acceleration > 0 && lim.stroke_min < lim.stroke_max)) {
    throw std::invalid_argument("leg limits must have velocity > 0, acceleration > 0, stroke_min < stroke_max");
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
      return fmt::format("leg {} would be {:.4f} m, outside the stroke [{:.4f}, {:.4f}] m (limits {} .. {} m "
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
    return fmt::format("position ({:.4f}, {:.4f}, {:.4f}) m is outside the reachable workspace", pose[0], pose[1],
                       pose[2]);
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
  for (int i = 0; i <= n; ++i) {
    PathPoint p;
    line.eval(static_cast<double>(i) / n, p);
    LegVector l;
    kin_->inverse(p.pose, l);
    if (!kin_->within_stroke(l) || !kin_->within_joint_limits(p.pose)) {
      r.reason = fmt::format("target rejected: the straight path from the current pose leaves the stroke or "
                             "joint limits at {:.0f} % of the way (legs {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} m)",
                             100.0 * i / n, l[0], l[1], l[2], l[3], l[4], l[5]);
      return r;
    }
  }
  r.value.request_ = request;
  r.value.valid_ = true;
  return r;
}

Checked<PreparedSample> Planner::validate_sample(const StreamSample& sample) const {
  Checked<PreparedSample> r;
  if (!std::isfinite(sample.time)) {
    r.reason = "stream sample time is not finite";
    return r;
  }
  if (std::string why = check_pose(sample.pose); !why.empty()) {
    r.reason = fmt::format("stream sample at t = {} s rejected: {}", sample.time, why);
    return r;
  }
  r.value.sample_ = sample;
  r.value.valid_ = true;
  return r;
}

// ---------------------------------------------------------------------------------------------------
// RT side

void Planner::evaluate(double s, Eval& e) const noexcept {
  path_.eval(s, e.p);
  kin_->path_derivatives(e.p.pose, e.p.d1, e.p.d2, e.T, e.dT, e.ddT);
}

bool Planner::path_within_stroke(const LocalPath& path) const noexcept {
  const int n = config_.path_check_samples;
  const double a = path.s_begin(), b = path.s_end();
  for (int i = 0; i <= n; ++i) {
    PathPoint p;
    path.eval(a + (b - a) * i / n, p);
    LegVector l;
    kin_->inverse(p.pose, l);
    if (!finite(l) || !kin_->within_stroke(l) || !kin_->within_joint_limits(p.pose)) return false;
  }
  return true;
}

bool Planner::reset(const Pose& pose) noexcept {
  if (!finite(pose)) return false;
  LegVector l;
  kin_->inverse(pose, l);
  if (!finite(l) || !kin_->within_stroke(l)) return false;
  path_.set_hold(pose);
  state_ = {};
  mode_ = Mode::kIdle;
  time_ = 0;
  move_start_ = 0;
  law_shift_ = 0;
  law_duration_ = 0;
  move_ = {};
  pending_ = {};
  stop_requested_ = stream_end_requested_ = rejected_this_cycle_ = deferred_ = false;
  counters_ = {};
  limit_scale_ = 1.0;
  ++path_id_;
  evaluate(0.0, cur_);
  profile_.clear();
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

void Planner::end_stream() noexcept { stream_end_requested_ = true; }

void Planner::request_stop() noexcept { stop_requested_ = true; }

bool Planner::push_sample(const PreparedSample& prepared) noexcept {
  if (!prepared.valid() || mode_ == Mode::kUninitialised || mode_ == Mode::kFault) return false;
  const StreamSample& sample = prepared.sample();
  const bool streaming = mode_ == Mode::kStream && !path_.stream_closed();
  if (!streaming) {
    // A new stream starts at rest at the current pose.
    if (state_.sdot != 0.0 || mode_ == Mode::kMove || mode_ == Mode::kStopping || pending_.valid()) {
      ++counters_.rejected_samples;
      return false;
    }
    // Control point c sits near s = c - 1: the start pose (point 1) at s = 0 is given the time
    // first sample - delay, the first sample (point 2, s = 1) keeps its own time.
    const Pose start = cur_.p.pose;
    const double t0 = sample.time - config_.stream_delay;
    path_.set_stream(start, sample.pose, t0);
    stream_clock_offset_ = t0 - time_;  // the reference at the next row is at stream time t0
    stream_cursor_ = 1;
    state_ = {};
    mode_ = Mode::kStream;
    limit_scale_ = 1.0;
    stream_end_requested_ = false;
    move_ = {};
    ++path_id_;
    evaluate(0.0, cur_);
    profile_.clear();
  }
  if (!(sample.time > path_.point_time(path_.end_point() - 1))) {
    ++counters_.rejected_samples;
    return false;
  }
  const double old_end = path_.s_end();
  if (!path_.append(sample.pose, sample.time)) {
    ++counters_.rejected_samples;
    return false;
  }
  // Check the segment this sample completed (the spline lies near, not on, the samples).
  const double new_end = path_.s_end();
  for (double f : {0.25, 0.5, 0.75, 1.0}) {
    if (new_end <= old_end) break;
    PathPoint p;
    path_.eval(old_end + f * (new_end - old_end), p);
    LegVector l;
    kin_->inverse(p.pose, l);
    if (!kin_->within_stroke(l) || !kin_->within_joint_limits(p.pose)) {
      path_.drop_last();
      ++counters_.rejected_samples;
      return false;
    }
  }
  ++counters_.stream_samples;
  return true;
}

void Planner::adopt_move(const PreparedMove& move) noexcept {
  const MoveRequest& req = move.request();
  const Pose x0 = cur_.p.pose;
  const Vec6 xd0 = cur_.p.d1 * state_.sdot;  // current pose velocity
  const double speed = weighted_norm(xd0, angle_radius_);
  // Candidates are checked on probe_ (a member: LocalPath holds the stream ring, too big to copy).
  double u0dot = 0;
  Vec6 m0 = Vec6::Zero();
  const Vec6 chord = req.pose - x0;
  const bool moving = state_.sdot > 0 && speed > 1e-12;
  bool found = false;
  if (!moving) {
    probe_.set_line(x0, req.pose);
    found = path_within_stroke(probe_);
  } else {
    // Blend: cubic Hermite from the current pose along the current pose velocity, ending on the target
    // along the chord; sdot is chosen so that P'(0) sdot is the current pose velocity (pose and leg
    // velocities continuous). The start tangent's length is at least the chord and twice the legs'
    // stopping distance; it is lengthened (which lowers sdot and the curvature term T'' sdot^2) until
    // the bounds at the start are regular (sdot <= V+, a- <= 0 <= a+), so the filter starts from a state
    // it can handle. If no candidate is regular and inside the stroke, the move waits for a stop.
    const LegVector ldot = cur_.dT * state_.sdot;
    const double leg_stop = ldot.cwiseAbs2().maxCoeff() / (2.0 * kin_->limits().acceleration * req.limit_scale);
    const double base = std::max({weighted_norm(chord, angle_radius_), 2.0 * leg_stop, 1e-6});
    for (double factor : {1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 9.0}) {
      const double u = speed / (factor * base);
      probe_.set_hermite(x0, xd0 / u, req.pose, chord);
      if (!path_within_stroke(probe_)) continue;
      PathPoint p0;
      probe_.eval(0.0, p0);
      LegVector T, dT, ddT;
      kin_->path_derivatives(p0.pose, p0.d1, p0.d2, T, dT, ddT);
      const PathBounds b = compute_bounds(dT, ddT, u, kin_->limits().velocity * req.limit_scale,
                                          kin_->limits().acceleration * req.limit_scale);
      if (b.a_minus <= 0 && b.a_plus >= 0 && u <= b.V_plus * (1 + 1e-9)) {
        u0dot = u;
        found = true;
        break;
      }
    }
    m0 = xd0 / std::max(u0dot, 1e-300);
  }
  if (!found) {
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
    return;
  }
  if (moving) {
    path_.set_hermite(x0, m0, req.pose, chord);
  } else {
    path_.set_line(x0, req.pose);
  }
  state_ = {0.0, u0dot};
  mode_ = Mode::kMove;
  move_ = req;
  limit_scale_ = req.limit_scale;
  move_start_ = time_;
  law_shift_ = 0;
  law_duration_ = req.duration;
  if (moving && req.duration > 0) {
    // A retarget with a duration: play the cosine law of eq 67 from the point t0 where its velocity,
    // renormalised to what remains (o = (law(t0 + t) - law(t0)) / (1 - law(t0))), equals the current
    // sdot, over a law of duration D + t0 so that the move still ends D after the retarget. Without
    // this the reference would restart from rest and the filter would first brake to it.
    const double d = req.duration;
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
  profile_.build(path_, *kin_, 0.0, 1.0, config_.braking_margin, BrakingProfile::kMaxNodes, limit_scale_);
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

Status Planner::fail_numerical(PlannerOutput& out) noexcept {
  mode_ = Mode::kFault;
  out = last_good_;
  out.status = Status::kNumericalError;
  return out.status;
}

Status Planner::step(PlannerOutput& out) noexcept {
  if (mode_ == Mode::kUninitialised) {
    out = PlannerOutput{};
    out.status = Status::kNotReset;
    return out.status;
  }
  if (mode_ == Mode::kFault) return fail_numerical(out);
  rejected_this_cycle_ = false;
  const double ts = config_.ts;

  // 1. What was handed over since the last cycle.
  if (stop_requested_) {
    stop_requested_ = false;
    pending_ = {};
    deferred_ = false;
    ++counters_.stops;
    if (mode_ == Mode::kMove || mode_ == Mode::kStream || mode_ == Mode::kStopping) {
      mode_ = state_.sdot > 0 ? Mode::kStopping : Mode::kIdle;
    }
  }
  if (pending_.valid() && mode_ != Mode::kStopping) {
    const PreparedMove move = pending_;
    pending_ = {};
    deferred_ = false;
    adopt_move(move);
  }
  if (stream_end_requested_) {
    stream_end_requested_ = false;
    if (mode_ == Mode::kStream) path_.close_stream();
  }

  // The limits this cycle plans with: those of the move adopted above (its limit_scale); the ratios
  // below stay against the rig's.
  LegLimits lim = kin_->limits();
  lim.velocity *= limit_scale_;
  lim.acceleration *= limit_scale_;

  // 2. Bounds at the current state (s_k, sdot_k).
  const double sdot = state_.sdot;
  const PathBounds b = compute_bounds(cur_.dT, cur_.ddT, sdot, lim.velocity, lim.acceleration);

  // 3. Workspace level, kappa, lambda_v.
  const Vec3 position = cur_.p.pose.head<3>();
  const WorkspaceLevel level = map_ != nullptr ? map_->classify(position) : WorkspaceLevel::kRated;
  Mat6 J;
  kin_->twist_jacobian(cur_.p.pose, J);
  const double kappa = condition_number(J);
  const double lambda =
      config_.velocity_scaling == VelocityScaling::kNone ? 1.0 : regulation_->lambda_v(level, kappa);

  // 4. Reference.
  Reference ref{state_.s, 0.0};
  if (mode_ == Mode::kMove) {
    if (law_shift_ > 0) {
      const Reference base = cosine_law(law_shift_, law_duration_, 1.0);
      const Reference r = cosine_law(time_ - move_start_ + law_shift_, law_duration_, 1.0);
      const double scale = path_.s_end() / (1.0 - base.o);
      ref = r.o >= 1.0 ? Reference{path_.s_end(), 0.0} : Reference{(r.o - base.o) * scale, r.odot * scale};
    } else {
      ref = cosine_law(time_ - move_start_, law_duration_, path_.s_end());
    }
  } else if (mode_ == Mode::kStream) {
    ref = stream_reference();
  }

  // 5. Path acceleration.
  const double s_end = path_.s_end();
  const double v_scaled = lambda * b.V_plus;
  // The braking profile bounds the speed at the end of this period (where s will be), so that the
  // platform can always come to rest at the end of the known path within the bounds ahead.
  if (mode_ == Mode::kStream && (path_.s_end() != profile_.s_b() || path_.s_begin() > profile_.s_a())) {
    const double from = std::max(path_.s_begin(), state_.s);
    const int segments = static_cast<int>(std::ceil(s_end - from));
    profile_.build(path_, *kin_, from, s_end, config_.braking_margin, std::clamp(4 * segments + 1, 2, 65));
  }
  // The profile is a continuous-time braking curve (v^2 = 2 D r); braking in whole periods needs
  // v^2 / (2 D) + v Ts / 2 <= r, so it is lowered by that half-period term (D: the deceleration now).
  // It bounds sdot_k+1 at s_k+1 = s_k + (sdot_k + sdot_k+1) Ts / 2, which depends on the bound itself:
  // two fixed-point iterations from the guess sdot_k+1 = sdot_k.
  const double half = 0.5 * config_.braking_margin * std::max(0.0, -b.a_minus) * ts;
  auto profile_bound = [&](double v_next) {
    const double v = profile_.limit(state_.s + 0.5 * (sdot + v_next) * ts);
    return v >= kNoVelocityBound ? v : std::sqrt(half * half + v * v) - half;
  };
  double v_filter = std::min(v_scaled, profile_bound(sdot));
  v_filter = std::min(v_scaled, profile_bound(std::max(v_filter, 0.0)));
  v_filter = std::min(v_filter, profile_bound(std::max(v_filter, 0.0)));
  const double lv = b.feasible() ? 0.0 : least_violation_acceleration(cur_.dT, cur_.ddT, sdot);
  double a = 0;
  bool converted = false, guard_hit = false;
  if (mode_ == Mode::kMove || mode_ == Mode::kStream) {
    const FilterOutput f = filter_.step(state_, {ref.o, ref.odot, v_filter, b.a_minus, b.a_plus, lv});
    a = f.sddot;
    converted = f.converted;
  } else if (mode_ == Mode::kStopping) {
    // Brake as hard as the bounds allow, without reversing.
    a = b.feasible() ? std::clamp(-sdot / ts, b.a_minus, b.a_plus) : std::max(lv, -sdot / ts);
  }

  // Exact arrival: within two periods of the end, land on it at rest with the two-period deadbeat pair
  // (a0 now, a1 = -sdot/Ts - a0 next) when both fit the bounds: s_k+2 = s_end, sdot_k+2 = 0.
  if ((mode_ == Mode::kMove || mode_ == Mode::kStream) && b.feasible()) {
    const double r = s_end - state_.s;
    if (r >= 0 && r <= 2.0 * sdot * ts + std::max(0.0, b.a_plus) * ts * ts) {
      const double a0 = (r - 1.5 * sdot * ts) / (ts * ts);
      const double a1 = -sdot / ts - a0;
      if (a0 >= b.a_minus && a0 <= b.a_plus) {
        // a1 is applied next period near s_end: check it against the bounds there (at s_end the
        // current bounds can be meaningless, e.g. where a stream path starts with zero tangent).
        Eval end;
        evaluate(s_end, end);
        const PathBounds be = compute_bounds(end.dT, end.ddT, sdot + a0 * ts, lim.velocity, lim.acceleration);
        if (a1 >= be.a_minus && a1 <= be.a_plus) a = a0;
      }
    }
  }

  // 6. Integrate; keep s on the known path; keep the next leg velocities within their limit.
  FilterState next = filter_.integrate(state_, a);
  bool end_clamped = false, landed = false;
  if (next.s > s_end) {
    landed = true;
    // Landing: stopping within this period ends within rounding of s_end (not counted), or s would
    // really have passed the end of the known path (counted: the braking profile failed).
    end_clamped = state_.s + 0.5 * sdot * ts > s_end + 1e-12 * std::max(1.0, std::abs(s_end));
    next = {s_end, 0.0};
    a = -sdot / ts;  // what actually happens to the path velocity; reported honestly below
  } else if (next.s < path_.s_begin()) {
    next = {path_.s_begin(), 0.0};
    a = -sdot / ts;
  }
  Eval nxt;
  evaluate(next.s, nxt);
  for (int iter = 0; iter < 3; ++iter) {
    const double max_tangent = nxt.dT.cwiseAbs().maxCoeff();
    const double v_next = max_tangent > kZeroTangent ? lim.velocity / max_tangent * (1.0 - 1e-9) : kNoVelocityBound;
    if (next.sdot <= v_next) break;
    guard_hit = true;
    next.sdot = v_next;
    a = (next.sdot - sdot) / ts;
    next.s = std::min(state_.s + sdot * ts + 0.5 * a * ts * ts, s_end);
    evaluate(next.s, nxt);
  }
  if (!std::isfinite(next.s) || !std::isfinite(next.sdot) || !std::isfinite(a) || !finite(nxt.T) ||
      !finite(nxt.dT) || !finite(nxt.ddT)) {
    return fail_numerical(out);
  }

  // 7. The row for this cycle (state k).
  out.time = time_;
  out.o = ref.o;
  out.odot = std::clamp(ref.odot, 0.0, std::max(v_filter, 0.0));
  out.s = state_.s;
  out.sdot = sdot;
  out.sddot = a;
  out.s_end = s_end;
  out.bounds = b;
  out.v_scaled = v_scaled;
  out.v_filter = v_filter;
  out.lambda_v = lambda;
  out.kappa = kappa;
  out.level = level;
  out.pose = cur_.p.pose;
  out.lengths = cur_.T;
  out.velocities = cur_.dT * sdot;
  out.accelerations = leg_accelerations(cur_.dT, cur_.ddT, sdot, a);
  out.velocity_ratio = out.velocities.cwiseAbs().maxCoeff() / kin_->limits().velocity;
  out.acceleration_ratio = out.accelerations.cwiseAbs().maxCoeff() / kin_->limits().acceleration;
  // Infeasible: no path acceleration satisfies every leg now (a+ < a-), or the one that keeps the leg
  // velocities within their limit at the next sample, or that stops at the end of the path, lies
  // outside [a-, a+] (the velocity guard and the end of the path win).
  out.infeasible = (!b.feasible() || ((guard_hit || landed) && (a < b.a_minus || a > b.a_plus))) &&
                   (mode_ == Mode::kMove || mode_ == Mode::kStream || mode_ == Mode::kStopping);
  out.converted = converted;
  out.velocity_guarded = guard_hit;
  out.acceleration_violation = out.acceleration_ratio > 1.0 + config_.violation_tolerance;
  out.path_id = path_id_;
  out.target_id = mode_ == Mode::kMove ? move_.id : 0;
  ++counters_.cycles;
  if (out.infeasible) ++counters_.infeasible_cycles;
  if (converted) ++counters_.converted_cycles;
  if (guard_hit) ++counters_.velocity_guard_cycles;
  if (end_clamped) ++counters_.end_clamp_cycles;
  if (out.acceleration_violation) ++counters_.acceleration_violation_cycles;
  if (out.velocity_ratio > 1.0 + config_.violation_tolerance) ++counters_.velocity_violation_cycles;

  Status status = Status::kIdle;
  switch (mode_) {
    case Mode::kMove: status = Status::kMoving; break;
    case Mode::kStream:
      status = (sdot == 0.0 && state_.s >= s_end && !path_.stream_closed()) ? Status::kStreamWaiting
                                                                           : Status::kStreaming;
      break;
    case Mode::kStopping: status = Status::kStopping; break;
    case Mode::kFinished: status = Status::kFinished; break;
    default: status = Status::kIdle; break;
  }
  if (rejected_this_cycle_) status = Status::kTargetRejected;
  out.status = status;

  // 8. Advance.
  state_ = next;
  cur_ = nxt;
  time_ += ts;
  const bool arrived = std::abs(s_end - state_.s) <= 1e-9 && std::abs(state_.sdot) <= 1e-9;
  if (mode_ == Mode::kMove && arrived && ref.o >= s_end) {
    state_ = {s_end, 0.0};
    evaluate(s_end, cur_);
    mode_ = Mode::kFinished;
  } else if (mode_ == Mode::kStream) {
    if (arrived && path_.stream_closed()) {
      state_ = {s_end, 0.0};
      evaluate(s_end, cur_);
      mode_ = Mode::kFinished;
    } else {
      path_.discard_before(state_.s - 1.0);
    }
  } else if (mode_ == Mode::kStopping && state_.sdot <= 0.0) {
    state_.sdot = 0.0;
    mode_ = Mode::kIdle;
  }
  out.counters = counters_;
  last_good_ = out;
  return status;
}

}  // namespace stewart::planner
