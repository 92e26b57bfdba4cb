// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Local paths: derivatives against finite differences, end conditions, C2 joins of the stream spline.
#include <gtest/gtest.h>

#include <random>

#include "stewart/planner/path.hpp"

namespace stewart::planner {
namespace {

Pose random_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Pose p;
  for (int i = 0; i < 6; ++i) p[i] = u(rng);
  p[2] += 1.6;
  return p;
}

void expect_derivatives_match(const LocalPath& path, double s, const char* what) {
  const double h = 1e-6;
  PathPoint a, b, c;
  path.eval(s - h, a);
  path.eval(s, b);
  path.eval(s + h, c);
  EXPECT_LT(((c.pose - a.pose) / (2 * h) - b.d1).cwiseAbs().maxCoeff(), 1e-6) << what << " P' at s=" << s;
  EXPECT_LT(((c.d1 - a.d1) / (2 * h) - b.d2).cwiseAbs().maxCoeff(), 1e-5) << what << " P'' at s=" << s;
}

TEST(LocalPath, LineAndHermiteDerivativesAndEnds) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Pose p0 = random_pose(rng), p1 = random_pose(rng);
    const Vec6 m0 = random_pose(rng), m1 = random_pose(rng);
    LocalPath line, herm;
    line.set_line(p0, p1);
    herm.set_hermite(p0, m0, p1, m1);
    for (double s : {0.1, 0.37, 0.5, 0.9}) {
      expect_derivatives_match(line, s, "line");
      expect_derivatives_match(herm, s, "hermite");
    }
    PathPoint e;
    herm.eval(0, e);
    EXPECT_LT((e.pose - p0).norm(), 1e-12);
    EXPECT_LT((e.d1 - m0).norm(), 1e-12);
    herm.eval(1, e);
    EXPECT_LT((e.pose - p1).norm(), 1e-12);
    EXPECT_LT((e.d1 - m1).norm(), 1e-12);
    line.eval(2.0, e);  // clamped to the end
    EXPECT_LT((e.pose - p1).norm(), 1e-12);
  }
}

// The quintic Hermite of a jerk-limited blend: derivatives against finite differences inside, and
// P, P', P'' equal to the given values at both ends.
TEST(LocalPath, QuinticMatchesPositionTangentAndCurvatureAtBothEnds) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 200; ++i) {
    const Pose p0 = random_pose(rng), p1 = random_pose(rng);
    const Vec6 m0 = random_pose(rng), m1 = random_pose(rng), c0 = random_pose(rng), c1 = random_pose(rng);
    LocalPath q;
    q.set_quintic(p0, m0, c0, p1, m1, c1);
    EXPECT_EQ(q.kind(), LocalPath::Kind::kQuintic);
    EXPECT_EQ(q.s_end(), 1.0);
    for (double s : {0.1, 0.37, 0.5, 0.9}) expect_derivatives_match(q, s, "quintic");
    PathPoint e;
    q.eval(0, e);
    EXPECT_LT((e.pose - p0).norm(), 1e-12);
    EXPECT_LT((e.d1 - m0).norm(), 1e-12);
    EXPECT_LT((e.d2 - c0).norm(), 1e-12);
    q.eval(1, e);
    EXPECT_LT((e.pose - p1).norm(), 1e-11);
    EXPECT_LT((e.d1 - m1).norm(), 1e-11);
    EXPECT_LT((e.d2 - c1).norm(), 1e-11);
  }
}

TEST(LocalPath, StreamSplineIsC2StartsAndEndsAtRest) {
  std::mt19937_64 rng(2);
  LocalPath path;
  const Pose start = random_pose(rng);
  std::vector<Pose> samples{random_pose(rng)};
  path.set_stream(start, samples[0], 0.0);
  ASSERT_TRUE(path.append(samples[0], 0.01));
  EXPECT_EQ(path.s_end(), 0.0);
  for (int i = 1; i < 300; ++i) {
    samples.push_back(random_pose(rng));
    ASSERT_TRUE(path.append(samples.back(), 0.01 * (i + 1)));
    const double s_end = path.s_end();
    EXPECT_EQ(s_end, static_cast<double>(i));  // points: 2 + (i + 1); segments known: that - 3
    // the part already known never changes: check the join at the previous end is C2
    if (s_end >= 2) {
      const double j = s_end - 1;
      PathPoint l, r;
      path.eval(j - 1e-9, l);
      path.eval(j + 1e-9, r);
      EXPECT_LT((l.pose - r.pose).cwiseAbs().maxCoeff(), 1e-7);
      EXPECT_LT((l.d1 - r.d1).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LT((l.d2 - r.d2).cwiseAbs().maxCoeff(), 1e-5);
      expect_derivatives_match(path, j - 0.5, "stream");
    }
    path.discard_before(s_end - 1);
    ASSERT_GE(path.stream_free(), 100u);
  }
  PathPoint p;
  path.eval(path.s_begin(), p);
  // a stream's first segment starts at the start pose, heading for the first sample
  LocalPath fresh;
  fresh.set_stream(start, samples[0], 0.0);
  fresh.append(samples[0], 0.01);
  fresh.append(samples[1], 0.02);
  fresh.eval(0.0, p);
  EXPECT_LT((p.pose - start).norm(), 1e-12);
  EXPECT_LT((p.d1 - (samples[0] - start)).norm(), 1e-12);
  EXPECT_LT(p.d2.norm(), 1e-12);
  // closing ends exactly on the last sample, with a regular tangent and no curvature
  const double open_end = path.s_end();
  path.close_stream();
  EXPECT_EQ(path.s_end(), open_end + 1);
  path.eval(path.s_end(), p);
  EXPECT_LT((p.pose - samples.back()).norm(), 1e-12);
  EXPECT_LT((p.d1 - (samples.back() - samples[samples.size() - 2])).norm(), 1e-12);
  EXPECT_LT(p.d2.norm(), 1e-12);
}

TEST(LocalPath, StreamRingRefusesWhenFull) {
  LocalPath path;
  path.set_stream(Pose::Zero(), Pose::Zero(), 0.0);
  std::size_t accepted = 2;
  while (path.append(Pose::Zero(), 1.0)) ++accepted;
  EXPECT_EQ(accepted, LocalPath::kStreamCapacity - 1);  // one slot stays free for close_stream()
  EXPECT_EQ(path.stream_free(), 0u);
  Pose last = Pose::Zero();
  last[0] = 0.01;
  path.drop_last();
  ASSERT_TRUE(path.append(last, 2.0));
  path.close_stream();  // still room for the closing point: the path ends exactly on the last sample
  PathPoint end;
  path.eval(path.s_end(), end);
  EXPECT_LT((end.pose - last).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace stewart::planner
