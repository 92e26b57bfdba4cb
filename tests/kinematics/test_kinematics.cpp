// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Deterministic tests of the kinematic core on the paper's rig: geometry and pairing, Euler convention,
// IK, both Jacobians and J'_s, FK statuses, kappa, and that the RT calls do not allocate.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <random>

#include "kinematics/paper_rig.hpp"
#include "stewart/kinematics/condition_number.hpp"
#include "stewart/kinematics/forward_kinematics.hpp"
#include "stewart/kinematics/kinematics.hpp"
#include "support/allocation_counter.hpp"

namespace stewart {
namespace {

constexpr double kDeg = M_PI / 180;

const Kinematics& kin() {
  static const Kinematics k(test::paper_rig().geometry);
  return k;
}

double angle_deg(const Vec3& v) {
  return std::atan2(v.y(), v.x()) / kDeg;
}

TEST(Geometry, PairedLayoutOfThePaperRig) {
  const RigGeometry& g = test::paper_rig().geometry;
  const double base[6] = {-7.85, 7.85, 112.15, 127.85, -127.85, -112.15};
  const double plat[6] = {-53, 53, 67, 173, -173, -67};
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_NEAR(angle_deg(g.base_joints[i]), base[i], 1e-9) << "leg " << i;
    EXPECT_NEAR(angle_deg(g.platform_joints[i]), plat[i], 1e-9) << "leg " << i;
    EXPECT_NEAR(g.base_joints[i].head<2>().norm(), 1.1, 1e-12);
    EXPECT_NEAR(g.platform_joints[i].head<2>().norm(), 0.82, 1e-12);
    EXPECT_EQ(g.base_joints[i].z(), 0.0);
    EXPECT_EQ(g.platform_joints[i].z(), 0.0);
  }
}

TEST(Geometry, NeutralPoseIsMidStrokeAndLegsAreEqual) {
  const RigGeometry& g = test::paper_rig().geometry;
  LegVector l;
  kin().inverse(g.neutral_pose, l);
  const double mid = (g.limits.stroke_min + g.limits.stroke_max) / 2;  // 1.7625 m
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_NEAR(l[i], mid, 1e-3) << "leg " << i;  // 1.76253 m
    EXPECT_NEAR(l[i], l[0], 1e-12);
  }
}

TEST(Geometry, PairedLegsAreMirrorImagesAndPairsRepeatEvery120Degrees) {
  const RigGeometry& g = test::paper_rig().geometry;
  for (int k = 0; k < 3; ++k) {
    // Mirror plane: vertical, through the base pair centre c_k = k * 120 deg.
    const double c = k * 120 * kDeg;
    const Eigen::Vector3d n(-std::sin(c), std::cos(c), 0);
    const Mat3 mirror = Mat3::Identity() - 2 * n * n.transpose();
    EXPECT_LT((mirror * g.base_joints[2 * k] - g.base_joints[2 * k + 1]).norm(), 1e-12);
    EXPECT_LT((mirror * g.platform_joints[2 * k] - g.platform_joints[2 * k + 1]).norm(), 1e-12);
    const Mat3 rot = Eigen::AngleAxisd(120 * kDeg, Vec3::UnitZ()).toRotationMatrix();
    for (int j = 0; j < 2; ++j) {
      EXPECT_LT((rot * g.base_joints[2 * k + j] - g.base_joints[(2 * k + j + 2) % 6]).norm(), 1e-12);
      EXPECT_LT((rot * g.platform_joints[2 * k + j] - g.platform_joints[(2 * k + j + 2) % 6]).norm(), 1e-12);
    }
  }
  // A symmetric motion (heave, or roll about the mirror plane's normal = x axis for pair 0) gives paired legs
  // of pair 0 the same length when mirrored: heave keeps all six equal.
  LegVector l;
  Pose x = g.neutral_pose;
  x[2] += 0.1;
  kin().inverse(x, l);
  EXPECT_LT((l.array() - l[0]).abs().maxCoeff(), 1e-12);
  // Pitch about y (normal to the mirror plane of pair 0 is y): legs 0 and 1 stay equal.
  x = g.neutral_pose;
  x[4] = 0.05;
  kin().inverse(x, l);
  EXPECT_NEAR(l[0], l[1], 1e-12);
}

TEST(EulerConvention, RotationIsRzRyRx) {
  const Pose x = (Pose() << 0, 0, 0, 0.3, -0.2, 1.1).finished();
  const Mat3 expected = (Eigen::AngleAxisd(1.1, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.2, Vec3::UnitY()) *
                         Eigen::AngleAxisd(0.3, Vec3::UnitX()))
                            .toRotationMatrix();
  EXPECT_LT((rotation_matrix(x) - expected).norm(), 1e-14);
  const Pose back = pose_from(Vec3(1, 2, 3), rotation_matrix(x));
  EXPECT_LT((back.tail<3>() - x.tail<3>()).norm(), 1e-14);
  EXPECT_EQ(back.head<3>(), Vec3(1, 2, 3));
}

TEST(EulerConvention, RateMatrixMapsEulerRatesToAngularVelocity) {
  const Pose x = (Pose() << 0, 0, 0, 0.3, -0.2, 1.1).finished();
  const Vec3 rates(0.4, -0.7, 0.25);
  const double h = 1e-6;
  Pose xp = x, xm = x;
  xp.tail<3>() += h * rates;
  xm.tail<3>() -= h * rates;
  const Mat3 dR = (rotation_matrix(xp) - rotation_matrix(xm)) / (2 * h);
  const Mat3 W = dR * rotation_matrix(x).transpose();  // skew(omega)
  const Vec3 omega(W(2, 1), W(0, 2), W(1, 0));
  EXPECT_LT((euler_rate_matrix(x) * rates - omega).norm(), 1e-9);
}

TEST(InverseKinematics, PureHeaveMatchesClosedForm) {
  const RigGeometry& g = test::paper_rig().geometry;
  Pose x = g.neutral_pose;
  x[2] = 1.7;
  LegVector l;
  kin().inverse(x, l);
  const double horiz = (g.platform_joints[0] - g.base_joints[0]).norm();
  EXPECT_NEAR(l[0], std::hypot(horiz, 1.7), 1e-12);
}

Vec6 random_vec(std::mt19937_64& rng, double scale) {
  Vec6 v;
  for (int k = 0; k < 6; ++k) v[k] = scale * test::unit(rng);
  return v;
}

TEST(Jacobian, PoseJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 200; ++n) {
    const Pose x = test::random_feasible_pose(rng, kin());
    Mat6 J;
    kin().pose_jacobian(x, J);
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      Pose xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      LegVector lp, lm;
      kin().inverse(xp, lp);
      kin().inverse(xm, lm);
      EXPECT_LT(((lp - lm) / (2 * h) - J.col(k)).cwiseAbs().maxCoeff(), 1e-8) << "column " << k;
    }
  }
}

TEST(Jacobian, TwistJacobianMapsPlatformTwistToLegRates) {
  std::mt19937_64 rng(8);
  for (int n = 0; n < 200; ++n) {
    const Pose x = test::random_feasible_pose(rng, kin());
    const Vec3 v = random_vec(rng, 0.3).head<3>(), w = random_vec(rng, 0.5).head<3>();
    Mat6 J;
    kin().twist_jacobian(x, J);
    Vec6 twist;
    twist << v, w;
    const double h = 1e-6;
    auto moved = [&](double t) {  // p + v t, exp([w] t) R
      const Mat3 R = Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix() * rotation_matrix(x);
      return pose_from(x.head<3>() + v * t, R);
    };
    LegVector lp, lm;
    kin().inverse(moved(h), lp);
    kin().inverse(moved(-h), lm);
    EXPECT_LT(((lp - lm) / (2 * h) - J * twist).cwiseAbs().maxCoeff(), 1e-8);
    // And the pose Jacobian is the twist Jacobian times blockdiag(I, E).
    Mat6 Jx, B = Mat6::Identity();
    kin().pose_jacobian(x, Jx);
    B.bottomRightCorner<3, 3>() = euler_rate_matrix(x);
    EXPECT_LT((J * B - Jx).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(Jacobian, PathDerivativeOfJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(9);
  for (int n = 0; n < 200; ++n) {
    const Pose x = test::random_feasible_pose(rng, kin());
    const Vec6 dP = random_vec(rng, 0.5);
    Mat6 dJ, Jp, Jm;
    kin().pose_jacobian_derivative(x, dP, dJ);
    const double h = 1e-6;
    kin().pose_jacobian(x + h * dP, Jp);
    kin().pose_jacobian(x - h * dP, Jm);
    EXPECT_LT(((Jp - Jm) / (2 * h) - dJ).cwiseAbs().maxCoeff(), 1e-7);
    // eq 12: T'' = J P'' + J'_s P'
    const Vec6 ddP = random_vec(rng, 0.5);
    LegVector T, dT, ddT;
    kin().path_derivatives(x, dP, ddP, T, dT, ddT);
    Mat6 J;
    kin().pose_jacobian(x, J);
    EXPECT_LT((J * ddP + dJ * dP - ddT).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((J * dP - dT).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(Stroke, MaskAndNaN) {
  LegVector l = LegVector::Constant(1.7);
  EXPECT_TRUE(kin().within_stroke(l));
  EXPECT_EQ(kin().stroke_mask(l), 0x3fu);
  l[2] = 2.1000001;
  l[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(kin().within_stroke(l));
  EXPECT_EQ(kin().stroke_mask(l), 0x3fu & ~(1u << 2) & ~(1u << 4));
  l = LegVector::Constant(1.425);
  EXPECT_TRUE(kin().within_stroke(l));  // inclusive
}

TEST(JointAngles, ZeroAtNeutralAndLimitedWhenConfigured) {
  RigGeometry g = test::paper_rig().geometry;
  EXPECT_NEAR(kin().max_joint_angle(g.neutral_pose), 0.0, 1e-7);
  Pose x = g.neutral_pose;
  x[0] = 0.2;
  const double a = kin().max_joint_angle(x);
  EXPECT_GT(a, 3 * kDeg);
  EXPECT_TRUE(kin().within_joint_limits(x));  // not configured
  g.limits.joint_angle_max = a - 1e-6;
  const Kinematics limited(g);
  EXPECT_FALSE(limited.within_joint_limits(x));
  EXPECT_FALSE(limited.feasible(x));
  g.limits.joint_angle_max = a + 1e-6;
  EXPECT_TRUE(Kinematics(g).feasible(x));
}

TEST(ForwardKinematics, ConvergesFromNeutralAndReportsFailureAsStatus) {
  ForwardKinematics fk(kin());
  const Pose truth = (Pose() << 0.1, -0.05, 1.62, 0.05, -0.03, 0.08).finished();
  LegVector l;
  kin().inverse(truth, l);
  Pose out;
  ASSERT_EQ(fk.solve(l, kin().geometry().neutral_pose, out), FkStatus::kConverged);
  EXPECT_LT((out - truth).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LE(fk.iterations(), 10);
  EXPECT_LT(fk.residual(), 1e-9);

  LegVector bad = l;
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fk.solve(bad, truth, out), FkStatus::kInvalidInput);
  bad = l;
  bad[0] = -1;
  EXPECT_EQ(fk.solve(bad, truth, out), FkStatus::kInvalidInput);
  Pose seed = truth;
  seed[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(fk.solve(l, seed, out), FkStatus::kInvalidInput);

  // Leg lengths no pose can have: one leg 100 m, the others mid-stroke.
  bad = LegVector::Constant(1.76);
  bad[0] = 100;
  EXPECT_NE(fk.solve(bad, truth, out), FkStatus::kConverged);

  // The Euler-rate matrix is singular at pitch = 90 deg.
  seed = truth;
  seed[4] = M_PI / 2;
  EXPECT_EQ(fk.solve(l, seed, out), FkStatus::kSingular);
  EXPECT_STREQ(to_string(FkStatus::kSingular), "singular");
}

TEST(ConditionNumber, MatchesTheDesignNoteAndAnSvd) {
  Mat6 J;
  kin().twist_jacobian(kin().geometry().neutral_pose, J);
  EXPECT_NEAR(condition_number(J), 2.87, 0.01);  // docs/design.md: 2.87 at the neutral pose
  std::mt19937_64 rng(11);
  for (int n = 0; n < 500; ++n) {
    kin().twist_jacobian(test::random_feasible_pose(rng, kin()), J);
    const double lc = characteristic_length(J);
    EXPECT_NEAR(lc, std::sqrt(J.leftCols<3>().squaredNorm() / J.rightCols<3>().squaredNorm()), 1e-15);
    Mat6 Jn = J;
    Jn.rightCols<3>() *= lc;
    const Eigen::JacobiSVD<Mat6> svd(Jn);
    const double expected = svd.singularValues()[0] / svd.singularValues()[5];
    const double kappa = condition_number(J);
    EXPECT_NEAR(kappa, expected, 1e-9 * expected);
    EXPECT_GT(kappa, 2.0);
    EXPECT_LT(kappa, 4.5);
  }
}

TEST(ConditionNumber, SymmetricPosesWithRepeatedSingularValues) {
  // Heave and pure yaw keep the three-fold symmetry: singular values come in pairs.
  for (double z : {1.3, 1.58, 1.8}) {
    for (double yaw : {0.0, 0.1}) {
      Pose x = kin().geometry().neutral_pose;
      x[2] = z;
      x[5] = yaw;
      Mat6 J;
      kin().twist_jacobian(x, J);
      Mat6 Jn = J;
      Jn.rightCols<3>() *= characteristic_length(J);
      const Eigen::JacobiSVD<Mat6> svd(Jn);
      const double expected = svd.singularValues()[0] / svd.singularValues()[5];
      EXPECT_NEAR(condition_number(J), expected, 1e-12 * expected) << z << " " << yaw;
    }
  }
  // And matrices with several repeated values: diagonal and block-diagonal ones.
  Mat6 D = Mat6::Zero();
  D.diagonal() << 2, 1, 1, 2, 1, 1;
  EXPECT_NEAR(condition_number(D), 2.0, 1e-12);  // l_c = 1 here
  D.diagonal() << 2, 2, 1, 1, 0.5,
      0.5;  // l_c = sqrt(9 / 1.5): singular values 2, 2, 1, sqrt 6, sqrt 6 / 2 (x2)
  EXPECT_NEAR(condition_number(D), std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(condition_number(Mat6::Identity()), 1.0, 1e-12);
}

TEST(ConditionNumber, SingularIsInfinite) {
  Mat6 J;
  kin().twist_jacobian(kin().geometry().neutral_pose, J);
  J.row(1) = J.row(0);
  EXPECT_EQ(condition_number(J), std::numeric_limits<double>::infinity());
  EXPECT_EQ(condition_number(Mat6::Zero()), std::numeric_limits<double>::infinity());
  J(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(condition_number(J), std::numeric_limits<double>::infinity());
}

TEST(RealTime, KinematicCallsDoNotAllocate) {
  const Pose x = (Pose() << 0.1, -0.05, 1.62, 0.05, -0.03, 0.08).finished();
  const Vec6 dP = Vec6::Constant(0.1), ddP = Vec6::Constant(-0.2);
  LegVector l, T, dT, ddT;
  Mat6 J, dJ;
  Pose out;
  ForwardKinematics fk(kin());
  kin().inverse(x, l);
  test::AllocationGuard guard;
  kin().inverse(x, l);
  kin().twist_jacobian(x, J);
  volatile double kappa = condition_number(J);
  (void)kappa;
  kin().pose_jacobian(x, J);
  kin().pose_jacobian_derivative(x, dP, dJ);
  kin().path_derivatives(x, dP, ddP, T, dT, ddT);
  volatile bool ok = kin().feasible(x) && kin().within_stroke(l);
  (void)ok;
  EXPECT_EQ(fk.solve(l, kin().geometry().neutral_pose, out), FkStatus::kConverged);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace stewart
