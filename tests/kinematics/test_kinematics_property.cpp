// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Property tests on random feasible poses and paths (count and seed from the command line; ctest runs
// 10^5 cases): IK -> FK round trip from the previous cycle's pose and from the neutral pose, and the
// analytic T', T'' against central finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kinematics/paper_rig.hpp"
#include "stewart/kinematics/forward_kinematics.hpp"
#include "support/property_args.hpp"

namespace stewart {
namespace {

const Kinematics& kin() {
  static const Kinematics k(test::paper_rig().geometry);
  return k;
}

TEST(Property, InverseThenForwardKinematicsRoundTrip) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  ForwardKinematics fk(kin());
  int worst_cycle = 0, worst_cold = 0;
  double worst_error = 0;
  for (std::uint64_t n = 0; n < args.count; ++n) {
    const Pose truth = test::random_feasible_pose(rng, kin());
    LegVector l;
    kin().inverse(truth, l);
    // Previous cycle's pose: 2 ms earlier at up to 2.5 m/s and 5 rad/s (far beyond this rig's limits).
    Pose seed = truth;
    for (int k = 0; k < 3; ++k) seed[k] += 0.005 * test::unit(rng);
    for (int k = 3; k < 6; ++k) seed[k] += 0.01 * test::unit(rng);
    Pose out;
    ASSERT_EQ(fk.solve(l, seed, out), FkStatus::kConverged) << "seed " << args.seed << " case " << n;
    ASSERT_LE(fk.iterations(), 10);
    const double err = (out - truth).cwiseAbs().maxCoeff();
    ASSERT_LT(err, 1e-9) << "seed " << args.seed << " case " << n;
    worst_cycle = std::max(worst_cycle, fk.iterations());
    worst_error = std::max(worst_error, err);
    // Cold start from the neutral pose (anywhere in the sampled +-0.35 m / +-10 deg box).
    ASSERT_EQ(fk.solve(l, kin().geometry().neutral_pose, out), FkStatus::kConverged)
        << "seed " << args.seed << " case " << n;
    ASSERT_LT((out - truth).cwiseAbs().maxCoeff(), 1e-9) << "seed " << args.seed << " case " << n;
    worst_cold = std::max(worst_cold, fk.iterations());
  }
  RecordProperty("worst_iterations_previous_cycle", worst_cycle);
  RecordProperty("worst_iterations_neutral_seed", worst_cold);
  std::printf(
      "FK round trip, %llu cases: max iterations %d (previous-cycle seed), %d (neutral seed); max pose "
      "error %.2e\n",
      static_cast<unsigned long long>(args.count), worst_cycle, worst_cold, worst_error);
}

/// A smooth random path through a feasible pose: P(s) = P0 + a (s - s0) + b (s - s0)^2 + c sin(w (s - s0)).
struct Path {
  Pose P0;
  Vec6 a, b, c, w;
  double s0;
  Pose at(double s) const {
    const double t = s - s0;
    return P0 + a * t + b * t * t + (c.array() * (w.array() * t).sin()).matrix();
  }
  Vec6 d1(double s) const {
    const double t = s - s0;
    return a + 2 * b * t + (c.array() * w.array() * (w.array() * t).cos()).matrix();
  }
  Vec6 d2(double s) const {
    const double t = s - s0;
    return 2 * b - (c.array() * w.array().square() * (w.array() * t).sin()).matrix();
  }
};

double rel_error(const LegVector& analytic, const LegVector& numeric) {
  const double scale = std::max(analytic.cwiseAbs().maxCoeff(), 1e-3);
  return (analytic - numeric).cwiseAbs().maxCoeff() / scale;
}

TEST(Property, PathDerivativesMatchCentralDifferences) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed + 1);
  const std::uint64_t count = std::max<std::uint64_t>(args.count / 10, 100);
  double worst1 = 0, worst2 = 0, worst2b = 0;
  for (std::uint64_t n = 0; n < count; ++n) {
    Path path;
    path.P0 = test::random_feasible_pose(rng, kin());
    path.s0 = 0.5 * (1 + test::unit(rng));
    for (int k = 0; k < 6; ++k) {
      const double scale = k < 3 ? 0.5 : 0.3;  // [m] or [rad] over the path
      path.a[k] = scale * test::unit(rng);
      path.b[k] = scale * test::unit(rng);
      path.c[k] = 0.3 * scale * test::unit(rng);
      path.w[k] = 1 + 5 * std::abs(test::unit(rng));
    }
    const double s = path.s0;
    LegVector T, dT, ddT;
    kin().path_derivatives(path.at(s), path.d1(s), path.d2(s), T, dT, ddT);
    LegVector l;
    kin().inverse(path.at(s), l);
    ASSERT_LT((T - l).cwiseAbs().maxCoeff(), 1e-15);

    const double h = 1e-4;
    LegVector Tp, Tm, dTp, dTm, ddTp, ddTm;
    kin().path_derivatives(path.at(s + h), path.d1(s + h), path.d2(s + h), Tp, dTp, ddTp);
    kin().path_derivatives(path.at(s - h), path.d1(s - h), path.d2(s - h), Tm, dTm, ddTm);
    const double e1 = rel_error(dT, (Tp - Tm) / (2 * h));
    const double e2 = rel_error(ddT, (dTp - dTm) / (2 * h));         // T'' against d/ds of T'
    const double e2b = rel_error(ddT, (Tp - 2 * T + Tm) / (h * h));  // against the second difference of T
    ASSERT_LT(e1, 1e-6) << "seed " << args.seed << " case " << n;
    ASSERT_LT(e2, 1e-6) << "seed " << args.seed << " case " << n;
    ASSERT_LT(e2b, 1e-5) << "seed " << args.seed << " case " << n;  // h^2 truncation + roundoff 1e-16/h^2
    worst1 = std::max(worst1, e1);
    worst2 = std::max(worst2, e2);
    worst2b = std::max(worst2b, e2b);
  }
  std::printf(
      "T'/T'' vs central differences, %llu paths: max relative error T' %.2e, T'' %.2e (from T'), "
      "%.2e (second difference of T)\n",
      static_cast<unsigned long long>(count), worst1, worst2, worst2b);
}

}  // namespace
}  // namespace stewart

STEWART_PROPERTY_MAIN()
