#include "controllers/rwa/wheel_distribution.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace hilstation::controllers {

DistributionMatrix distribution_orthogonal() noexcept {
  DistributionMatrix A = DistributionMatrix::Identity(3, 3);
  return A;
}

DistributionMatrix distribution_skew_3p1(double phi1_rad, double phi2_rad) noexcept {
  // Thesis §4.3: standard 4-wheel set, three orthogonal wheels plus one skew wheel.
  const double c1 = std::cos(phi1_rad);
  const double s1 = std::sin(phi1_rad);
  const double c2 = std::cos(phi2_rad);
  const double s2 = std::sin(phi2_rad);
  DistributionMatrix A(3, 4);
  A << 1.0, 0.0, 0.0, -c2 * c1,  // Eq. 4.57
      0.0, 1.0, 0.0, -c2 * s1,   // Eq. 4.57
      0.0, 0.0, 1.0, s2;         // Eq. 4.57
  return A;
}

DistributionMatrix distribution_pyramid(double phi1_rad, double phi2_rad) noexcept {
  // Thesis §4.3: four wheels in a pyramid.
  const double c1 = std::cos(phi1_rad);
  const double s1 = std::sin(phi1_rad);
  const double c2 = std::cos(phi2_rad);
  const double s2 = std::sin(phi2_rad);
  DistributionMatrix A(3, 4);
  A << c1 * s2, -c1 * s2, -c1 * s2, c1 * s2,  // Eq. 4.58
      -c1 * c2, -c1 * c2, c1 * c2, c1 * c2,   // Eq. 4.58
      s1, s1, s1, s1;                         // Eq. 4.58
  return A;
}

Result<WheelDistribution> WheelDistribution::make(const DistributionMatrix& A_B) {
  if (A_B.cols() < 1 || A_B.cols() > kMaxWheels) {
    return unexpected(ConfigError::wheel_count_out_of_range);
  }
  if (!A_B.allFinite()) {
    return unexpected(ConfigError::not_finite);
  }
  constexpr double kUnitTolerance = 1e-9;
  for (Eigen::Index i = 0; i < A_B.cols(); ++i) {
    if (std::abs(A_B.col(i).norm() - 1.0) > kUnitTolerance) {
      return unexpected(ConfigError::axis_not_unit);
    }
  }
  return WheelDistribution(A_B);
}

WheelDistribution WheelDistribution::of(WheelConfiguration configuration) noexcept {
  switch (configuration) {
    case WheelConfiguration::skew3p1:
      return WheelDistribution(distribution_skew_3p1());
    case WheelConfiguration::pyramid4:
      return WheelDistribution(distribution_pyramid());
    case WheelConfiguration::orthogonal3:
      break;
  }
  return WheelDistribution(distribution_orthogonal());
}

WheelVector all_healthy(int wheel_count) {
  assert(wheel_count >= 0 && wheel_count <= kMaxWheels);
  return WheelVector::Ones(wheel_count);
}

WheelVector effectiveness_from_mask(const WheelMask& healthy, int wheel_count) {
  assert(wheel_count >= 0 && wheel_count <= kMaxWheels);
  WheelVector e(wheel_count);
  for (int i = 0; i < wheel_count; ++i) {
    e(i) = healthy.test(static_cast<std::size_t>(i)) ? 1.0 : 0.0;
  }
  return e;
}

WheelMask healthy_mask(const WheelVector& effectiveness) noexcept {
  WheelMask mask;
  for (Eigen::Index i = 0; i < effectiveness.size(); ++i) {
    mask.set(static_cast<std::size_t>(i), effectiveness(i) > kExcludedEffectiveness);
  }
  return mask;
}

WheelVector allocate_transpose(const WheelDistribution& A, const Eigen::Vector3d& torque_B_Nm) {
  return A.matrix().transpose() * torque_B_Nm;  // Eq. 4.39 / 4.60: u_r = A^T (...)
}

namespace {

// Gram-matrix eigen decomposition of M M^T; eigenvalues are the squared singular values.
Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> gram_eigen(const DistributionMatrix& M) noexcept {
  const Eigen::Matrix3d gram = M * M.transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(gram);
}

}  // namespace

int rank_3xn(const DistributionMatrix& M, double rank_tolerance) noexcept {
  const auto eig = gram_eigen(M);
  int rank = 0;
  for (int k = 0; k < 3; ++k) {
    if (eig.eigenvalues()(k) > rank_tolerance * rank_tolerance) {
      ++rank;
    }
  }
  return rank;
}

WheelMatrix pseudo_inverse_3xn(const DistributionMatrix& M, double rank_tolerance) noexcept {
  const auto eig = gram_eigen(M);
  Eigen::Matrix3d gram_pinv = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const double lambda = eig.eigenvalues()(k);
    if (lambda > rank_tolerance * rank_tolerance) {
      const Eigen::Vector3d v = eig.eigenvectors().col(k);
      gram_pinv += v * v.transpose() / lambda;
    }
  }
  return M.transpose() * gram_pinv;  // n x 3
}

AllocationResult allocate_pseudo_inverse(const WheelDistribution& A,
                                         const Eigen::Vector3d& torque_B_Nm,
                                         const WheelVector& effectiveness) noexcept {
  return allocate_pseudo_inverse(pseudo_inverse_allocator(A, effectiveness), torque_B_Nm);
}

PseudoInverseAllocator pseudo_inverse_allocator(const WheelDistribution& A,
                                                const WheelVector& effectiveness) noexcept {
  const int n = A.wheel_count();
  assert(effectiveness.size() == n);
  PseudoInverseAllocator p;
  p.effectiveness = effectiveness;
  WheelVector& e = p.effectiveness;
  for (int i = 0; i < n; ++i) {
    e(i) = e(i) > kExcludedEffectiveness ? std::min(e(i), 1.0) : 0.0;
  }
  p.A_e = A.matrix() * e.asDiagonal();  // delivered = A diag(e) tau_w
  p.A_e_pinv = pseudo_inverse_3xn(p.A_e);
  p.rank = rank_3xn(p.A_e);
  return p;
}

AllocationResult allocate_pseudo_inverse(const PseudoInverseAllocator& allocator,
                                         const Eigen::Vector3d& torque_B_Nm) noexcept {
  const WheelVector& e = allocator.effectiveness;
  const DistributionMatrix& A_e = allocator.A_e;
  AllocationResult result;
  result.wheel_torque_Nm = allocator.A_e_pinv * torque_B_Nm;
  for (int i = 0; i < e.size(); ++i) {
    if (e(i) == 0.0) {
      result.wheel_torque_Nm(i) = 0.0;  // excluded wheel: exactly zero, never 0 * something
    }
  }
  result.torque_achieved_B_Nm = A_e * result.wheel_torque_Nm;
  result.rank = allocator.rank;
  const double scale = std::max(1.0, torque_B_Nm.norm());
  result.exact = (result.torque_achieved_B_Nm - torque_B_Nm).norm() <= 1e-9 * scale;
  return result;
}

}  // namespace hilstation::controllers
