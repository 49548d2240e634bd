#pragma once
// Thesis §3.3.2.1: the SAFE air-bed platform, a planar rigid body on the 3 m x 2 m glass table
// (3 DOF: X, Y, theta), pushed by eight on/off cold-gas thrusters fed from the 0.91 L tank.
//
// The state is integrated in the inertial table frame S-XY:
//   m_s d2r/dt2 = C(theta) f_B + f_tether + f_tilt + f_extra,   I_z d2theta/dt2 = tau_B
// with C(theta) the body-to-table rotation. Written in the rotating body frame S-xy this is
// exactly Eqs. 3.57-3.63 (tests/sim/safe/safe_platform_test.cpp checks Eqs. 3.62-3.63 by finite
// differences); integrating in the table frame avoids the fictitious terms.
//
// Everything the thesis does not give (mass, inertia, thruster geometry, thrust, tank pressure,
// tether, tilt; spec G8, G9, G12, G13) is a documented assumption: docs/thesis-deviations.md,
// "SAFE platform (ch3 §3.3)".
//
// Thruster layout ("push", spec §10.6 name decoding): body x to the right, y to the top, the
// platform a square of half side h. The L-side pair (Lt, Lb) sits at x = -h, y = +-l and pushes
// towards +x; R (Rt, Rb) at x = +h pushes towards -x; B (Bl, Br) at y = -h, x = -+l pushes +y;
// T (Tl, Tr) at y = +h pushes -y. Each pair of the firing table gives a pure force; a diagonal
// pair (Lt + Rb, ...) gives a pure couple of 2 l F.
//
// Tank: isothermal ideal gas, p = m_gas R T / V, through a regulator set to p_reg. Each open valve
// gives F = F_nom min(p, p_reg) / p_reg and uses m_dot = F / v_e (constant effective exhaust
// velocity), so the thrust is constant while the tank is above p_reg and falls with it below.
//
// derivatives() and step() are pure, noexcept and do not allocate.

#include <Eigen/Core>
#include <array>
#include <random>

#include "sim/safe/valve_bank.hpp"

namespace hilstation::sim {

struct SafeThrusterMount {
  Eigen::Vector2d position_B_m = Eigen::Vector2d::Zero();  // from the centre of mass
  Eigen::Vector2d direction_B = Eigen::Vector2d::UnitX();  // unit direction of the force
};
using SafeThrusterLayout = std::array<SafeThrusterMount, kSafeThrusterCount>;

// The push layout of the header comment, indexed by SafeThruster.
SafeThrusterLayout safe_push_layout(double half_side_m, double lever_m) noexcept;

struct SafeTankParams {
  double volume_m3 = 0.91e-3;             // §3.3.1: 0.91 L on the platform
  double initial_pressure_Pa = 20.7e6;    // assumption: 3000 psi high-pressure air tank
  double regulator_pressure_Pa = 0.55e6;  // assumption: 80 psi to the Clippard valves
  double gas_constant_J_kg_K = 287.05;    // dry air
  double temperature_K = 293.15;          // isothermal
};

// The air-supply tether (spec G12): a hose from a boom above the anchor point, a linear spring
// toward the anchor, plus a random force the caller samples (sample_tether_noise_I_N) and holds.
struct SafeTetherParams {
  Eigen::Vector2d anchor_I_m = Eigen::Vector2d::Zero();
  double stiffness_N_m = 0.0;
  double noise_std_N = 0.0;  // per table axis
};

struct SafePlatformParams {
  double dry_mass_kg = 12.0;        // assumption (spec G8); the gas adds to it
  double yaw_inertia_kg_m2 = 0.32;  // 12 kg square of 0.4 m side: m (a^2 + b^2) / 12
  SafeThrusterLayout thrusters = safe_push_layout(0.20, 0.15);
  double nominal_thrust_N = 0.05;       // per valve at regulator pressure (spec G9)
  double exhaust_velocity_m_s = 450.0;  // cold air, Isp ~ 46 s
  SafeTankParams tank;
  SafeTetherParams tether;
  double table_tilt_rad = 0.0;    // residual tilt (spec G13): m g sin(tilt) downhill
  double tilt_azimuth_rad = 0.0;  // downhill direction in the table frame
  double gravity_m_s2 = 9.80665;
};

enum class SafePlatformParamsStatus {
  Ok,
  NonPositiveMassOrInertia,
  ThrusterDirectionNotUnit,
  NonPositiveThrustOrExhaustVelocity,
  BadTank,         // volume, pressures, R or T not positive and finite
  BadDisturbance,  // tether stiffness or noise negative, tilt not finite
};

[[nodiscard]] SafePlatformParamsStatus check_params(const SafePlatformParams& params) noexcept;

struct SafeState {
  Eigen::Vector2d position_I_m = Eigen::Vector2d::Zero();  // X, Y on the table
  double theta_rad = 0.0;                                  // body x from table X
  Eigen::Vector2d velocity_I_m_s = Eigen::Vector2d::Zero();
  double theta_rate_rad_s = 0.0;
  double gas_mass_kg = 0.0;  // air left in the tank
};

struct SafeStateDerivative {
  Eigen::Vector2d velocity_I_m_s = Eigen::Vector2d::Zero();
  double theta_rate_rad_s = 0.0;
  Eigen::Vector2d accel_I_m_s2 = Eigen::Vector2d::Zero();
  double theta_accel_rad_s2 = 0.0;
  double gas_mass_rate_kg_s = 0.0;
};

// Vector-space operations so that Rk4Integrator can step SafeState directly.
inline SafeStateDerivative operator+(const SafeStateDerivative& a,
                                     const SafeStateDerivative& b) noexcept {
  return {a.velocity_I_m_s + b.velocity_I_m_s, a.theta_rate_rad_s + b.theta_rate_rad_s,
          a.accel_I_m_s2 + b.accel_I_m_s2, a.theta_accel_rad_s2 + b.theta_accel_rad_s2,
          a.gas_mass_rate_kg_s + b.gas_mass_rate_kg_s};
}
inline SafeStateDerivative operator*(double h, const SafeStateDerivative& d) noexcept {
  return {h * d.velocity_I_m_s, h * d.theta_rate_rad_s, h * d.accel_I_m_s2,
          h * d.theta_accel_rad_s2, h * d.gas_mass_rate_kg_s};
}
inline SafeState operator+(const SafeState& x, const SafeStateDerivative& dx) noexcept {
  return {x.position_I_m + dx.velocity_I_m_s, x.theta_rad + dx.theta_rate_rad_s,
          x.velocity_I_m_s + dx.accel_I_m_s2, x.theta_rate_rad_s + dx.theta_accel_rad_s2,
          x.gas_mass_kg + dx.gas_mass_rate_kg_s};
}

// Held constant over one step.
struct SafePlatformInput {
  ValveMask valve_open;                                       // from ValveBank::step
  Eigen::Vector2d extra_force_I_N = Eigen::Vector2d::Zero();  // e.g. the tether noise sample
};

struct SafeWrench {
  Eigen::Vector2d force_B_N = Eigen::Vector2d::Zero();
  double torque_Nm = 0.0;
};

// C(theta): body components -> table components.
Eigen::Matrix2d body_to_table(double theta_rad) noexcept;

class SafePlatformModel {
 public:
  // params must pass check_params() (asserted).
  explicit SafePlatformModel(const SafePlatformParams& params);

  [[nodiscard]] const SafePlatformParams& params() const noexcept { return params_; }

  // At rest at (position, theta) with a full tank.
  [[nodiscard]] SafeState initial_state(const Eigen::Vector2d& position_I_m,
                                        double theta_rad) const noexcept;
  [[nodiscard]] double mass_kg(const SafeState& x) const noexcept;
  [[nodiscard]] double tank_pressure_Pa(double gas_mass_kg) const noexcept;
  [[nodiscard]] double thrust_per_valve_N(double gas_mass_kg) const noexcept;
  [[nodiscard]] double mass_flow_per_valve_kg_s(double gas_mass_kg) const noexcept;

  // Body force and torque of the open valves at this tank state.
  [[nodiscard]] SafeWrench thruster_wrench(const ValveMask& open,
                                           double gas_mass_kg) const noexcept;
  // Tether spring + table tilt, in table components (no torque: both act at the centre).
  [[nodiscard]] Eigen::Vector2d disturbance_force_I_N(const SafeState& x) const noexcept;

  // Thesis §3.3.2.1 (Eqs. 3.57-3.63 in the table frame): the state derivative.
  [[nodiscard]] SafeStateDerivative derivatives(double t_s, const SafeState& x,
                                                const SafePlatformInput& u) const noexcept;
  // One RK4 step (sim/common/rk4_integrator.hpp) with u held.
  [[nodiscard]] SafeState step(double t_s, const SafeState& x, const SafePlatformInput& u,
                               double dt_s) const noexcept;

  // m v and the angular momentum about the table origin, m (X Vy - Y Vx) + I_z theta_rate.
  [[nodiscard]] Eigen::Vector2d linear_momentum_I(const SafeState& x) const noexcept;
  [[nodiscard]] double angular_momentum_z(const SafeState& x) const noexcept;

 private:
  SafePlatformParams params_;
};

// One tether noise force (independent normal per axis, params.tether.noise_std_N).
Eigen::Vector2d sample_tether_noise_I_N(const SafeTetherParams& tether, std::mt19937_64& rng);

}  // namespace hilstation::sim
