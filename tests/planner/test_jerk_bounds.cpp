// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Jerk bounds on the path parameter: T''' against finite differences of the leg lengths on the paper
// rig, and the bounds against their definition (a state at a bound commands l''' = +-J on its leg).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "kinematics/paper_rig.hpp"
#include "stewart/planner/bounds.hpp"
#include "stewart/planner/jerk_bounds.hpp"
#include "stewart/planner/jerk_filter.hpp"
#include "support/allocation_counter.hpp"
#include "support/property_args.hpp"

namespace stewart::planner {
namespace {

LegVector lengths_at(const LocalPath& path, const Kinematics& kin, double s) {
  PathPoint p;
  path.eval(s, p);
  LegVector l;
  kin.inverse(p.pose, l);
  return l;
}

LegVector second_derivative_at(const LocalPath& path, const Kinematics& kin, double s) {
  PathPoint p;
  path.eval(s, p);
  LegVector T, dT, ddT;
  kin.path_derivatives(p.pose, p.d1, p.d2, T, dT, ddT);
  return ddT;
}

// T''' from central differences of the analytic T'' (and the one-sided difference the braking
// profile's nodes use, path_third_derivative_from, to its first-order tolerance) against a five-point
// difference of T itself (independent: only inverse kinematics), on random cubic Hermite paths of the
// paper's rig.
TEST(JerkBounds, ThirdDerivativeMatchesFiniteDifferencesOfTheLegLengths) {
  const Kinematics kin(test::paper_rig().geometry);
  std::mt19937_64 rng(test::property_args().seed);
  double worst = 0;
  for (int n = 0; n < 50; ++n) {
    const Pose p0 = test::random_feasible_pose(rng, kin), p1 = test::random_feasible_pose(rng, kin);
    Vec6 m0, m1;
    for (int i = 0; i < 6; ++i) m0[i] = 0.3 * test::unit(rng), m1[i] = 0.3 * test::unit(rng);
    LocalPath path;
    path.set_hermite(p0, m0, p1, m1);
    for (double s : {0.0, 0.1, 0.37, 0.5, 0.81, 0.999, 1.0}) {
      const LegVector dddT = path_third_derivative(path, kin, s);
      // Five-point third difference of T with h = 2e-3 (truncation h^2 T^(5) / 4, round-off
      // ~ 1e-16 * 2 m / h^3 = 2.5e-8); one-sided near the ends of [0, 1].
      const double h = 2e-3;
      const double c = std::clamp(s, 2 * h, 1 - 2 * h);
      const LegVector fd = (lengths_at(path, kin, c + 2 * h) - 2 * lengths_at(path, kin, c + h) +
                            2 * lengths_at(path, kin, c - h) - lengths_at(path, kin, c - 2 * h)) /
                           (2 * h * h * h);
      const LegVector fd_c = path_third_derivative(path, kin, c);
      const double err = (fd_c - fd).cwiseAbs().maxCoeff();
      const double scale = 1 + fd.cwiseAbs().maxCoeff();
      worst = std::max(worst, err / scale);
      ASSERT_LT(err, 1e-4 * scale) << "case " << n << " s " << c << "\nT''' " << fd_c.transpose() << "\nFD   " << fd.transpose();
      const LegVector from_c = path_third_derivative_from(path, kin, c, second_derivative_at(path, kin, c));
      ASSERT_LT((from_c - fd).cwiseAbs().maxCoeff(), 1e-3 * scale) << "case " << n << " one-sided s " << c;
      if (s == 0.0 || s == 1.0) {
        // At the ends T''' is one-sided: against the second-order one-sided difference of T,
        // (-5 T0 + 18 T1 - 24 T2 + 14 T3 - 3 T4) / (2 g^3) stepping into the path, Richardson-
        // extrapolated from g = 1e-3 and 5e-4 (its own error falls as g^2 until round-off, ~1e-5 here).
        const auto one_sided_at = [&](double g) {
          return LegVector((-5 * lengths_at(path, kin, s) + 18 * lengths_at(path, kin, s + g) -
                            24 * lengths_at(path, kin, s + 2 * g) + 14 * lengths_at(path, kin, s + 3 * g) -
                            3 * lengths_at(path, kin, s + 4 * g)) /
                           (2 * g * g * g));
        };
        const double g = s == 0.0 ? 1e-3 : -1e-3;
        const LegVector one_sided = (4 * one_sided_at(g / 2) - one_sided_at(g)) / 3;
        const double end_err = (dddT - one_sided).cwiseAbs().maxCoeff();
        worst = std::max(worst, end_err / scale);
        ASSERT_LT(end_err, 1e-4 * scale) << "case " << n << " end s " << s;
        const LegVector from = path_third_derivative_from(path, kin, s, second_derivative_at(path, kin, s));
        ASSERT_LT((from - one_sided).cwiseAbs().maxCoeff(), 1e-3 * scale) << "case " << n << " one-sided end s " << s;
      }
    }
  }
  std::printf("T''' against finite differences of T: worst relative difference %.2e\n", worst);
}

TEST(JerkBounds, AStraightLineOfPureTranslationHasTheAnalyticThirdDerivative) {
  // For a line p(s) = p0 + s d without rotation, l = |q0 + s d|: l' = u.d, l'' = (|d|^2 - l'^2) / l,
  // l''' = -3 l' l'' / l.
  const Kinematics kin(test::paper_rig().geometry);
  const Pose from = test::paper_rig().geometry.neutral_pose;
  Pose to = from;
  to[0] += 0.2, to[2] += 0.1;
  LocalPath path;
  path.set_line(from, to);
  const Vec3 d = (to - from).head<3>();
  for (double s : {0.0, 0.25, 0.5, 1.0}) {
    const LegVector dddT = path_third_derivative(path, kin, s);
    PathPoint p;
    path.eval(s, p);
    const Mat3 R = rotation_matrix(p.pose);
    for (std::size_t i = 0; i < kLegs; ++i) {
      const Vec3 q = p.pose.head<3>() + R * kin.geometry().platform_joints[i] - kin.geometry().base_joints[i];
      const double l = q.norm(), ud = q.dot(d) / l;
      const double l2 = (d.squaredNorm() - ud * ud) / l;
      EXPECT_NEAR(dddT[i], -3 * ud * l2 / l, 1e-9) << "leg " << i << " s " << s;
    }
  }
}

// A state exactly at a bound commands l''' = +-J on the leg that sets it; beyond it, that leg exceeds J;
// in between, no leg does.
TEST(JerkBounds, AStateAtABoundCommandsTheLimitOnItsLeg) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double J = 5.0;
  int feasible = 0, infeasible = 0;
  for (std::uint64_t n = 0; n < args.count; ++n) {
    LegVector dT, ddT, dddT;
    for (int i = 0; i < 6; ++i) dT[i] = 0.5 * U(rng), ddT[i] = 0.5 * U(rng), dddT[i] = 2.0 * U(rng);
    const double sdot = 1.0 + U(rng), sddot = 3.0 * U(rng);
    const JerkBounds b = compute_jerk_bounds(dT, ddT, dddT, sdot, sddot, J);
    if (!b.feasible()) {
      ++infeasible;
      // No jerk keeps every leg within J; the least-violation jerk is the best on a fine grid.
      const double best = jerk_ratio(dT, ddT, dddT, sdot, sddot, least_violation_jerk(dT, ddT, dddT, sdot, sddot), J);
      ASSERT_GT(best, 1.0 - 1e-12);
      for (int g = -200; g <= 200; ++g) {
        const double j = (b.j_plus + b.j_minus) / 2 + g * 0.01 * (std::abs(b.j_plus) + std::abs(b.j_minus) + 1);
        ASSERT_LE(best, jerk_ratio(dT, ddT, dddT, sdot, sddot, j, J) + 1e-12);
      }
      continue;
    }
    ++feasible;
    const double range = b.j_plus - b.j_minus;
    for (double j : {b.j_plus, b.j_minus}) {
      const LegVector l3 = leg_jerks(dT, ddT, dddT, sdot, sddot, j);
      ASSERT_NEAR(l3.cwiseAbs().maxCoeff(), J, 1e-9 * J) << "case " << n;
    }
    EXPECT_GT(jerk_ratio(dT, ddT, dddT, sdot, sddot, b.j_plus + 1e-6 * (1 + range), J), 1.0);
    EXPECT_GT(jerk_ratio(dT, ddT, dddT, sdot, sddot, b.j_minus - 1e-6 * (1 + range), J), 1.0);
    for (double f : {0.01, 0.3, 0.5, 0.99}) {
      EXPECT_LE(jerk_ratio(dT, ddT, dddT, sdot, sddot, b.j_minus + f * range, J), 1.0 + 1e-12);
    }
  }
  EXPECT_GT(feasible, 0);
  EXPECT_GT(infeasible, 0);
  // No jerk limit: no bound.
  const LegVector one = LegVector::Ones();
  const JerkBounds none = compute_jerk_bounds(one, one, one, 1.0, 1.0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(none.j_plus, kNoJerkBound);
  EXPECT_EQ(none.j_minus, -kNoJerkBound);
}

// RT path: one filter step, the jerk bounds and T''' allocate nothing.
TEST(JerkFilter, StepAndBoundsAllocateNothing) {
  constexpr double kTs = 0.002;
  JerkFilter f(kTs);
  JerkFilterState x;
  const Kinematics kin(test::paper_rig().geometry);
  LocalPath path;
  Pose to = kin.geometry().neutral_pose;
  to[2] += 0.1, to[3] += 0.05;
  path.set_line(kin.geometry().neutral_pose, to);
  std::size_t allocations = 0;
  volatile double sink = 0;
  for (int k = 0; k < 1000; ++k) {
    test::AllocationGuard guard;
    const JerkFilterOutput out = f.step(x, JerkFilterInput{1.0, 1.0, 1.0, -2.0, 2.0, -10.0, 10.0, 0.0});
    x = out.next;
    const LegVector dddT = path_third_derivative(path, kin, 0.5);
    const JerkBounds b = compute_jerk_bounds(dddT, dddT, dddT, 1.0, 1.0, 5.0);
    sink = sink + b.j_plus + least_violation_jerk(dddT, dddT, dddT, 1.0, 1.0);
    allocations += guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  (void)sink;
}

// The components together on the paper's rig (a preview of the planner integration): straight moves
// between random feasible poses, "as fast as allowed", with the bounds of each cycle from T', T'',
// T''' at the current state (v+ and the curvature bound, a-, a+, j-, j+; braking margin 0.85), the
// filter, and the commanded leg lengths T(s_k) judged by finite differences against the leg limits.
// A measurement, not yet a property that holds: the bounds change along the path (a falling speed
// cap cannot be followed at once with a jerk limit), which is the planner integration's work (see
// docs/jerk.md). Run it with --gtest_also_run_disabled_tests; it prints the worst ratios.
TEST(JerkOnThePaperRig, DISABLED_StraightMovesJudgedOnTheCommandedLegLengths) {
  const auto& args = test::property_args();
  const Kinematics kin(test::paper_rig().geometry);
  const LegLimits lim = kin.limits();
  const double J = 5.0, ts = 0.002;
  JerkFilter f(ts, JerkFilterOptions{0.85});
  std::mt19937_64 rng(args.seed + 11);
  double worst_v = 0, worst_a = 0, worst_j = 0, worst_t = 0;
  int flagged = 0, overshoots = 0;
  int flags[5] = {};
  double worst_over = 0;
  const std::uint64_t cases = std::max<std::uint64_t>(1, args.count / 20);
  for (std::uint64_t n = 0; n < cases; ++n) {
    const Pose from = test::random_feasible_pose(rng, kin), to = test::random_feasible_pose(rng, kin);
    LocalPath path;
    path.set_line(from, to);
    JerkFilterState x;
    std::vector<LegVector> l;
    PathPoint p;
    LegVector T, dT, ddT;
    path.eval(0.0, p);
    kin.path_derivatives(p.pose, p.d1, p.d2, T, dT, ddT);
    l.push_back(T);
    int k = 0;
    for (; k < 20000 && !(x.s == 1.0 && x.sdot == 0.0 && x.sddot == 0.0); ++k) {
      path.eval(x.s, p);
      kin.path_derivatives(p.pose, p.d1, p.d2, T, dT, ddT);
      const LegVector dddT = path_third_derivative(path, kin, x.s);
      const PathBounds b = compute_bounds(dT, ddT, x.sdot, lim.velocity, lim.acceleration);
      const JerkBounds jb = compute_jerk_bounds(dT, ddT, dddT, x.sdot, x.sddot, J);
      const JerkFilterOutput out =
          f.step(x, JerkFilterInput{1.0, 1.0, planned_speed_bound(b), b.a_minus, b.a_plus, jb.j_minus, jb.j_plus,
                                    least_violation_jerk(dT, ddT, dddT, x.sdot, x.sddot)});
      flagged += out.past_end || out.acceleration_outside || out.speed_outside || out.speed_floor || out.jerk_infeasible;
      flags[0] += out.past_end, flags[1] += out.acceleration_outside, flags[2] += out.speed_outside;
      flags[3] += out.speed_floor, flags[4] += out.jerk_infeasible;
      x = out.next;
      path.eval(x.s, p);
      kin.path_derivatives(p.pose, p.d1, p.d2, T, dT, ddT);
      l.push_back(T);
    }
    worst_over = std::max(worst_over, x.s - 1.0);
    if (x.s > 1.0) ++overshoots;
    worst_t = std::max(worst_t, k * ts);
    for (std::size_t i = 1; i < l.size(); ++i) {
      worst_v = std::max(worst_v, ((l[i] - l[i - 1]) / ts).cwiseAbs().maxCoeff() / lim.velocity);
      if (i + 1 < l.size()) {
        worst_a = std::max(worst_a, ((l[i + 1] - 2 * l[i] + l[i - 1]) / (ts * ts)).cwiseAbs().maxCoeff() / lim.acceleration);
      }
      if (i + 1 < l.size() && i >= 2) {
        worst_j = std::max(worst_j, ((l[i + 1] - 3 * l[i] + 3 * l[i - 1] - l[i - 2]) / (ts * ts * ts)).cwiseAbs().maxCoeff() / J);
      }
    }
  }
  std::printf("paper rig, %llu straight moves, J = %g m/s^3: worst commanded leg velocity %.4f, acceleration %.4f, "
              "jerk %.4f of the limits; %d flagged cycles (past end %d, acceleration %d, speed %d, floor %d, jerk %d); "
              "%d moves end past the path end, worst by %.2e; longest move %.3f s\n",
              static_cast<unsigned long long>(cases), J, worst_v, worst_a, worst_j, flagged, flags[0], flags[1], flags[2],
              flags[3], flags[4], overshoots, worst_over, worst_t);
}

}  // namespace
}  // namespace stewart::planner
