#include "sim/attitude/wheel_motor.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#include "sim/common/rk4_integrator.hpp"

namespace hilstation::sim {
namespace {

struct WheelTable41Row {
  double k_V_s_rad;  // Kb = Kt numerically (SI)
  double dead_zone_V;
};

constexpr std::array<WheelTable41Row, 4> kTable41{{
    {0.0082, 1.10},
    {0.0080, 1.15},
    {0.0071, 1.20},
    {0.0075, 1.15},
}};

constexpr double kThesisRotorInertia_kg_m2 = 1e-3;  // Table 4.2
constexpr double kInf = std::numeric_limits<double>::infinity();

double sgn(double x) noexcept { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }  // FLAG-5

// Steps 1-3 of the header: saturation, dead zone, limiter; fills voltage, current, tau_m.
// Inline: the bench wheel's RK4 evaluates it five times a physics step, 20 000 times a second
// of a simulated four-wheel session.
inline WheelMotorOutput drive(const WheelMotorParams& p, double voltage_cmd_V, double Omega,
                       WheelFailure failure) noexcept {
  WheelMotorOutput out;
  const double Ra = p.armature_resistance_ohm;
  const double Kt = p.torque_constant_Nm_A;
  const double Kb = p.back_emf_constant_V_s_rad;
  switch (failure) {
    case WheelFailure::Coasting:
      return out;  // open windings: i_a = 0, tau_m = 0
    case WheelFailure::Shorted:
      out.applied_voltage_V = 0.0;
      out.armature_current_A = (0.0 - Kb * Omega) / Ra;   // Eq. 4.24 with e_a = 0
      out.motor_torque_Nm = Kt * out.armature_current_A;  // Eq. 4.21
      return out;
    case WheelFailure::Healthy:
      break;
  }
  const double e_a = std::clamp(voltage_cmd_V, -p.voltage_limit_V, p.voltage_limit_V);
  if (!(std::abs(e_a) >= p.dead_zone_V) || std::isnan(e_a)) {
    return out;  // inside the dead zone (or NaN command): driver off, windings open
  }
  const double i_a = (e_a - Kb * Omega) / Ra;  // Eq. 4.24 (Eq. 4.22: e_b = Kb Omega)
  const double tau_m = Kt * i_a;               // Eq. 4.21
  if (std::abs(Omega) >= p.speed_limit_rad_s && tau_m * Omega > 0.0) {
    return out;  // speed limiter: no torque that would spin the wheel faster
  }
  out.applied_voltage_V = e_a;
  out.windings_energised = true;
  out.armature_current_A = i_a;
  out.motor_torque_Nm = tau_m;
  return out;
}

}  // namespace

WheelMotorParams wheel_motor_params(int wheel_number, ModelProfile profile) noexcept {
  assert(wheel_number >= 1 && wheel_number <= 4);
  const WheelTable41Row& row = kTable41[static_cast<std::size_t>(wheel_number - 1)];
  WheelMotorParams p;
  p.torque_constant_Nm_A = row.k_V_s_rad;
  p.back_emf_constant_V_s_rad = row.k_V_s_rad;
  p.dead_zone_V = row.dead_zone_V;
  if (profile == ModelProfile::Thesis) {
    p.rotor_inertia_kg_m2 = kThesisRotorInertia_kg_m2;
    p.dead_zone_V = 0.0;
    p.voltage_limit_V = kInf;
    p.speed_limit_rad_s = kInf;
  }
  return p;
}

double friction_torque_Nm(const WheelMotorParams& p, double wheel_speed_rad_s,
                          double drive_torque_Nm) noexcept {
  // Thesis §4.1.6: Coulomb + viscous bearing friction.
  if (wheel_speed_rad_s == 0.0) {
    return std::clamp(drive_torque_Nm, -p.coulomb_friction_Nm, p.coulomb_friction_Nm);
  }
  return p.coulomb_friction_Nm * sgn(wheel_speed_rad_s)      // Eq. 4.25: Nc sgn(s)
         + p.viscous_friction_Nm_s_rad * wheel_speed_rad_s;  // Eq. 4.25: + f s
}

double motor_torque_Nm(const WheelMotorParams& p, double voltage_cmd_V, double wheel_speed_rad_s,
                       WheelFailure failure) noexcept {
  return drive(p, voltage_cmd_V, wheel_speed_rad_s, failure).motor_torque_Nm;
}

WheelMotorOutput wheel_motor(const WheelMotorParams& p, double voltage_cmd_V,
                             double wheel_speed_rad_s, WheelFailure failure) noexcept {
  // Thesis §4.1.6: DC-motor wheel, Eqs. 4.21-4.27.
  WheelMotorOutput out = drive(p, voltage_cmd_V, wheel_speed_rad_s, failure);
  out.friction_torque_Nm = friction_torque_Nm(p, wheel_speed_rad_s, out.motor_torque_Nm);
  out.net_torque_Nm = out.motor_torque_Nm - out.friction_torque_Nm;  // Eq. 4.26
  out.reaction_torque_Nm = -out.net_torque_Nm;                       // Eq. 4.27
  return out;
}

double wheel_accel_rad_s2(const WheelMotorParams& p, double net_torque_Nm,
                          double axis_body_accel_rad_s2) noexcept {
  return net_torque_Nm / p.rotor_inertia_kg_m2 - axis_body_accel_rad_s2;  // S-1
}

bool wheel_sticks_at_rest(const WheelMotorParams& p, double voltage_cmd_V,
                          WheelFailure failure) noexcept {
  return std::abs(motor_torque_Nm(p, voltage_cmd_V, 0.0, failure)) <= p.coulomb_friction_Nm;
}

bool wheel_stops_within_step(const WheelMotorParams& p, double voltage_cmd_V, WheelFailure failure,
                             double before_rad_s, double after_rad_s, double dt_s) noexcept {
  if (!wheel_sticks_at_rest(p, voltage_cmd_V, failure)) {
    return false;
  }
  if (before_rad_s == 0.0 || (before_rad_s > 0.0 && after_rad_s <= 0.0) ||
      (before_rad_s < 0.0 && after_rad_s >= 0.0)) {
    return true;
  }
  const double accel =
      wheel_motor(p, voltage_cmd_V, before_rad_s, failure).net_torque_Nm / p.rotor_inertia_kg_m2;
  return accel * before_rad_s < 0.0 && std::abs(before_rad_s) <= std::abs(accel) * dt_s;
}

double wheel_bench_step(const WheelMotorParams& p, WheelFailure failure, double wheel_speed_rad_s,
                        double voltage_cmd_V, double dt_s) noexcept {
  // wheel_motor's net torque (Eq. 4.26) without the outputs the step does not use.
  const auto f = [&](double /*t_s*/, double Omega) {
    const double tau_m = drive(p, voltage_cmd_V, Omega, failure).motor_torque_Nm;
    return wheel_accel_rad_s2(p, tau_m - friction_torque_Nm(p, Omega, tau_m), 0.0);
  };
  const double old_speed = wheel_speed_rad_s;
  // k1 is the wheel's acceleration at the start of the step, the one wheel_stops_within_step
  // would compute again (net torque / Jw - 0 is net torque / Jw exactly).
  const double accel = f(0.0, old_speed);
  const double new_speed = Rk4Integrator::step_from(f, 0.0, old_speed, accel, dt_s);
  // wheel_stops_within_step's conditions, the cheap ones first: a spinning wheel that keeps its
  // sign and is not decelerating to rest within the step needs no stiction test.
  const bool crosses_zero = old_speed == 0.0 || (old_speed > 0.0 && new_speed <= 0.0) ||
                            (old_speed < 0.0 && new_speed >= 0.0);
  const bool stops = accel * old_speed < 0.0 && std::abs(old_speed) <= std::abs(accel) * dt_s;
  if ((crosses_zero || stops) && wheel_sticks_at_rest(p, voltage_cmd_V, failure)) {
    return 0.0;
  }
  return new_speed;
}

WheelMotorOutput WheelBench::step(double voltage_cmd_V, double dt_s) noexcept {
  const WheelMotorOutput out = wheel_motor(params_, voltage_cmd_V, wheel_speed_rad_s_, failure_);
  wheel_speed_rad_s_ = wheel_bench_step(params_, failure_, wheel_speed_rad_s_, voltage_cmd_V, dt_s);
  return out;
}

}  // namespace hilstation::sim
