#include "sim/attitude/wheel_motor.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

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
// Inline: the voltage-driven spacecraft's RK4 evaluates it for every wheel at every stage.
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

WheelBenchStep::WheelBenchStep(const WheelMotorParams& p, double dt_s) noexcept
    : p_(p),
      dt_s_(dt_s),
      k_Nm_s_rad_(p.torque_constant_Nm_A * p.back_emf_constant_V_s_rad / p.armature_resistance_ohm),
      gain_driven_dt_(gain(k_Nm_s_rad_ + p.viscous_friction_Nm_s_rad, dt_s)),
      gain_open_dt_(gain(p.viscous_friction_Nm_s_rad, dt_s)) {
  assert(p.rotor_inertia_kg_m2 > 0.0 && dt_s >= 0.0);
}

double WheelBenchStep::gain(double gamma, double t_s) const noexcept {
  const double x = gamma * t_s / p_.rotor_inertia_kg_m2;
  return x > 0.0 ? -std::expm1(-x) / gamma : t_s / p_.rotor_inertia_kg_m2;
}

WheelBenchStep::Drive WheelBenchStep::drive_of(WheelFailure failure,
                                               double voltage_cmd_V) const noexcept {
  // tau_m = u - k Omega (Eqs. 4.21, 4.22, 4.24): u from the drive at rest (saturation, dead zone),
  // k = Kt Kb / Ra while the windings carry current (driven, or shorted: e_a = 0).
  const WheelMotorOutput at_rest = drive(p_, voltage_cmd_V, 0.0, failure);
  const bool back_emf = at_rest.windings_energised || failure == WheelFailure::Shorted;
  return {.u_Nm = at_rest.motor_torque_Nm,
          .k_Nm_s_rad = back_emf ? k_Nm_s_rad_ : 0.0,
          .limited = at_rest.windings_energised};
}

double WheelBenchStep::after(WheelFailure failure, double wheel_speed_rad_s,
                             double voltage_cmd_V, double t_s) const noexcept {
  // Thesis §4.1.6: Eq. 4.26 on a static bench, solved exactly between the events of the header.
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  constexpr int kMaxEvents = 8;  // a step crosses at most 0, the limit and tau_m = 0 above it
  const Drive d = drive_of(failure, voltage_cmd_V);
  const double Nc = p_.coulomb_friction_Nm;
  const double f = p_.viscous_friction_Nm_s_rad;
  const double L = p_.speed_limit_rad_s;
  double Omega = wheel_speed_rad_s;
  for (int event = 0; event < kMaxEvents; ++event) {
    if (Omega == 0.0 && std::abs(d.u_Nm) <= Nc) return 0.0;  // stiction: it cannot break away
    const double s = Omega != 0.0 ? sgn(Omega) : sgn(d.u_Nm);
    const double speed = s * Omega;                       // |Omega|
    const double tau_m = d.u_Nm - d.k_Nm_s_rad * Omega;  // Eqs. 4.21, 4.24
    bool motor = true;
    double boundary = kNone;
    if (d.limited && speed >= L && tau_m * s > 0.0) {  // the limiter: no torque that spins it faster
      if (speed > L) {
        motor = false;  // cut: friction brings it back to the limit
        boundary = s * L;
      } else if ((tau_m - Nc * s - f * Omega) * s > 0.0) {
        return Omega;  // at the limit and driven outward: held there
      }
    }
    const double k = motor ? d.k_Nm_s_rad : 0.0;
    const double beta = (motor ? d.u_Nm : 0.0) - Nc * s;  // Eq. 4.25: - Nc sgn(Omega)
    const double gamma = k + f;                           // Eq. 4.25: - f Omega
    const double rate = beta - gamma * Omega;             // Jw dOmega/dt, Eq. 4.26
    if (rate == 0.0) return Omega;
    if (std::isnan(boundary)) {
      if (rate * s < 0.0) {
        // Towards 0: reached if the equilibrium beta / gamma lies beyond it (or there is none).
        if (gamma == 0.0 || beta * s < 0.0) boundary = 0.0;
        // Braking above the limit: tau_m turns outward at u / k, before the limit.
        if (motor && d.limited && speed > L && d.u_Nm * s > L * d.k_Nm_s_rad) {
          boundary = d.u_Nm / d.k_Nm_s_rad;
        }
      } else if (d.limited && speed < L && (gamma == 0.0 || beta * s > gamma * L)) {
        boundary = s * L;  // outwards, and the equilibrium lies beyond the limit
      }
    }
    const auto solution = [&](double t) {
      const double g = t == dt_s_ ? (k > 0.0 ? gain_driven_dt_ : gain_open_dt_) : gain(gamma, t);
      return Omega + rate * g;
    };
    if (std::isnan(boundary)) return solution(t_s);
    const double t_b = gamma > 0.0 ? p_.rotor_inertia_kg_m2 / gamma *
                                         std::log(rate / (beta - gamma * boundary))
                                   : p_.rotor_inertia_kg_m2 * (boundary - Omega) / beta;
    if (!(t_b < t_s)) return solution(t_s);
    Omega = boundary;
    t_s -= t_b;
  }
  return Omega;
}

WheelMotorOutput WheelBench::step(double voltage_cmd_V, double dt_s) noexcept {
  const WheelMotorOutput out = wheel_motor(params_, voltage_cmd_V, wheel_speed_rad_s_, failure_);
  wheel_speed_rad_s_ = WheelBenchStep(params_, dt_s)(failure_, wheel_speed_rad_s_, voltage_cmd_V);
  return out;
}

}  // namespace hilstation::sim
