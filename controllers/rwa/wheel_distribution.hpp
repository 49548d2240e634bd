#pragma once
// Thesis §4.3 / spec §7: reaction-wheel distribution matrices A (3 x n) and torque allocation.
//
// tau_B = A tau_w: column i of A is wheel i's unit spin axis in body components, and tau_w(i)
// is the reaction torque wheel i puts on the body about that axis (the tau_rw of Eq. 4.27).
//
// The thesis distributes with A^T inside the control law (Eqs. 4.39, 4.60), which delivers
// A A^T u_B, not u_B, when A A^T != I (A1, A2). allocate_transpose() is that thesis mapping;
// allocate_pseudo_inverse() is the minimum-norm exact allocation with an effectiveness mask,
// offered as an option (docs/thesis-deviations.md).

#include <Eigen/Core>
#include <numbers>

#include "controllers/common/controller_types.hpp"

namespace hilstation::controllers {

enum class WheelConfiguration : std::uint8_t {
  orthogonal3,  // A = I3 (Case I)
  skew3p1,      // A1, 3 orthogonal + 1 skew, Eq. 4.57 (Case II)
  pyramid4,     // A2, pyramid, Eq. 4.58 (Case III)
};

inline constexpr double kThesisWheelAngle_rad = std::numbers::pi / 4.0;  // phi1 = phi2 = 45 deg

// A = I3.
DistributionMatrix distribution_orthogonal() noexcept;
// A1 of Eq. 4.57: [I3 | (-c2 c1, -c2 s1, s2)]. The skew axis for 45/45 deg is
// [-0.5, -0.5, 0.7071] (spec FLAG-6: the matrix wins over the "45 deg to x, y, z" text).
DistributionMatrix distribution_skew_3p1(double phi1_rad = kThesisWheelAngle_rad,
                                         double phi2_rad = kThesisWheelAngle_rad) noexcept;
// A2 of Eq. 4.58 (pyramid, one wheel per corner).
DistributionMatrix distribution_pyramid(double phi1_rad = kThesisWheelAngle_rad,
                                        double phi2_rad = kThesisWheelAngle_rad) noexcept;

// A validated general 3 x n distribution: 1 <= n <= kMaxWheels, finite unit columns.
class WheelDistribution {
 public:
  // Column norms must be 1 within 1e-9.
  static Result<WheelDistribution> make(const DistributionMatrix& A_B);
  // The thesis configurations with phi1 = phi2 = 45 deg (cannot fail).
  static WheelDistribution of(WheelConfiguration configuration) noexcept;

  [[nodiscard]] int wheel_count() const noexcept { return static_cast<int>(A_B_.cols()); }
  [[nodiscard]] const DistributionMatrix& matrix() const noexcept { return A_B_; }

  friend bool operator==(const WheelDistribution& a, const WheelDistribution& b) {
    return a.A_B_ == b.A_B_;
  }

 private:
  explicit WheelDistribution(const DistributionMatrix& A_B) : A_B_(A_B) {}
  DistributionMatrix A_B_;
};

// Effectiveness e_i = 1 - gamma_i of spec §8.1: 1 healthy, 0 failed (excluded), in between a
// loss of effectiveness the allocator compensates for. A wheel with e_i <= kExcludedEffectiveness
// is treated as failed.
inline constexpr double kExcludedEffectiveness = 1e-6;

WheelVector all_healthy(int wheel_count);
WheelVector effectiveness_from_mask(const WheelMask& healthy, int wheel_count);
WheelMask healthy_mask(const WheelVector& effectiveness) noexcept;

// Thesis mapping u_r = A^T u_B (Eqs. 4.39, 4.60).
WheelVector allocate_transpose(const WheelDistribution& A, const Eigen::Vector3d& torque_B_Nm);

struct AllocationResult {
  WheelVector wheel_torque_Nm;                                    // commanded tau_w, zero on failed
  Eigen::Vector3d torque_achieved_B_Nm = Eigen::Vector3d::Zero();  // A diag(e) tau_w
  int rank = 0;             // rank of A diag(e)
  bool exact = false;       // torque_achieved == requested (request inside the reachable span)
};

// Minimum-norm least-squares tau_w = (A diag(e))^+ tau_B. Failed wheels get exactly zero; a
// partially effective wheel is commanded 1/e_i more. If rank < 3 the component of tau_B along
// the unreachable axes is dropped (exact = false). Allocation-free.
AllocationResult allocate_pseudo_inverse(const WheelDistribution& A,
                                         const Eigen::Vector3d& torque_B_Nm,
                                         const WheelVector& effectiveness) noexcept;

// What allocate_pseudo_inverse computes from the effectiveness alone, for a caller that allocates
// every cycle with the same mask (the sliding-mode law between fault edges; three 3 x 3 eigen
// decompositions a cycle otherwise). Allocating with it gives the same numbers.
struct PseudoInverseAllocator {
  WheelVector effectiveness;  // 0 for an excluded wheel, at most 1
  DistributionMatrix A_e;     // A diag(e)
  WheelMatrix A_e_pinv;       // (A diag(e))^+
  int rank = 0;
};
PseudoInverseAllocator pseudo_inverse_allocator(const WheelDistribution& A,
                                                const WheelVector& effectiveness) noexcept;
AllocationResult allocate_pseudo_inverse(const PseudoInverseAllocator& allocator,
                                         const Eigen::Vector3d& torque_B_Nm) noexcept;

// Pseudo-inverse of a 3 x n matrix via the 3 x 3 Gram matrix: M^+ = M^T (M M^T)^+.
// Singular values below rank_tolerance are treated as zero. Exposed for tests and the
// null-space projector.
WheelMatrix pseudo_inverse_3xn(const DistributionMatrix& M, double rank_tolerance = 1e-6) noexcept;
// Number of singular values of M above rank_tolerance.
int rank_3xn(const DistributionMatrix& M, double rank_tolerance = 1e-6) noexcept;

}  // namespace hilstation::controllers
