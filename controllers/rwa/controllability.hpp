#pragma once
// Spec §7 / FLAG-7: can the healthy wheels still torque every body axis?
//
// rank(A_h), A_h = the columns of A whose wheels are healthy. When rank < 3 the body axes that
// cannot be torqued span null(A_h^T); they are reported as unit vectors with a deterministic
// sign: the first component whose magnitude exceeds 1e-9 is positive. The thesis' two-wheel
// pyramid case (wheels 1 and 3 failed) has rank 2 and the axis [1, -1, 0]/sqrt(2).

#include <Eigen/Core>
#include <array>

#include "controllers/rwa/wheel_distribution.hpp"

namespace hilstation::controllers {

struct ControllabilityReport {
  int healthy_wheel_count = 0;
  int rank = 0;
  // Smallest singular value of A_h (0 if rank < 3): how close to losing an axis the set is.
  double min_singular_value = 0.0;
  // null(A_h^T): the first (3 - rank) entries are valid, orthonormal, sign-normalised.
  int uncontrollable_axis_count = 3;
  std::array<Eigen::Vector3d, 3> uncontrollable_axes_B = {
      Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};

  [[nodiscard]] bool fully_controllable() const noexcept { return rank == 3; }
};

// healthy bit i = wheel i usable; bits at or above the wheel count are ignored.
ControllabilityReport analyze_controllability(const WheelDistribution& A,
                                              const WheelMask& healthy) noexcept;

// Flips v so that its first component with |v_i| > 1e-9 is positive.
Eigen::Vector3d canonical_axis_sign(const Eigen::Vector3d& v) noexcept;

}  // namespace hilstation::controllers
