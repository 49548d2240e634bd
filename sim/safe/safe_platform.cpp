#include "sim/safe/safe_platform.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "sim/common/rk4_integrator.hpp"

namespace hilstation::sim {
namespace {

bool positive_finite(double value) noexcept { return std::isfinite(value) && value > 0.0; }
bool non_negative_finite(double value) noexcept { return std::isfinite(value) && value >= 0.0; }

bool tank_ok(const SafeTankParams& tank) noexcept {
  return positive_finite(tank.volume_m3) && positive_finite(tank.initial_pressure_Pa) &&
         positive_finite(tank.regulator_pressure_Pa) && positive_finite(tank.gas_constant_J_kg_K) &&
         positive_finite(tank.temperature_K);
}

bool disturbance_ok(const SafePlatformParams& p) noexcept {
  return non_negative_finite(p.tether.stiffness_N_m) && non_negative_finite(p.tether.noise_std_N) &&
         p.tether.anchor_I_m.allFinite() && std::isfinite(p.table_tilt_rad) &&
         std::isfinite(p.tilt_azimuth_rad) && non_negative_finite(p.gravity_m_s2);
}

// z component of the planar cross product r x f.
double cross_z(const Eigen::Vector2d& r, const Eigen::Vector2d& f) noexcept {
  return r.x() * f.y() - r.y() * f.x();
}

}  // namespace

SafeThrusterLayout safe_push_layout(double half_side_m, double lever_m) noexcept {
  const double h = half_side_m;
  const double l = lever_m;
  SafeThrusterLayout layout;
  layout[index(SafeThruster::Lt)] = {{-h, l}, {1.0, 0.0}};
  layout[index(SafeThruster::Lb)] = {{-h, -l}, {1.0, 0.0}};
  layout[index(SafeThruster::Rt)] = {{h, l}, {-1.0, 0.0}};
  layout[index(SafeThruster::Rb)] = {{h, -l}, {-1.0, 0.0}};
  layout[index(SafeThruster::Bl)] = {{-l, -h}, {0.0, 1.0}};
  layout[index(SafeThruster::Br)] = {{l, -h}, {0.0, 1.0}};
  layout[index(SafeThruster::Tl)] = {{-l, h}, {0.0, -1.0}};
  layout[index(SafeThruster::Tr)] = {{l, h}, {0.0, -1.0}};
  return layout;
}

SafePlatformParamsStatus check_params(const SafePlatformParams& params) noexcept {
  if (!positive_finite(params.dry_mass_kg) || !positive_finite(params.yaw_inertia_kg_m2)) {
    return SafePlatformParamsStatus::NonPositiveMassOrInertia;
  }
  for (const SafeThrusterMount& mount : params.thrusters) {
    if (!mount.position_B_m.allFinite() || !(std::abs(mount.direction_B.norm() - 1.0) < 1e-9)) {
      return SafePlatformParamsStatus::ThrusterDirectionNotUnit;
    }
  }
  if (!positive_finite(params.nominal_thrust_N) || !positive_finite(params.exhaust_velocity_m_s)) {
    return SafePlatformParamsStatus::NonPositiveThrustOrExhaustVelocity;
  }
  if (!tank_ok(params.tank)) return SafePlatformParamsStatus::BadTank;
  if (!disturbance_ok(params)) return SafePlatformParamsStatus::BadDisturbance;
  return SafePlatformParamsStatus::Ok;
}

Eigen::Matrix2d body_to_table(double theta_rad) noexcept {
  const double c = std::cos(theta_rad);
  const double s = std::sin(theta_rad);
  Eigen::Matrix2d C;
  C << c, -s, s, c;
  return C;
}

SafePlatformModel::SafePlatformModel(const SafePlatformParams& params) : params_(params) {
  assert(check_params(params) == SafePlatformParamsStatus::Ok);
}

SafeState SafePlatformModel::initial_state(const Eigen::Vector2d& position_I_m,
                                           double theta_rad) const noexcept {
  const SafeTankParams& tank = params_.tank;
  SafeState x;
  x.position_I_m = position_I_m;
  x.theta_rad = theta_rad;
  // Ideal gas: m = p V / (R T).
  x.gas_mass_kg =
      tank.initial_pressure_Pa * tank.volume_m3 / (tank.gas_constant_J_kg_K * tank.temperature_K);
  return x;
}

double SafePlatformModel::mass_kg(const SafeState& x) const noexcept {
  return params_.dry_mass_kg + x.gas_mass_kg;
}

double SafePlatformModel::tank_pressure_Pa(double gas_mass_kg) const noexcept {
  const SafeTankParams& tank = params_.tank;
  return std::max(gas_mass_kg, 0.0) * tank.gas_constant_J_kg_K * tank.temperature_K /
         tank.volume_m3;
}

double SafePlatformModel::thrust_per_valve_N(double gas_mass_kg) const noexcept {
  const double p_reg = params_.tank.regulator_pressure_Pa;
  return params_.nominal_thrust_N * std::min(tank_pressure_Pa(gas_mass_kg), p_reg) / p_reg;
}

double SafePlatformModel::mass_flow_per_valve_kg_s(double gas_mass_kg) const noexcept {
  return thrust_per_valve_N(gas_mass_kg) / params_.exhaust_velocity_m_s;
}

SafeWrench SafePlatformModel::thruster_wrench(const ValveMask& open,
                                              double gas_mass_kg) const noexcept {
  const double thrust_N = thrust_per_valve_N(gas_mass_kg);
  SafeWrench wrench;
  for (std::size_t i = 0; i < kSafeThrusterCount; ++i) {
    if (!open[i]) continue;
    const Eigen::Vector2d f_B = thrust_N * params_.thrusters[i].direction_B;
    wrench.force_B_N += f_B;
    wrench.torque_Nm += cross_z(params_.thrusters[i].position_B_m, f_B);
  }
  return wrench;
}

Eigen::Vector2d SafePlatformModel::disturbance_force_I_N(const SafeState& x) const noexcept {
  const SafeTetherParams& tether = params_.tether;
  const Eigen::Vector2d spring_N = tether.stiffness_N_m * (tether.anchor_I_m - x.position_I_m);
  const double tilt_N = mass_kg(x) * params_.gravity_m_s2 * std::sin(params_.table_tilt_rad);
  const Eigen::Vector2d downhill(std::cos(params_.tilt_azimuth_rad),
                                 std::sin(params_.tilt_azimuth_rad));
  return spring_N + tilt_N * downhill;
}

// Thesis §3.3.2.1: Eqs. 3.62-3.63 integrated in the table frame (header comment).
SafeStateDerivative SafePlatformModel::derivatives(double /*t_s*/, const SafeState& x,
                                                   const SafePlatformInput& u) const noexcept {
  const SafeWrench wrench = thruster_wrench(u.valve_open, x.gas_mass_kg);
  const Eigen::Vector2d force_I_N =
      body_to_table(x.theta_rad) * wrench.force_B_N + disturbance_force_I_N(x) + u.extra_force_I_N;
  SafeStateDerivative dx;
  dx.velocity_I_m_s = x.velocity_I_m_s;
  dx.theta_rate_rad_s = x.theta_rate_rad_s;
  dx.accel_I_m_s2 = force_I_N / mass_kg(x);  // m_s r'' = f (Eqs. 3.62-3.63 in S-XY)
  dx.theta_accel_rad_s2 = wrench.torque_Nm / params_.yaw_inertia_kg_m2;
  dx.gas_mass_rate_kg_s =
      -static_cast<double>(u.valve_open.count()) * mass_flow_per_valve_kg_s(x.gas_mass_kg);
  return dx;
}

SafeState SafePlatformModel::step(double t_s, const SafeState& x, const SafePlatformInput& u,
                                  double dt_s) const noexcept {
  const auto f = [&](double t, const SafeState& s) { return derivatives(t, s, u); };
  return Rk4Integrator::step(f, t_s, x, dt_s);
}

Eigen::Vector2d SafePlatformModel::linear_momentum_I(const SafeState& x) const noexcept {
  return mass_kg(x) * x.velocity_I_m_s;
}

double SafePlatformModel::angular_momentum_z(const SafeState& x) const noexcept {
  return mass_kg(x) * cross_z(x.position_I_m, x.velocity_I_m_s) +
         params_.yaw_inertia_kg_m2 * x.theta_rate_rad_s;
}

Eigen::Vector2d sample_tether_noise_I_N(const SafeTetherParams& tether, std::mt19937_64& rng) {
  if (tether.noise_std_N <= 0.0) return Eigen::Vector2d::Zero();
  std::normal_distribution<double> noise(0.0, tether.noise_std_N);
  const double fx = noise(rng);
  const double fy = noise(rng);
  return {fx, fy};
}

}  // namespace hilstation::sim
