#pragma once
// Thesis §4.1.2-§4.1.4: rigid spacecraft on a circular orbit with an n-wheel reaction-wheel
// assembly (n = 1..4; the thesis uses 3 or 4), attitude relative to LVLH.
//
// Frames (spec §1): L = LVLH (x along track, y minus orbit normal, z nadir), B = body principal
// axes, N = an inertial frame that coincides with L at t = 0 (L turns relative to N at
// omega_LN = [0, -omega_0, 0] in L, Eq. 4.11). N differs from the thesis' ECI frame I by a
// constant rotation only, so "conserved in N" and "conserved in I" are the same statement.
//
// Equations (FLAG-1 resolved by spec S-1; FLAG-2 by InertiaConvention and per-wheel Jw):
//   H_B      = Js_tot omega_BI + A Jw Omega                         (Eqs. 4.2, 4.3)
//   J domega_BI/dt = -omega_BI x H_B + A tau_rw + tau_e             (Eq. 4.4)
//   dOmega/dt      = -Jw^-1 tau_rw - A^T domega_BI/dt               (S-1 = Eq. 4.5 with sign fixed)
//   dq_BL/dt       = 1/2 Xi(q_BL) (omega_BI - C_BL [0, -omega_0, 0])  (Eqs. 4.7, 4.9, 4.11)
//   tau_e          = tau_g (Eq. 4.12, optional) + k_d tau_d (Eq. 4.13) + extra torque
// with J the inertia of the body without the wheels' axial inertia ("hub") and Js_tot the full
// inertia: J = Js - A Jw A^T, Js_tot = Js (thesis, JsIncludesWheelAxialInertia) or J = Js,
// Js_tot = Js + A Jw A^T (JsExcludesWheelAxialInertia). Both are exact rigid-body models; they
// differ only in what the printed Table 4.2 inertia is taken to mean.
//
// Two ways to drive the wheels (SpacecraftInput::drive):
//   ReactionTorque (HIL): tau_rw is given (the daemon differentiates tachometer speeds). Omega is
//     still integrated by S-1; the daemon may overwrite wheel_speed_rad_s with measured speeds.
//   Voltage (offline, emulator): tau_rw comes from the DC-motor model of sim/attitude/wheel_motor.hpp.
//
// derivatives() is pure, noexcept and does not allocate (fixed and max-size Eigen types).

#include <Eigen/Core>
#include <array>

#include "sim/attitude/disturbances.hpp"
#include "sim/attitude/wheel_motor.hpp"
#include "sim/common/quaternion.hpp"

namespace hilstation::sim {

inline constexpr int kMaxWheels = 4;
using WheelVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxWheels, 1>;
using WheelAxes_B = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxWheels>;  // A, 3 x n

enum class InertiaConvention {
  JsIncludesWheelAxialInertia,  // thesis Eq. 4.2: J = Js - A Jw A^T
  JsExcludesWheelAxialInertia,  // J = Js; the wheels' axial inertia comes on top
};

enum class WheelDrive {
  ReactionTorque,  // HIL: SpacecraftInput::reaction_torque_Nm is tau_rw
  Voltage,         // offline: SpacecraftInput::voltage_V through the DC-motor model
};

struct DisturbanceParams {
  bool gravity_gradient = true;                  // Eq. 4.12
  double sinusoid_scale = kLabDisturbanceScale;  // k_d multiplying Eq. 4.13 (FLAG-4)
};

struct SpacecraftParams {
  // Js, Table 4.2 (principal axes; wheels included under the thesis convention).
  Eigen::Matrix3d inertia_B_kg_m2 = Eigen::Vector3d(0.0015, 0.0017, 0.0020).asDiagonal();
  // A: column i is wheel i's unit spin axis in B. The number of columns is n.
  WheelAxes_B wheel_axes_B = WheelAxes_B::Identity(3, 3);
  // Wheel i uses wheels[i] (its rotor_inertia_kg_m2 is Jw_i). Entries beyond n are unused.
  std::array<WheelMotorParams, kMaxWheels> wheels = {
      wheel_motor_params(1, ModelProfile::Lab), wheel_motor_params(2, ModelProfile::Lab),
      wheel_motor_params(3, ModelProfile::Lab), wheel_motor_params(4, ModelProfile::Lab)};
  InertiaConvention inertia_convention = InertiaConvention::JsIncludesWheelAxialInertia;
  // omega_0 (Eq. 4.11) of Table 4.2, 1.10682e-3 rad/s. 0 makes L inertial (bench tests).
  double orbit_rate_rad_s = circular_orbit_rate_rad_s(kEarthGravParam_m3_s2, kThesisOrbitRadius_m);
  DisturbanceParams disturbance;
};

// The thesis (Table 4.2 wheels Jw = 1e-3, k_d = 1) or lab (Jw = 9.93e-6, limits, dead zone,
// k_d = 1e-3) parameter set for wheel axes A. Note: the thesis set with A1 or A2 fails
// check_params() (J indefinite or singular, FLAG-2); pick Lab or JsExcludesWheelAxialInertia.
SpacecraftParams spacecraft_params(ModelProfile profile, const WheelAxes_B& wheel_axes_B);

enum class SpacecraftParamsStatus {
  Ok,
  BadWheelCount,               // n outside 1..kMaxWheels
  WheelAxisNotUnit,            // a column of A is not a unit vector (1e-9)
  NonPositiveWheelInertia,     // some Jw_i <= 0 or not finite
  InertiaNotSymmetric,         // Js != Js^T
  InertiaNotPositiveDefinite,  // J (hub) is not positive definite (FLAG-2)
};

[[nodiscard]] SpacecraftParamsStatus check_params(const SpacecraftParams& params);
// What is wrong, for an error message; the caller adds how to fix it in its own terms.
[[nodiscard]] const char* to_string(SpacecraftParamsStatus status) noexcept;

struct SpacecraftState {
  Quaternion q_BL = quat_identity();                           // attitude of B relative to L
  Eigen::Vector3d omega_BI_B_rad_s = Eigen::Vector3d::Zero();  // body rate relative to inertial
  WheelVector wheel_speed_rad_s = WheelVector::Zero(3);        // Omega, relative to B, size n
};

struct StateDerivative {
  Quaternion q_BL_dot = Quaternion::Zero();
  Eigen::Vector3d omega_BI_B_dot_rad_s2 = Eigen::Vector3d::Zero();
  WheelVector wheel_accel_rad_s2 = WheelVector::Zero(3);
};

// Vector-space operations so that Rk4Integrator can step SpacecraftState directly.
inline StateDerivative operator+(const StateDerivative& a, const StateDerivative& b) noexcept {
  return {a.q_BL_dot + b.q_BL_dot, a.omega_BI_B_dot_rad_s2 + b.omega_BI_B_dot_rad_s2,
          a.wheel_accel_rad_s2 + b.wheel_accel_rad_s2};
}
inline StateDerivative operator*(double h, const StateDerivative& d) noexcept {
  return {h * d.q_BL_dot, h * d.omega_BI_B_dot_rad_s2, h * d.wheel_accel_rad_s2};
}
inline SpacecraftState operator+(const SpacecraftState& x, const StateDerivative& dx) noexcept {
  return {x.q_BL + dx.q_BL_dot, x.omega_BI_B_rad_s + dx.omega_BI_B_dot_rad_s2,
          x.wheel_speed_rad_s + dx.wheel_accel_rad_s2};
}

// Held constant over one step. Wheel vectors must have at least n entries (the first n are used).
struct SpacecraftInput {
  WheelDrive drive = WheelDrive::Voltage;
  WheelVector reaction_torque_Nm = WheelVector::Zero(kMaxWheels);  // tau_rw (ReactionTorque)
  WheelVector voltage_V = WheelVector::Zero(kMaxWheels);           // e_a command (Voltage)
  std::array<WheelFailure, kMaxWheels> failure{};                  // Voltage mode only
  // gamma_i in [0, 1] (spec §8.1, FLAG-8 option a): the wheel delivers (1 - gamma_i) of its
  // reaction torque to body and rotor alike. Voltage mode only.
  WheelVector loss_of_effectiveness = WheelVector::Zero(kMaxWheels);
  Eigen::Vector3d extra_torque_B_Nm = Eigen::Vector3d::Zero();  // added to tau_e
};

// L relative to N at time t: C_LN(t) = Ry(-omega_0 t) (passive), so v_L = C_LN v_N.
Eigen::Matrix3d dcm_LN(double t_s, double orbit_rate_rad_s) noexcept;

class SpacecraftModel {
 public:
  // params must pass check_params() (asserted): validate configuration first.
  explicit SpacecraftModel(const SpacecraftParams& params);

  [[nodiscard]] const SpacecraftParams& params() const noexcept { return params_; }
  [[nodiscard]] int wheel_count() const noexcept { return n_; }
  // J of Eq. 4.4 (body without the wheels' axial inertia).
  [[nodiscard]] const Eigen::Matrix3d& hub_inertia_B_kg_m2() const noexcept { return J_hub_; }
  // Full inertia, H_B = total * omega_BI + A Jw Omega.
  [[nodiscard]] const Eigen::Matrix3d& total_inertia_B_kg_m2() const noexcept { return J_tot_; }
  [[nodiscard]] const WheelVector& wheel_inertia_kg_m2() const noexcept { return Jw_; }

  // Body at rest relative to L (omega_BL = 0, so omega_BI = omega_LI), wheels at rest: Eq. 4.59.
  [[nodiscard]] SpacecraftState state_held_in_lvlh(const Quaternion& q_BL) const noexcept;

  // Thesis §4.1.2-§4.1.3: the state derivative (see the header comment).
  [[nodiscard]] StateDerivative derivatives(double t_s, const SpacecraftState& x,
                                            const SpacecraftInput& u) const noexcept;

  // One RK4 step with u held, then q renormalised and the stiction rule of wheel_motor.hpp
  // applied to wheels at or through Omega = 0 (momentum-preserving: the body takes the change).
  [[nodiscard]] SpacecraftState step(double t_s, const SpacecraftState& x, const SpacecraftInput& u,
                                     double dt_s) const noexcept;
  // `count` such steps from t_s (step k at t_s + k dt_s), the same numbers as calling step() for
  // each; the disturbance's sines of a stage time are computed once, however many stages of
  // consecutive steps share that time.
  [[nodiscard]] SpacecraftState steps(double t_s, const SpacecraftState& x, const SpacecraftInput& u,
                                      double dt_s, int count) const noexcept;

  // tau_rw (n) that derivatives() applies for this state and input (Eq. 4.27 in Voltage mode).
  [[nodiscard]] WheelVector reaction_torque_Nm(const SpacecraftState& x,
                                               const SpacecraftInput& u) const noexcept;
  // tau_e from the configured disturbances (Eqs. 4.12, 4.13), without extra_torque_B_Nm.
  [[nodiscard]] Eigen::Vector3d disturbance_torque_B_Nm(double t_s,
                                                        const SpacecraftState& x) const noexcept;
  // omega_BL = omega_BI - omega_LI (Eq. 4.9).
  [[nodiscard]] Eigen::Vector3d omega_BL_B_rad_s(const SpacecraftState& x) const noexcept;

  // Total angular momentum (body + wheels) in B and in the inertial frame N.
  [[nodiscard]] Eigen::Vector3d angular_momentum_B(const SpacecraftState& x) const noexcept;
  [[nodiscard]] Eigen::Vector3d angular_momentum_N(double t_s,
                                                   const SpacecraftState& x) const noexcept;
  // T = 1/2 w^T J w + 1/2 sum Jw_i (Omega_i + a_i^T w)^2, w = omega_BI.
  [[nodiscard]] double kinetic_energy_J(const SpacecraftState& x) const noexcept;

 private:
  class WaveCache;
  [[nodiscard]] StateDerivative derivatives(double t_s, const SpacecraftState& x,
                                            const SpacecraftInput& u, WaveCache& waves) const noexcept;
  [[nodiscard]] SpacecraftState step(double t_s, const SpacecraftState& x, const SpacecraftInput& u,
                                     double dt_s, WaveCache& waves) const noexcept;
  [[nodiscard]] Eigen::Vector3d disturbance_torque_B_Nm(double t_s, const Eigen::Matrix3d& C_BL,
                                                        const Eigen::Vector3d& omega_BL_B_rad_s,
                                                        WaveCache& waves) const noexcept;

  SpacecraftParams params_;
  int n_;
  Eigen::Matrix3d J_hub_;
  Eigen::Matrix3d J_hub_inv_;
  Eigen::Matrix3d J_tot_;
  Eigen::Matrix3d J_tot_inv_;
  WheelVector Jw_;
};

}  // namespace hilstation::sim
