#include "stewart/kinematics/condition_number.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace stewart {

double characteristic_length(const Mat6& J) noexcept {
  const double rot = J.rightCols<3>().squaredNorm();
  return rot > 0 ? std::sqrt(J.leftCols<3>().squaredNorm() / rot) : std::numeric_limits<double>::infinity();
}

double condition_number(const Mat6& J) noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double lc = characteristic_length(J);
  if (!std::isfinite(lc) || !J.allFinite()) return kInf;
  Mat6 Jn = J;
  Jn.rightCols<3>() *= lc;
  // Singular values of Jn are the square roots of the eigenvalues of Jn^T Jn. The symmetric eigensolver on
  // the fixed-size 6x6 is several times faster than a Jacobi SVD and allocation-free; the squaring costs
  // precision only for kappa beyond ~1e7, far past any threshold of eq 63.
  const Eigen::SelfAdjointEigenSolver<Mat6> es(Jn.transpose() * Jn, Eigen::EigenvaluesOnly);
  const double lo = es.eigenvalues()[0];
  const double hi = es.eigenvalues()[5];
  if (!(lo > 0)) return kInf;
  return std::sqrt(hi / lo);
}

}  // namespace stewart
