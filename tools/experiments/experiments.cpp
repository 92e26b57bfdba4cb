// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The paper's two experiments (section 3), reproduced offline. Writes CSVs and a Markdown table into an
// output directory; plot_experiments.py turns them into PNGs (run_experiments.sh does both).
//
//   stewart-experiments single-axis OUT_DIR
//       Figure 3: a cosine-law reference, constant bounds except a- forced positive for 0.4 s while the
//       reference decelerates; the conventional filter (eq 43 on the raw bounds, no converter, no
//       velocity guard) against the improved one.
//   stewart-experiments platform RIG OUT_DIR
//       Figures 6-8, Table 1: the paper's rig, a straight pose-space path with translation and rotation
//       from the rated workspace into the outer (reduced-capability) region, eq 67 with T = 5 s; runs with
//       lambda_v = 1, with the paper's lambda_v (kappa0/kappac = 10/20) and with kappa thresholds taken
//       from the rig's kappa distribution (50th / 99th percentile over the total-orientation workspace).
//       The leg commands go through stewart::ServoModel; forward kinematics of the followed leg lengths
//       gives the contour and pose errors of eqs 68-69. The paper's lambda_v runs are repeated with
//       the jerk-limited planner (leg jerk limits 2, 5 and 20 m/s^3, docs/jerk.md), also as fast as
//       allowed, into platform_jerk.md: does limiting jerk lower the servo's tracking error?
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "plan_support.hpp"
#include "stewart/kinematics/forward_kinematics.hpp"
#include "stewart/planner/scaling_filter.hpp"
#include "stewart/planner/time_law.hpp"
#include "stewart/servo/servo_model.hpp"

namespace {

using namespace stewart;
constexpr double kDeg = std::numbers::pi / 180.0;

std::ofstream open_out(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  return f;
}

// ---- single axis ------------------------------------------------------------------------------

int single_axis(const std::string& dir) {
  constexpr double ts = 0.002, duration = 3.0, t_end = 4.0;
  constexpr double v_max = 1.0, a_plus = 0.8, a_low = -0.8, a_forced = 0.2, t0 = 1.8, t1 = 2.2;
  struct Run {
    planner::ScalingFilter filter;
    planner::FilterState st;
    int outside = 0;
    double worst_below = 0;  // most negative (sddot - a-) [1/s^2]
  };
  planner::FilterOptions conventional_opts;
  conventional_opts.convert = false;
  conventional_opts.velocity_guard = false;
  Run runs[2] = {{planner::ScalingFilter(ts, conventional_opts), {}, 0, 0},
                 {planner::ScalingFilter(ts, planner::FilterOptions{}), {}, 0, 0}};
  std::ofstream csv = open_out(dir + "/single_axis.csv");
  csv << "t,o,odot,v_max,a_minus,a_plus,s_conv,sdot_conv,sddot_conv,s_impr,sdot_impr,sddot_impr,converted_impr\n";
  for (int k = 0; k * ts <= t_end + 1e-9; ++k) {
    const double t = k * ts;
    const planner::Reference ref = planner::cosine_law(t, duration, 1.0);
    const double a_minus = (t >= t0 && t < t1) ? a_forced : a_low;
    const planner::FilterInput in{ref.o, ref.odot, v_max, a_minus, a_plus, 0.0};
    csv << fmt::format("{:.3f},{:.9g},{:.9g},{},{},{}", t, ref.o, ref.odot, v_max, a_minus, a_plus);
    bool converted = false;
    for (Run& r : runs) {
      const planner::FilterOutput out = r.filter.step(r.st, in);
      if (out.sddot < a_minus - 1e-12 || out.sddot > a_plus + 1e-12) ++r.outside;
      r.worst_below = std::min(r.worst_below, out.sddot - a_minus);
      csv << fmt::format(",{:.9g},{:.9g},{:.9g}", r.st.s, r.st.sdot, out.sddot);
      converted = out.converted;
      r.st = r.filter.integrate(r.st, out.sddot);
    }
    csv << fmt::format(",{}\n", converted ? 1 : 0);
  }
  std::ofstream md = open_out(dir + "/single_axis.md");
  md << "| filter | samples with sddot outside [a-, a+] | worst sddot - a- (1/s^2) |\n|---|---|---|\n";
  md << fmt::format("| conventional (eq 43 on raw bounds) | {} | {:.3f} |\n", runs[0].outside, runs[0].worst_below);
  md << fmt::format("| improved (converter + guard) | {} | {:.3f} |\n", runs[1].outside, runs[1].worst_below);
  std::cout << "single axis: a- = " << a_forced << " for t in [" << t0 << ", " << t1 << ") s\n";
  std::cout << fmt::format("  conventional: {} samples outside [a-, a+]; improved: {}\n\n", runs[0].outside,
                           runs[1].outside);
  return 0;
}

// ---- platform ---------------------------------------------------------------------------------

struct ErrorStats {
  double sum_p = 0, sum2_p = 0, sum_a = 0, sum2_a = 0;
  std::size_t n = 0;
  void add(double ep, double ea) {
    sum_p += ep, sum2_p += ep * ep, sum_a += ea, sum2_a += ea * ea, ++n;
  }
  double count() const { return static_cast<double>(n); }
  static double nan() { return std::numeric_limits<double>::quiet_NaN(); }
  double mean_p() const { return n ? sum_p / count() : nan(); }
  double std_p() const { return n ? std::sqrt(std::max(0.0, sum2_p / count() - mean_p() * mean_p())) : nan(); }
  double mean_a() const { return n ? sum_a / count() : nan(); }
  double std_a() const { return n ? std::sqrt(std::max(0.0, sum2_a / count() - mean_a() * mean_a())) : nan(); }
};

struct RunResult {
  std::string name;
  tools::PlanSummary summary;
  ErrorStats whole, boundary;
  std::size_t at_limit_cycles = 0;  // |lddot| within 0.1 % of the limit
  double min_lambda = 1;
  double worst_jerk = 0;  // max |jerk| of the commanded lengths by third differences [m/s^3]
  double max_e_p = 0;     // max e_p while moving [m]
  // What the drives do: max |acceleration| and |jerk| of the servo's actual lengths by second and third
  // differences (the acceleration is the drive current's proxy) [m/s^2, m/s^3].
  double servo_acceleration = 0, servo_jerk = 0;
};

constexpr double kNoJerkLimit = std::numeric_limits<double>::infinity();

/// `jerk` [m/s^3]: finite = the jerk-limited planner with that leg jerk limit (same map and
/// regulation: the map does not depend on the jerk limit); kNoJerkLimit = the second-order planner.
RunResult run_platform(const RigModel& rig, const VelocityRegulation& regulation,
                       planner::VelocityScaling scaling, const std::string& name, const Pose& start,
                       const Pose& target, double duration, const std::string& csv_path,
                       double jerk = kNoJerkLimit) {
  planner::PlannerConfig config = rig.planner_config;
  config.velocity_scaling = scaling;
  RigGeometry geometry = rig.kinematics.geometry();
  geometry.limits.jerk = jerk;
  config.jerk_limited_moves = std::isfinite(jerk);
  const Kinematics kinematics(geometry);
  RunResult res;
  res.name = name;
  std::array<ServoModel, kLegs> servo;
  ForwardKinematics fk(kinematics);
  Pose actual = start;
  LegVector l0;
  kinematics.inverse(start, l0);
  std::array<LegVector, 3> previous{l0, l0, l0};  // commanded lengths of the last three cycles
  std::array<LegVector, 3> followed{l0, l0, l0};  // the servo's actual lengths of the last three cycles
  for (std::size_t i = 0; i < kLegs; ++i) servo[i].reset(l0[i]);
  std::ofstream csv = open_out(csv_path);
  tools::write_csv_header(csv);  // the planner's columns, then the drives' in a second file
  std::ofstream follow = open_out(csv_path.substr(0, csv_path.size() - 4) + "_servo.csv");
  follow << "time,la1,la2,la3,la4,la5,la6,xa,ya,za,rolla_deg,pitcha_deg,yawa_deg,e_pos,e_att_deg,boundary\n";
  planner::Planner p(kinematics, &rig.map, regulation, config);
  p.reset(start);
  planner::PlannerOutput out;
  const auto checked = p.validate_move({target, duration, 1}, start);
  if (!checked.ok()) throw std::runtime_error("platform path rejected: " + checked.reason);
  p.submit(checked.value);
  for (int k = 0; k < 6000; ++k) {
    const planner::Status st = p.step(out);
    tools::write_csv_row(csv, out);
    res.summary.worst_velocity_ratio = std::max(res.summary.worst_velocity_ratio, out.velocity_ratio);
    res.summary.worst_acceleration_ratio = std::max(res.summary.worst_acceleration_ratio, out.acceleration_ratio);
    if (out.acceleration_ratio > 0.999) ++res.at_limit_cycles;
    res.min_lambda = std::min(res.min_lambda, out.lambda_v);
    if (k >= 3) {
      const LegVector j = (out.lengths - 3.0 * (previous[0] - previous[1]) - previous[2]) / std::pow(config.ts, 3);
      res.worst_jerk = std::max(res.worst_jerk, j.cwiseAbs().maxCoeff());
    }
    previous = {out.lengths, previous[0], previous[1]};
    // The drives follow the commanded lengths; FK of what they reach is the actual pose.
    LegVector la;
    for (std::size_t i = 0; i < kLegs; ++i) {
      servo[i].update(out.lengths[i], config.ts);
      la[i] = servo[i].state().position;
    }
    if (k >= 3) {
      const double ts2 = config.ts * config.ts;
      res.servo_acceleration =
          std::max(res.servo_acceleration, ((la - 2.0 * followed[0] + followed[1]) / ts2).cwiseAbs().maxCoeff());
      res.servo_jerk = std::max(
          res.servo_jerk, ((la - 3.0 * (followed[0] - followed[1]) - followed[2]) / (ts2 * config.ts)).cwiseAbs().maxCoeff());
    }
    followed = {la, followed[0], followed[1]};
    Pose fk_pose;
    if (fk.solve(la, actual, fk_pose) == FkStatus::kConverged) actual = fk_pose;
    const double ep = (actual.head<3>() - out.pose.head<3>()).norm();                // eq 68
    const double ea = (actual.tail<3>() - out.pose.tail<3>()).norm() / kDeg;         // eq 69 [deg]
    const bool boundary = out.level != WorkspaceLevel::kRated && out.level != WorkspaceLevel::kTotalOrientation;
    if (st == planner::Status::kMoving) {
      res.max_e_p = std::max(res.max_e_p, ep);
      res.whole.add(ep, ea);
      if (boundary) res.boundary.add(ep, ea);
    }
    follow << fmt::format("{:.3f}", out.time);
    for (std::size_t i = 0; i < kLegs; ++i) follow << fmt::format(",{:.9g}", la[i]);
    for (int i = 0; i < 6; ++i) follow << fmt::format(",{:.9g}", i < 3 ? actual[i] : actual[i] / kDeg);
    follow << fmt::format(",{:.6g},{:.6g},{}\n", ep, ea, boundary ? 1 : 0);
    if (st == planner::Status::kFinished && k > 100) break;
  }
  res.summary.counters = p.counters();
  res.summary.duration = out.time;
  return res;
}

/// The paper's lambda_v runs with the second-order planner and with jerk limits 20, 5, 2 m/s^3, for
/// T = 5 s, 2 s and as fast as allowed: servo tracking error (eqs 68-69) over the boundary region and
/// over the whole motion, into platform_jerk.md (CSVs platform_jerk<J>_T<T>.csv and _servo.csv).
void write_jerk_table(const RigModel& rig, const VelocityRegulation& regulation, const Pose& start,
                      const Pose& target, const std::string& dir) {
  std::ofstream md = open_out(dir + "/platform_jerk.md");
  md << fmt::format("Paper lambda_v (kappa0/kappac = 10/20), servo model omega_n = {} rad/s, zeta = {}; e_p and "
                    "e_theta of eqs 68-69 while the planner moves.\n\n",
                    ServoParams{}.natural_frequency, ServoParams{}.damping);
  md << "| T (s) | planner | arrival (s) | worst leg jerk (m/s^3) | boundary mean e_p (mm) | boundary std e_p (mm) | "
        "boundary mean e_theta (deg) | boundary std e_theta (deg) | boundary cycles | whole mean e_p (mm) | "
        "whole std e_p (mm) | max e_p (mm) | servo peak accel. (m/s^2) | servo peak jerk (m/s^3) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const double duration : {5.0, 2.0, 0.0}) {
    for (const double jerk : {kNoJerkLimit, 20.0, 5.0, 2.0}) {
      const std::string tag = std::isfinite(jerk) ? fmt::format("{:g}", jerk) : "inf";
      const RunResult r = run_platform(rig, regulation, planner::VelocityScaling::kPaper, tag, start, target, duration,
                                       fmt::format("{}/platform_jerk{}_T{:.0f}.csv", dir, tag, duration), jerk);
      md << fmt::format("| {} | {} | {:.3f} | {:.2f} | {:.3f} | {:.3f} | {:.4f} | {:.4f} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.1f} |\n",
                        duration > 0 ? fmt::format("{:.0f}", duration) : std::string("0 (as fast as allowed)"),
                        std::isfinite(jerk) ? fmt::format("J = {:g} m/s^3", jerk) : std::string("second order"),
                        r.summary.duration, r.worst_jerk, r.boundary.mean_p() * 1e3, r.boundary.std_p() * 1e3,
                        r.boundary.mean_a(), r.boundary.std_a(), r.boundary.n, r.whole.mean_p() * 1e3, r.whole.std_p() * 1e3,
                        r.max_e_p * 1e3, r.servo_acceleration, r.servo_jerk);
    }
  }
  md.close();
  std::cout << "\n" << std::ifstream(dir + "/platform_jerk.md").rdbuf();
}

int platform(const std::string& rig_file, const std::string& dir) {
  const RigModel rig = RigModel::load_file(rig_file);
  const WorkspaceStats& stats = rig.map.stats();
  // The path: from the rated region (centre, slightly low) up and out, with rotation, into the outer
  // region (reachable but not total-orientation).
  Pose start = rig.kinematics.geometry().neutral_pose, target = start;
  start << 0.0, 0.0, 1.50, 0.0, 0.0, 0.0;
  Vec6 direction;
  direction << 0.42, 0.30, 0.30, 6 * kDeg, -5 * kDeg, 8 * kDeg;
  // Go along the direction to 97 % of the farthest feasible pose: the end of the path lies in the
  // outer region, close to the stroke, where the bounds are tightest.
  planner::Planner probe(rig.kinematics, &rig.map, rig.regulation, rig.planner_config);
  double f_max = 0;
  for (double f = 0.01; f <= 3.0; f += 0.01) {
    if (!probe.validate_move({start + f * direction, 5.0, 0}, start).ok()) break;
    f_max = f;
  }
  if (f_max <= 0) throw std::runtime_error("no feasible platform path along the chosen direction");
  target = start + 0.97 * f_max * direction;
  std::cout << fmt::format("platform path: [{:.3f} {:.3f} {:.3f} m, {:.2f} {:.2f} {:.2f} deg] -> [{:.3f} {:.3f} {:.3f} m, "
                           "{:.2f} {:.2f} {:.2f} deg]\n",
                           start[0], start[1], start[2], start[3] / kDeg, start[4] / kDeg, start[5] / kDeg, target[0],
                           target[1], target[2], target[3] / kDeg, target[4] / kDeg, target[5] / kDeg);
  std::cout << fmt::format("platform path: start level {}, target level {}\n",
                           to_string(rig.map.classify(start.head<3>())),
                           to_string(rig.map.classify(target.head<3>())));

  RegulationConfig paper_cfg = rig.rig.regulation;
  paper_cfg.enabled = true;
  paper_cfg.kappa0_percentile.reset();
  paper_cfg.kappac_percentile.reset();
  paper_cfg.kappa0 = 10;
  paper_cfg.kappac = 20;
  const VelocityRegulation paper(paper_cfg, &stats);
  RegulationConfig derived_cfg = paper_cfg;
  derived_cfg.kappa0_percentile = 50;
  derived_cfg.kappac_percentile = 99;
  const VelocityRegulation derived(derived_cfg, &stats);

  std::vector<RunResult> runs;
  for (const double duration : {5.0, 2.0}) {
    const std::string suffix = fmt::format("_T{:.0f}", duration);
    runs.push_back(run_platform(rig, paper, planner::VelocityScaling::kNone,
                                fmt::format("T = {:.0f} s, lambda_v = 1", duration), start, target, duration,
                                dir + "/platform_none" + suffix + ".csv"));
    runs.push_back(run_platform(rig, paper, planner::VelocityScaling::kPaper,
                                fmt::format("T = {:.0f} s, paper lambda_v, kappa0/kappac = 10/20", duration), start,
                                target, duration, dir + "/platform_paper" + suffix + ".csv"));
    runs.push_back(run_platform(rig, derived, planner::VelocityScaling::kPaper,
                                fmt::format("T = {:.0f} s, paper lambda_v, kappa0/kappac = p50/p99 = {:.3f}/{:.3f}",
                                            duration, derived.kappa0(), derived.kappac()),
                                start, target, duration, dir + "/platform_derived" + suffix + ".csv"));
  }
  std::ofstream md = open_out(dir + "/platform.md");
  md << fmt::format("Rig kappa over the total-orientation workspace: min {:.3f}, p50 {:.3f}, p99 {:.3f}, max {:.3f} "
                    "({} samples).\n\n",
                    stats.kappa_percentile[0], kappa_percentile(stats, 50), kappa_percentile(stats, 99),
                    stats.kappa_percentile[9], stats.kappa_samples);
  md << "| run | duration (s) | min lambda_v | infeasible cycles | acc. violations | cycles at acc. limit | "
        "worst acc. ratio | worst vel. ratio |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    md << fmt::format("| {} | {:.3f} | {:.3f} | {} | {} | {} | {:.4f} | {:.4f} |\n", r.name, r.summary.duration,
                      r.min_lambda, r.summary.counters.infeasible_cycles, r.summary.counters.acceleration_violation_cycles,
                      r.at_limit_cycles, r.summary.worst_acceleration_ratio, r.summary.worst_velocity_ratio);
  }
  md << "\nTracking through the servo model (eqs 68-69), mean and std over the motion and over the boundary "
        "region (commanded pose outside the total-orientation workspace):\n\n";
  md << "| region | run | mean e_p (m) | std e_p (m) | mean e_theta (deg) | std e_theta (deg) | cycles |\n"
        "|---|---|---|---|---|---|---|\n";
  for (int region = 0; region < 2; ++region) {
    for (const auto& r : runs) {
      const ErrorStats& e = region == 0 ? r.whole : r.boundary;
      md << fmt::format("| {} | {} | {:.3e} | {:.3e} | {:.4f} | {:.4f} | {} |\n", region == 0 ? "entire path" : "boundary",
                        r.name, e.mean_p(), e.std_p(), e.mean_a(), e.std_a(), e.n);
    }
  }
  md.close();  // flushed before it is printed (an empty read would set cout's failbit)
  std::cout << std::ifstream(dir + "/platform.md").rdbuf();
  write_jerk_table(rig, paper, start, target, dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "single-axis" && argc == 3) return single_axis(argv[2]);
    if (mode == "platform" && argc == 4) return platform(argv[2], argv[3]);
    std::cerr << "usage: stewart-experiments single-axis OUT_DIR\n"
                 "       stewart-experiments platform RIG.yaml OUT_DIR\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "stewart-experiments: " << e.what() << "\n";
    return 1;
  }
}
