#include "controllers/rwa/wheel_bias.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

namespace hilstation::controllers {

WheelVector wheel_bias_rad_s(const WheelDistribution& A,
                             std::span<const sim::WheelMotorParams> motors,
                             std::optional<double> bias_rad_s, GainProfile profile) {
  const int n = A.wheel_count();
  WheelVector floor_rad_s(n);
  for (int i = 0; i < n; ++i) {
    const auto& m = motors[static_cast<std::size_t>(i)];
    floor_rad_s[i] = bias_rad_s                     ? *bias_rad_s
                     : profile == GainProfile::lab ? kBiasOverBandSpeed * m.dead_zone_V /
                                                          m.back_emf_constant_V_s_rad
                                                    : 0.0;
  }
  if (n <= 3 || floor_rad_s.maxCoeff() == 0.0) return floor_rad_s;
  Eigen::Matrix<double, 3, Eigen::Dynamic> AJw = A.matrix().leftCols(n);
  for (int i = 0; i < n; ++i) AJw.col(i) *= motors[static_cast<std::size_t>(i)].rotor_inertia_kg_m2;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(AJw, Eigen::ComputeFullV);
  const Eigen::VectorXd null = svd.matrixV().col(n - 1);
  double scale = 0.0;
  for (int i = 0; i < n; ++i) {
    if (std::abs(null[i]) < 1e-9) return floor_rad_s;  // a wheel outside the null space
    scale = std::max(scale, floor_rad_s[i] / std::abs(null[i]));
  }
  WheelVector bias(n);
  for (int i = 0; i < n; ++i) bias[i] = scale * null[i];
  return bias;
}

double spin_up_voltage_V(const sim::WheelMotorParams& m, double target_rad_s,
                         double speed_rad_s) noexcept {
  constexpr double kProportional_V_s_rad = 0.02;
  // Eqs. 4.24-4.25 in steady state: Ra / Kt (Nc + f |Omega|) holds the wheel against friction.
  const double friction_V = m.armature_resistance_ohm / m.torque_constant_Nm_A *
                            (m.coulomb_friction_Nm + m.viscous_friction_Nm_s_rad * std::abs(target_rad_s));
  return std::clamp(m.back_emf_constant_V_s_rad * target_rad_s + std::copysign(friction_V, target_rad_s) +
                        kProportional_V_s_rad * (target_rad_s - speed_rad_s),
                    -m.voltage_limit_V, m.voltage_limit_V);
}

}  // namespace hilstation::controllers
