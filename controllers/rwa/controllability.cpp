#include "controllers/rwa/controllability.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace hilstation::controllers {

Eigen::Vector3d canonical_axis_sign(const Eigen::Vector3d& v) noexcept {
  constexpr double kZero = 1e-9;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v(i)) > kZero) {
      return v(i) > 0.0 ? v : Eigen::Vector3d(-v);
    }
  }
  return v;
}

ControllabilityReport analyze_controllability(const WheelDistribution& A,
                                              const WheelMask& healthy) noexcept {
  // Spec §7 (FLAG-7): rank of the healthy columns and null(A_h^T).
  constexpr double kRankTolerance = 1e-6;  // singular value; Gram eigenvalues carry ~1e-16 noise
  const int n = A.wheel_count();
  DistributionMatrix A_h = A.matrix();
  ControllabilityReport report;
  for (int i = 0; i < n; ++i) {
    if (healthy.test(static_cast<std::size_t>(i))) {
      ++report.healthy_wheel_count;
    } else {
      A_h.col(i).setZero();
    }
  }
  // Eigenvalues of A_h A_h^T (ascending) are the squared singular values; eigenvectors with a
  // zero eigenvalue span null(A_h^T).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A_h * A_h.transpose());
  const Eigen::Vector3d lambda = eig.eigenvalues();
  report.rank = 0;
  for (int k = 0; k < 3; ++k) {
    if (lambda(k) > kRankTolerance * kRankTolerance) {
      ++report.rank;
    }
  }
  report.uncontrollable_axis_count = 3 - report.rank;
  report.min_singular_value = report.rank == 3 ? std::sqrt(lambda(0)) : 0.0;

  if (report.rank == 2) {
    report.uncontrollable_axes_B[0] = canonical_axis_sign(eig.eigenvectors().col(0).normalized());
  } else if (report.rank == 1) {
    // The null space is the plane normal to the one torque direction a; its basis from the
    // eigen solver is not unique, so build it deterministically from the coordinate axis least
    // aligned with a.
    const Eigen::Vector3d a = eig.eigenvectors().col(2).normalized();
    Eigen::Index least = 0;
    a.cwiseAbs().minCoeff(&least);
    const Eigen::Vector3d e1 =
        canonical_axis_sign(a.cross(Eigen::Vector3d::Unit(least)).normalized());
    const Eigen::Vector3d e2 = canonical_axis_sign(a.cross(e1).normalized());
    report.uncontrollable_axes_B[0] = e1;
    report.uncontrollable_axes_B[1] = e2;
  }
  // rank 0: all three coordinate axes (the default); rank 3: none valid.
  return report;
}

}  // namespace hilstation::controllers
