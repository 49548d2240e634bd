#pragma once
// Thesis §3.1: formation keeping with one in-plane thruster missing.
//   Case I  (NoRadialThrust):     u_fx = 0, in-plane control by u_fy alone (linearly controllable)
//   Case II (NoAlongTrackThrust): u_fy = 0, one uncontrollable critical mode z = 2n x + dy
//
// Linear analysis (§3.1.1, Eqs. 3.1-3.11), the partitioned model (Eq. 3.12, 3.28), the sliding
// manifolds S = Lambda e' (Case I, Eqs. 3.16-3.20) and S = Gamma e' (Case II, Eqs. 3.21-3.27),
// and the continuous sliding-mode law (Eqs. 3.33-3.34, spec §6.4):
//   U = -[ g S / (|S| + delta) + L A' X' ],   g = eta phi2 = phi1 (phi3 + phi4),
// in the permuted coordinates X' = [x1; x2] of spec §4, clipped per axis.
//
// Units: SI. Chapter 3 adds U to the accelerations without 1/m_f (Eq. 3.12), so U and the limit
// are accelerations [m/s^2]; S is a velocity [m/s]. Table 3.2's g and delta (km units) become
// g = 1e3 phi1 (phi3 + phi4) m/s^2 and delta = 1e-2 m/s.
//
// Table 3.2 readings (spec §5.4): the printed Case I K is unstable in seconds and consistent in
// orbit-normalised time (tau = n t); the printed Case II K is unstable with Gamma of Eq. 3.27 and
// consistent with the opposite sign. Both readings are offered; Corrected is the stable one.
//
// Sampled loop (spec §6.4): the layer's linear gain g / delta = 3e5 1/s chatters at +-N for any
// sample time above ~2 delta / g; the sampled layer delta_s = max(delta, g T_s) keeps the gain of
// one sample at most 1 (a dead-beat reaching law on S).

#include <Eigen/Core>
#include <array>

#include "controllers/common/controller_types.hpp"
#include "sim/orbit/formation_reference.hpp"
#include "sim/orbit/relative_orbit.hpp"

namespace hilstation::controllers {

enum class UnderactuatedCase : std::uint8_t {
  NoRadialThrust,      // Case I
  NoAlongTrackThrust,  // Case II
};

enum class Table3_2Reading : std::uint8_t {
  Printed,    // K exactly as printed (Case I in seconds; Case II with Gamma of Eq. 3.27)
  Corrected,  // Case I: time normalised by n (K_pos * n); Case II: K with the sign flipped
};

using Matrix2x6 = Eigen::Matrix<double, 2, 6>;
using Matrix4x2 = Eigen::Matrix<double, 4, 2>;
using Matrix2x4 = Eigen::Matrix<double, 2, 4>;
using Matrix2x3 = Eigen::Matrix<double, 2, 3>;

// Controllability matrix [B AB ... A^(k-1) B] of (A, B), A k x k (Eqs. 3.5, 3.6).
Eigen::MatrixXd controllability_matrix(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);
// Numerical rank (SVD, relative threshold 1e-9 of the largest singular value).
int numerical_rank(const Eigen::MatrixXd& M);

// A_a of Eq. 3.2 for X_a = [x, y, dx, dy].
Eigen::Matrix4d in_plane_state_matrix(double orbit_rate_rad_s) noexcept;

// X' = X[permutation]: Case I keeps X, Case II swaps dx and dy (spec §4).
std::array<int, 6> state_permutation(UnderactuatedCase c) noexcept;

// Blocks of A' = [[A11, A12], [A21, 0]] in the permuted coordinates (spec §4, Eq. 3.28).
struct PartitionedModel {
  Eigen::Matrix4d A11 = Eigen::Matrix4d::Zero();
  Matrix4x2 A12 = Matrix4x2::Zero();
  Matrix2x4 A21 = Matrix2x4::Zero();
  [[nodiscard]] sim::Matrix6d full() const noexcept;
};
PartitionedModel partitioned_model(UnderactuatedCase c, double orbit_rate_rad_s) noexcept;

// T1 of Eq. 3.22 (Case II reduced-order transformation) and T1_hat = rows 2-4 (Eq. 3.24).
Eigen::Matrix4d case_ii_transform(double orbit_rate_rad_s) noexcept;

// Lambda = [K I] (Eq. 3.20) for Case I (K 2 x 4) and Gamma = [K T1_hat, I] (Eq. 3.27) for
// Case II (K 2 x 3 in the leading columns of k).
Matrix2x6 surface_matrix(UnderactuatedCase c, const Matrix2x4& k, double orbit_rate_rad_s);

// The reduced dynamics on S = 0: A11 - A12 K (Case I, Eq. 3.18, 4 x 4) or A_c - B_c K with A_c,
// B_c computed from T1 (Case II, Eqs. 3.23-3.25, 3 x 3; spec §5.3 exact blocks).
Eigen::MatrixXd sliding_dynamics(UnderactuatedCase c, const Matrix2x4& k, double orbit_rate_rad_s);

struct UnderactuatedConfig {
  GainProfile profile = GainProfile::thesis;
  UnderactuatedCase thrust_case = UnderactuatedCase::NoRadialThrust;
  Matrix2x4 k = Matrix2x4::Zero();                   // K of Table 3.2 as used (after the reading)
  std::array<double, 4> phi = {2.0, 4.0, 1.0, 0.5};  // phi1..phi4 (Table 3.2)
  double switching_gain_m_s2 = 3000.0;               // g = phi1 (phi3 + phi4), km -> m
  double boundary_layer_m_s = 1e-2;                  // delta (Table 3.2: 1e-5 km/s)
  double sample_time_s = 0.0;                        // T_s > 0 selects delta_s = max(delta, g T_s)
  double thrust_limit_m_s2 = 1e-3;                   // N / m_f = 10 mN / 10 kg (spec §0 [U])
  // Lab addition: add L dX_d' (the reference's known rate) so that the switching term only
  // meets E(X) and F_d. As printed (false) the law leaves -L dX_d ~ 5e-3 m/s^2 for the PCF 1 km
  // to the switching term; a sampled layer then holds S ~ T_s |L dX_d| off zero (metres of e).
  bool reference_feedforward = false;
};

// Table 3.2 for a case and reading; sample_time_s = 0 keeps the printed delta.
UnderactuatedConfig table_3_2_config(UnderactuatedCase c, Table3_2Reading reading,
                                     double orbit_rate_rad_s, double sample_time_s);

// eta = (phi1 / phi2)(phi3 + phi4) (Eq. 3.34) and the reaching conditions of Eq. 3.42.
double switching_eta(const std::array<double, 4>& phi) noexcept;
bool reaching_conditions_hold(const std::array<double, 4>& phi) noexcept;

struct UnderactuatedOutput {
  Eigen::Vector3d accel_cmd_m_s2 = Eigen::Vector3d::Zero();  // LVLH, missing axis exactly 0
  Eigen::Vector2d surface_m_s = Eigen::Vector2d::Zero();     // S
};

class UnderactuatedFormationController {
 public:
  // g, delta, limit > 0 and finite; sample_time_s >= 0.
  static Result<UnderactuatedFormationController> make(const UnderactuatedConfig& config,
                                                       double orbit_rate_rad_s);

  // Eq. 3.33 for state X (X ordering, SI) and the reference at the same instant.
  [[nodiscard]] UnderactuatedOutput command(const sim::RelativeState& X,
                                            const sim::FormationReferencePoint& ref) const noexcept;
  [[nodiscard]] double boundary_layer_m_s() const noexcept { return delta_m_s_; }
  [[nodiscard]] const Matrix2x6& surface() const noexcept { return surface_; }

 private:
  UnderactuatedFormationController(const UnderactuatedConfig& config, double orbit_rate_rad_s);

  UnderactuatedConfig config_;
  std::array<int, 6> perm_;
  Matrix2x6 surface_;
  Matrix2x6 surface_times_A_;  // L A'
  double delta_m_s_;
};

}  // namespace hilstation::controllers
