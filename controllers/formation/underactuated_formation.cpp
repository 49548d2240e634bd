#include "controllers/formation/underactuated_formation.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace hilstation::controllers {

Eigen::MatrixXd controllability_matrix(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::Index k = A.rows();
  Eigen::MatrixXd C(k, k * B.cols());
  Eigen::MatrixXd block = B;
  for (Eigen::Index i = 0; i < k; ++i) {
    C.middleCols(i * B.cols(), B.cols()) = block;  // A^i B
    block = A * block;
  }
  return C;
}

int numerical_rank(const Eigen::MatrixXd& M) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const Eigen::VectorXd sv = svd.singularValues();
  const double threshold = 1e-9 * (sv.size() > 0 ? sv[0] : 0.0);
  return static_cast<int>((sv.array() > threshold).count());
}

Eigen::Matrix4d in_plane_state_matrix(double orbit_rate_rad_s) noexcept {
  const sim::Matrix6d A = sim::design_state_matrix(orbit_rate_rad_s);
  const std::array<int, 4> in_plane = {0, 1, 3, 4};  // x, y, dx, dy (Eq. 3.2)
  Eigen::Matrix4d A_a;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      A_a(i, j) = A(in_plane[i], in_plane[j]);
    }
  }
  return A_a;
}

std::array<int, 6> state_permutation(UnderactuatedCase c) noexcept {
  if (c == UnderactuatedCase::NoRadialThrust) {
    return {0, 1, 2, 3, 4, 5};  // x1 = [x, y, z, dx], x2 = [dy, dz]
  }
  return {0, 1, 2, 4, 3, 5};  // x1 = [x, y, z, dy], x2 = [dx, dz]
}

sim::Matrix6d PartitionedModel::full() const noexcept {
  sim::Matrix6d A = sim::Matrix6d::Zero();
  A.topLeftCorner<4, 4>() = A11;
  A.topRightCorner<4, 2>() = A12;
  A.bottomLeftCorner<2, 4>() = A21;  // A22 = 0
  return A;
}

PartitionedModel partitioned_model(UnderactuatedCase c, double orbit_rate_rad_s) noexcept {
  const sim::Matrix6d A = sim::design_state_matrix(orbit_rate_rad_s);
  const std::array<int, 6> perm = state_permutation(c);
  sim::Matrix6d Ap;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      Ap(i, j) = A(perm[i], perm[j]);  // A' = P A P^T
    }
  }
  return PartitionedModel{Ap.topLeftCorner<4, 4>(), Ap.topRightCorner<4, 2>(),
                          Ap.bottomLeftCorner<2, 4>()};
}

Eigen::Matrix4d case_ii_transform(double orbit_rate_rad_s) noexcept {
  const double n = orbit_rate_rad_s;
  Eigen::Matrix4d T1;  // Eq. 3.22
  T1 << 2.0 * n, 0, 0, 1, 0, -1, 0, 0, 0, 0, -1, 0, -1, 0, 0, 2.0 * n;
  return T1;
}

Matrix2x6 surface_matrix(UnderactuatedCase c, const Matrix2x4& k, double orbit_rate_rad_s) {
  Matrix2x6 L;
  L.rightCols<2>().setIdentity();
  if (c == UnderactuatedCase::NoRadialThrust) {
    L.leftCols<4>() = k;  // Eq. 3.20: Lambda = [K I]
  } else {
    const Eigen::Matrix<double, 3, 4> T1_hat =
        case_ii_transform(orbit_rate_rad_s).bottomRows<3>();  // Eq. 3.24
    L.leftCols<4>() = k.leftCols<3>() * T1_hat;               // Eq. 3.27: Gamma = [K T1_hat I]
  }
  return L;
}

Eigen::MatrixXd sliding_dynamics(UnderactuatedCase c, const Matrix2x4& k, double orbit_rate_rad_s) {
  const PartitionedModel m = partitioned_model(c, orbit_rate_rad_s);
  if (c == UnderactuatedCase::NoRadialThrust) {
    return m.A11 - m.A12 * k;  // Eq. 3.18
  }
  const Eigen::Matrix4d T1 = case_ii_transform(orbit_rate_rad_s);
  const Eigen::Matrix4d A_bar = T1 * m.A11 * T1.inverse();  // Eq. 3.23
  const Matrix4x2 B_bar = T1 * m.A12;
  const Eigen::Matrix3d A_c = A_bar.bottomRightCorner<3, 3>();
  const Eigen::Matrix<double, 3, 2> B_c = B_bar.bottomRows<3>();
  return A_c - B_c * k.leftCols<3>();  // Eq. 3.25
}

UnderactuatedConfig table_3_2_config(UnderactuatedCase c, Table3_2Reading reading,
                                     double orbit_rate_rad_s, double sample_time_s) {
  UnderactuatedConfig config;
  config.thrust_case = c;
  config.sample_time_s = sample_time_s;
  if (c == UnderactuatedCase::NoRadialThrust) {
    config.phi = {2.0, 4.0, 1.0, 0.5};
    config.k << 4, -2, 0, 18, 0, 0, 2, 0;
    if (reading == Table3_2Reading::Corrected) {
      config.k.leftCols<3>() *= orbit_rate_rad_s;  // d/dtau = (1/n) d/dt on the position terms
    }
  } else {
    config.phi = {1.5, 1.5, 0.5, 0.2};
    config.k << -0.0013, 0, 0.0028, 0, 0, 0.0013, 0, 0;
    if (reading == Table3_2Reading::Corrected) {
      config.k = -config.k;
    }
  }
  config.switching_gain_m_s2 = 1e3 * config.phi[0] * (config.phi[2] + config.phi[3]);
  return config;
}

double switching_eta(const std::array<double, 4>& phi) noexcept {
  return phi[0] / phi[1] * (phi[2] + phi[3]);  // Eq. 3.34
}

bool reaching_conditions_hold(const std::array<double, 4>& phi) noexcept {
  const double eta_phi2 = switching_eta(phi) * phi[1];
  return eta_phi2 - phi[2] > 0.0 && phi[0] > phi[2] / (phi[2] + phi[3]);  // Eq. 3.42
}

Result<UnderactuatedFormationController> UnderactuatedFormationController::make(
    const UnderactuatedConfig& c, double orbit_rate_rad_s) {
  if (!c.k.allFinite() || !std::isfinite(c.switching_gain_m_s2) ||
      !std::isfinite(c.boundary_layer_m_s) || !std::isfinite(c.sample_time_s) ||
      !std::isfinite(c.thrust_limit_m_s2) || !std::isfinite(orbit_rate_rad_s)) {
    return unexpected(ConfigError::not_finite);
  }
  if (!(c.switching_gain_m_s2 > 0.0) || c.sample_time_s < 0.0) {
    return unexpected(ConfigError::gain_not_positive);
  }
  if (!(c.boundary_layer_m_s > 0.0)) {
    return unexpected(ConfigError::boundary_layer_not_positive);
  }
  if (!(c.thrust_limit_m_s2 > 0.0)) {
    return unexpected(ConfigError::limit_not_positive);
  }
  return UnderactuatedFormationController(c, orbit_rate_rad_s);
}

UnderactuatedFormationController::UnderactuatedFormationController(const UnderactuatedConfig& c,
                                                                   double orbit_rate_rad_s)
    : config_(c),
      perm_(state_permutation(c.thrust_case)),
      surface_(surface_matrix(c.thrust_case, c.k, orbit_rate_rad_s)),
      surface_times_A_(surface_ * partitioned_model(c.thrust_case, orbit_rate_rad_s).full()),
      delta_m_s_(std::max(c.boundary_layer_m_s, c.switching_gain_m_s2 * c.sample_time_s)) {}

UnderactuatedOutput UnderactuatedFormationController::command(
    const sim::RelativeState& X, const sim::FormationReferencePoint& ref) const noexcept {
  const sim::RelativeState X_d = ref.state();
  sim::RelativeState dX_d;
  dX_d << ref.velocity_m_s, ref.acceleration_m_s2;
  sim::RelativeState Xp;
  sim::RelativeState ep;
  sim::RelativeState dXp_d;
  for (int i = 0; i < 6; ++i) {
    Xp[i] = X[perm_[i]];
    ep[i] = X[perm_[i]] - X_d[perm_[i]];
    dXp_d[i] = dX_d[perm_[i]];
  }
  UnderactuatedOutput out;
  out.surface_m_s = surface_ * ep;  // Eq. 3.19 / 3.26
  Eigen::Vector2d u =
      -(config_.switching_gain_m_s2 * out.surface_m_s / (out.surface_m_s.norm() + delta_m_s_) +
        surface_times_A_ * Xp);  // Eq. 3.33
  if (config_.reference_feedforward) {
    u += surface_ * dXp_d;
  }
  const Eigen::Vector2d u_sat =
      u.cwiseMax(-config_.thrust_limit_m_s2).cwiseMin(config_.thrust_limit_m_s2);  // Eq. 2.27
  const int in_plane_axis = config_.thrust_case == UnderactuatedCase::NoRadialThrust ? 1 : 0;
  out.accel_cmd_m_s2[in_plane_axis] = u_sat[0];
  out.accel_cmd_m_s2[2] = u_sat[1];
  return out;
}

}  // namespace hilstation::controllers
