// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "plan_support.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace stewart::tools {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// [x, y, z, roll_deg, pitch_deg, yaw_deg] -> Pose (radians).
Pose pose_from_file(const std::vector<double>& v) {
  Pose p;
  for (int i = 0; i < 6; ++i) p[i] = i < 3 ? v[i] : v[i] * kDeg;
  return p;
}

TargetScript load_yaml_script(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  root.expect_only({"start", "moves", "stream", "stop_at", "end_stream_at", "duration"});
  TargetScript s;
  if (auto n = root.find("start")) s.start = pose_from_file(n->as_doubles(6));
  if (auto moves = root.find("moves")) {
    if (!moves->is_sequence()) throw moves->error("expected a list of moves");
    for (std::size_t i = 0; i < moves->size(); ++i) {
      const ConfigNode m = moves->at(i);
      m.expect_only({"at", "pose", "duration"});
      TargetScript::Move mv;
      mv.at = m.get_double_in("at", 0.0, 1e6, 0.0);
      mv.pose = pose_from_file(m.at("pose").as_doubles(6));
      mv.duration = m.get_double_in("duration", 0.0, 3600.0, 0.0);
      mv.line = m.line();
      s.moves.push_back(mv);
    }
  }
  if (auto stream = root.find("stream")) {
    if (!stream->is_sequence()) throw stream->error("expected a list of [t, x, y, z, roll, pitch, yaw]");
    for (std::size_t i = 0; i < stream->size(); ++i) {
      const ConfigNode e = stream->at(i);
      const std::vector<double> v = e.as_doubles(7);
      s.stream.push_back({v[0], pose_from_file({v.begin() + 1, v.end()})});
      s.stream_lines.push_back(e.line());
    }
  }
  if (root.has("stop_at")) s.stop_at = root.get_double_in("stop_at", 0.0, 1e6);
  if (root.has("end_stream_at")) s.end_stream_at = root.get_double_in("end_stream_at", 0.0, 1e6);
  if (root.has("duration")) s.max_time = root.get_positive("duration");
  return s;
}

TargetScript load_csv_script(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, "", "cannot open target file");
  TargetScript s;
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& msg) { return ConfigError(path, number, "", msg); };
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    auto num = [&](std::size_t i) {
      if (i >= f.size()) throw fail(fmt::format("'{}' needs at least {} fields", f[0], i + 1));
      try {
        std::size_t used = 0;
        const double v = std::stod(f[i], &used);
        if (!std::isfinite(v)) throw std::invalid_argument("not finite");
        return v;
      } catch (const std::exception&) {
        throw fail(fmt::format("field {} ('{}') is not a finite number", i + 1, f[i]));
      }
    };
    auto pose_at = [&](std::size_t i) {
      return pose_from_file({num(i), num(i + 1), num(i + 2), num(i + 3), num(i + 4), num(i + 5)});
    };
    const std::string kind = f.empty() ? "" : f[0];
    if (kind == "move") {  // move,at,x,y,z,roll,pitch,yaw[,duration]
      TargetScript::Move m{num(1), pose_at(2), f.size() > 8 ? num(8) : 0.0, number};
      if (m.at < 0 || m.duration < 0) throw fail("time and duration must be >= 0");
      s.moves.push_back(m);
    } else if (kind == "sample") {  // sample,t,x,y,z,roll,pitch,yaw
      s.stream.push_back({num(1), pose_at(2)});
      s.stream_lines.push_back(number);
    } else if (kind == "start") {  // start,x,y,z,roll,pitch,yaw
      s.start = pose_at(1);
    } else if (kind == "stop") {
      s.stop_at = num(1);
    } else if (kind == "end_stream") {
      s.end_stream_at = num(1);
    } else if (kind == "duration") {
      s.max_time = num(1);
    } else {
      throw fail(fmt::format("unknown record '{}' (expected move, sample, start, stop, end_stream, duration)", kind));
    }
  }
  return s;
}

}  // namespace

TargetScript load_target_script(const std::string& path) {
  TargetScript s = ends_with(path, ".yaml") || ends_with(path, ".yml") ? load_yaml_script(path) : load_csv_script(path);
  std::stable_sort(s.moves.begin(), s.moves.end(), [](const auto& a, const auto& b) { return a.at < b.at; });
  for (std::size_t i = 1; i < s.stream.size(); ++i) {
    if (!(s.stream[i].time > s.stream[i - 1].time)) {
      throw ConfigError(path, s.stream_lines[i], "", "stream sample times must increase");
    }
  }
  return s;
}

PlanSummary run_script(const RigModel& rig, const planner::PlannerConfig& config, const TargetScript& script,
                       const std::function<void(const planner::PlannerOutput&)>& row) {
  using planner::Status;
  planner::Planner p(rig.kinematics, &rig.map, rig.regulation, config);
  PlanSummary sum;
  const Pose start = script.start.value_or(rig.kinematics.geometry().neutral_pose);
  if (!p.reset(start)) throw std::runtime_error("the start pose is outside the stroke");
  double last_event = 0;
  for (const auto& m : script.moves) last_event = std::max(last_event, m.at);
  if (!script.stream.empty()) last_event = std::max(last_event, script.stream.back().time);
  if (script.end_stream_at) last_event = std::max(last_event, *script.end_stream_at);
  const double max_time = script.max_time.value_or(last_event + 120.0);
  std::size_t next_move = 0, next_sample = 0;
  bool stopped = false, stream_ended = false;
  planner::PlannerOutput out;
  out.pose = start;
  const LegLimits& lim = rig.kinematics.limits();
  for (double t = 0; t <= max_time + 1e-9; t = static_cast<double>(sum.cycles) * config.ts) {
    while (next_move < script.moves.size() && script.moves[next_move].at <= t + 1e-9) {
      const auto& m = script.moves[next_move++];
      const auto checked = p.validate_move({m.pose, m.duration, static_cast<std::uint64_t>(m.line)}, out.pose);
      if (checked.ok()) {
        p.submit(checked.value);
      } else {
        sum.rejected.push_back(fmt::format("line {}: {}", m.line, checked.reason));
      }
    }
    while (next_sample < script.stream.size() && script.stream[next_sample].time <= t + 1e-9) {
      const auto checked = p.validate_sample(script.stream[next_sample], config.stream_mode);
      const planner::SampleResult result = checked.ok() ? p.push_sample(checked.value) : planner::SampleResult::kInvalid;
      if (result != planner::SampleResult::kAccepted) {
        sum.rejected.push_back(fmt::format("line {}: {}", script.stream_lines[next_sample],
                                           checked.ok() ? fmt::format("sample refused by the planner ({})",
                                                                      planner::to_string(result))
                                                        : checked.reason));
      }
      ++next_sample;
    }
    if (!stream_ended && script.end_stream_at && *script.end_stream_at <= t + 1e-9) {
      p.end_stream();
      stream_ended = true;
    }
    if (!stopped && script.stop_at && *script.stop_at <= t + 1e-9) {
      p.request_stop();
      stopped = true;
    }
    const Status st = p.step(out);
    ++sum.cycles;
    if (st == Status::kNumericalError) {
      sum.numerical_error = true;
      break;
    }
    if (row) row(out);
    if (st == Status::kStreaming || st == Status::kStreamWaiting) {
      sum.lag_time.push_back(out.lag_time);
      sum.lag_distance.push_back(out.lag_distance);
    }
    sum.worst_velocity_ratio = std::max(sum.worst_velocity_ratio, out.velocity_ratio);
    sum.worst_acceleration_ratio = std::max(sum.worst_acceleration_ratio, out.acceleration_ratio);
    // (the third difference of the first rows reaches back before the start, where the lengths are held)
    sum.worst_jerk = std::max(sum.worst_jerk, out.jerks.cwiseAbs().maxCoeff());
    sum.worst_jerk_ratio = std::max(sum.worst_jerk_ratio, out.jerk_ratio);
    sum.min_stroke_margin = std::min({sum.min_stroke_margin, out.lengths.minCoeff() - lim.stroke_min,
                                      lim.stroke_max - out.lengths.maxCoeff()});
    const bool events_done = next_move >= script.moves.size() && next_sample >= script.stream.size() &&
                             (!script.end_stream_at || stream_ended);
    if (events_done && (st == Status::kFinished || st == Status::kIdle || st == Status::kStreamWaiting) &&
        t >= last_event) {
      if (sum.finished_at < 0) sum.finished_at = out.time;
      if (!script.max_time) break;  // nothing more will happen
    }
  }
  sum.duration = out.time;
  sum.counters = p.counters();
  sum.stream_mode = config.stream_mode;
  return sum;
}

void write_csv_header(std::ostream& out) {
  out << "time,o,s,sdot,sddot,v_plus,va_plus,V_plus,v_scaled,v_filter,lambda_v,a_minus,a_plus,kappa,level,"
         "x,y,z,roll_deg,pitch_deg,yaw_deg";
  for (const char* q : {"l", "ld", "ldd", "lddd", "model_ld", "model_ldd"}) {
    for (int i = 1; i <= 6; ++i) out << ',' << q << i;
  }
  out << ",infeasible,converted,velocity_guarded,length_guarded,acceleration_violation,lag_time,lag_distance,status\n";
}

void write_csv_row(std::ostream& out, const planner::PlannerOutput& r) {
  out << fmt::format("{:.3f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{:.9g},{:.9g},{:.6g},{}",
                     r.time, r.o, r.s, r.sdot, r.sddot, r.bounds.v_plus, r.bounds.va_plus, r.bounds.V_plus,
                     r.v_scaled, r.v_filter, r.lambda_v, r.bounds.a_minus, r.bounds.a_plus, r.kappa,
                     static_cast<int>(r.level));
  for (int i = 0; i < 6; ++i) out << fmt::format(",{:.9g}", i < 3 ? r.pose[i] : r.pose[i] / kDeg);
  // The commanded lengths exactly (17 digits, the double's round trip): at 9 digits (10 nm) their third
  // difference over 2 ms moved in steps of 1.25 m/s^3, too coarse to judge a jerk limit from the file.
  for (int i = 0; i < 6; ++i) out << fmt::format(",{:.17g}", r.lengths[i]);
  for (const LegVector* v : {&r.velocities, &r.accelerations, &r.jerks, &r.path_velocities, &r.path_accelerations}) {
    for (int i = 0; i < 6; ++i) out << fmt::format(",{:.9g}", (*v)[i]);
  }
  out << fmt::format(",{},{},{},{},{},{:.6g},{:.6g},{}\n", r.infeasible ? 1 : 0, r.converted ? 1 : 0,
                     r.velocity_guarded ? 1 : 0, r.length_guarded ? 1 : 0, r.acceleration_violation ? 1 : 0,
                     r.lag_time, r.lag_distance, planner::to_string(r.status));
}

void print_summary(std::ostream& out, const RigModel& rig, const PlanSummary& s) {
  const planner::PlannerCounters& k = s.counters;
  const LegLimits& lim = rig.kinematics.limits();
  out << fmt::format("duration            {:.3f} s ({} cycles of {} ms)\n", s.duration, s.cycles,
                     rig.planner_config.ts * 1e3);
  if (s.finished_at >= 0) out << fmt::format("finished at         {:.3f} s\n", s.finished_at);
  out << fmt::format("moves               {} adopted, {} retargets, {} deferred (stopped first), {} rejected at adoption\n",
                     k.moves, k.retargets, k.deferred_moves, k.rejected_moves);
  out << fmt::format("stream samples      {} used, {} refused ({} too far behind, {} buffer full), {} dropped, "
                     "{} clipped ({} mode)\n",
                     k.stream_samples, k.rejected_samples, k.refused_lag, k.refused_buffer_full, k.dropped_samples,
                     k.clipped_samples, planner::to_string(s.stream_mode));
  if (!s.lag_time.empty()) {
    auto pct = [](std::vector<double> v, double q) {
      std::sort(v.begin(), v.end());
      return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
    };
    out << fmt::format("lag                 time p50 {:.3f} p99 {:.3f} max {:.3f} s; distance to the newest sample p50 "
                       "{:.4f} p99 {:.4f} max {:.4f} m ({} streaming cycles)\n",
                       pct(s.lag_time, 0.5), pct(s.lag_time, 0.99), pct(s.lag_time, 1.0), pct(s.lag_distance, 0.5),
                       pct(s.lag_distance, 0.99), pct(s.lag_distance, 1.0), s.lag_time.size());
  }
  out << fmt::format("velocity            worst |v| / limit = {:.4f} (limit {} m/s; finite differences of the commanded "
                     "lengths), {} cycles above\n",
                     s.worst_velocity_ratio, lim.velocity, k.velocity_violation_cycles);
  out << fmt::format("acceleration        worst |a| / limit = {:.4f} (limit {} m/s^2; finite differences of the "
                     "commanded lengths), {} cycles above, {} infeasible cycles\n",
                     s.worst_acceleration_ratio, lim.acceleration, k.acceleration_violation_cycles,
                     k.infeasible_cycles);
  if (std::isfinite(lim.jerk)) {
    out << fmt::format("jerk                worst |j| / limit = {:.4f} (limit {} m/s^3; finite differences of the "
                       "commanded lengths), {} cycles above, {} with empty jerk bounds\n",
                       s.worst_jerk_ratio, lim.jerk, k.jerk_violation_cycles, k.empty_jerk_bounds_cycles);
  } else {
    out << fmt::format("jerk                worst |j| = {:.4g} m/s^3 (no jerk limit; finite differences of the "
                       "commanded lengths)\n",
                       s.worst_jerk);
  }
  out << fmt::format("converter           {} cycles with same-signed bounds, {} velocity-guarded cycles, "
                     "{} length-guarded cycles, {} end clamps\n",
                     k.converted_cycles, k.velocity_guard_cycles, k.length_guard_cycles, k.end_clamp_cycles);
  out << fmt::format("stroke margin       {:.4f} m (closest approach to a stroke end)\n", s.min_stroke_margin);
  for (const auto& r : s.rejected) out << "rejected            " << r << "\n";
  if (s.numerical_error) out << "NUMERICAL ERROR: the planner stopped on a non-finite value\n";
}

}  // namespace stewart::tools
