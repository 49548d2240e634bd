#pragma once
// Thesis §4.1.6: reaction-wheel DC-motor model (Eqs. 4.21-4.27), Table 4.1 constants,
// Table 4.3 limits, and the wheel failure modes used by the emulator and offline runs.
//
// Sign conventions (spec FLAG-1, S-1): all quantities are about the wheel's own spin axis
// (column i of A). tau_net = tau_m - tau_f accelerates the rotor; tau_rw = -tau_net is the
// reaction the wheel puts on the body (Eq. 4.27). The wheel speed Omega is relative to the body.
//
// What is modelled beyond the printed equations, in the order applied to a voltage command:
//   1. saturation of the command to +-voltage_limit_V (Table 4.3: module runs at 3.5-5 V);
//   2. dead zone (Table 4.1): |e_a| < dead_zone_V after saturation -> the driver does not
//      energise the windings (open circuit, no current, no motor torque); outside the band the
//      voltage is applied unchanged. dead_zone_V = 0 switches it off (thesis numerical model);
//   3. speed limiter (Table 4.3: +-5000 rpm): at |Omega| >= speed_limit_rad_s a motor torque that
//      would spin the wheel faster is cut to zero (braking is still allowed);
//   4. Coulomb friction with stiction at Omega = 0 (Karnopp): at rest the friction balances the
//      motor torque up to Nc, so a wheel at rest with |tau_m| <= Nc stays at rest. Away from 0 it
//      is Eq. 4.25 exactly, with sgn(0) = 0 (FLAG-5).
// The armature inductance La is neglected, as in the thesis (Eq. 4.23 -> 4.24).

#include <limits>

namespace hilstation::sim {

inline constexpr double kRadPerSecPerRpm = 2.0 * 3.14159265358979323846 / 60.0;
// Table 4.3 ratings of the testbed wheels.
inline constexpr double kRatedTorque_Nm = 8.68e-3;
inline constexpr double kRatedSpeed_rad_s = 5000.0 * kRadPerSecPerRpm;

// Which parameter set: the thesis' printed numerical set-up, or a physically consistent lab set.
enum class ModelProfile {
  Thesis,  // Jw = 1e-3 kg m^2 (Table 4.2), no dead zone, no voltage or speed limit
  Lab,     // Jw = 9.93e-6 kg m^2 (from Table 4.3: 5.2 mNms at 5000 rpm), dead zone, limits on
};

enum class WheelFailure {
  Healthy,   // motor driven by the commanded voltage
  Coasting,  // open windings: no current, no motor torque; friction only
  Shorted,  // windings shorted: e_a = 0 at the motor, back-emf braking -Kt Kb Omega / Ra + friction
};

// One wheel. Defaults: wheel 1 of Table 4.1, limits of Table 4.3, Lab-profile rotor inertia.
struct WheelMotorParams {
  double torque_constant_Nm_A = 0.0082;       // Kt (Table 4.1)
  double back_emf_constant_V_s_rad = 0.0082;  // Kb (Table 4.1)
  double armature_resistance_ohm = 0.6;       // Ra (Table 4.1)
  double rotor_inertia_kg_m2 = 9.93e-6;       // Jw, axial (FLAG-2; Table 4.2 prints 1e-3)
  double coulomb_friction_Nm = 7.06e-4;       // Nc (Eq. 4.25)
  double viscous_friction_Nm_s_rad = 1.21e-6 / kRadPerSecPerRpm;  // f = 1.21e-6 Nm/rpm (4.25)
  double dead_zone_V = 1.10;                             // Table 4.1, symmetric band; 0 = off
  double voltage_limit_V = 5.0;                          // Table 4.3; infinity = off
  double speed_limit_rad_s = 5000.0 * kRadPerSecPerRpm;  // Table 4.3; infinity = off

  bool operator==(const WheelMotorParams&) const = default;
};

// Table 4.1 wheel wheel_number (1..4) in the given profile (asserts on a bad number).
WheelMotorParams wheel_motor_params(int wheel_number, ModelProfile profile) noexcept;

// Everything the motor model computes for one wheel at one instant.
struct WheelMotorOutput {
  double applied_voltage_V = 0.0;   // e_a at the windings after saturation and dead zone
  bool windings_energised = false;  // false inside the dead zone, when coasting or shorted
  double armature_current_A = 0.0;  // i_a (Eq. 4.24)
  double motor_torque_Nm = 0.0;     // tau_m (Eq. 4.21), after the speed limiter
  double friction_torque_Nm = 0.0;  // tau_f (Eq. 4.25, stiction at rest)
  double net_torque_Nm = 0.0;       // tau_net = tau_m - tau_f, on the rotor (Eq. 4.26)
  double reaction_torque_Nm = 0.0;  // tau_rw = -tau_net, on the body (Eq. 4.27)

  bool operator==(const WheelMotorOutput&) const = default;
};

// Eq. 4.25 with sgn(0) = 0 for Omega != 0; at Omega == 0 the stiction value
// clamp(drive_torque_Nm, -Nc, Nc), so that the wheel stays at rest unless the drive breaks away.
double friction_torque_Nm(const WheelMotorParams& p, double wheel_speed_rad_s,
                          double drive_torque_Nm) noexcept;

// The motor torque that the command would produce with the wheel at speed Omega (steps 1-3
// above; no friction). Used for the break-away test at Omega = 0.
double motor_torque_Nm(const WheelMotorParams& p, double voltage_cmd_V, double wheel_speed_rad_s,
                       WheelFailure failure) noexcept;

// Eqs. 4.21-4.27 plus the saturation, dead zone, limiter and failure mode described above.
WheelMotorOutput wheel_motor(const WheelMotorParams& p, double voltage_cmd_V,
                             double wheel_speed_rad_s, WheelFailure failure) noexcept;

// S-1: dOmega/dt = tau_net / Jw - a^T domega_BI/dt, where axis_body_accel_rad_s2 = a^T domega_BI/dt
// is the body's angular acceleration about this wheel's axis (0 on a static bench).
double wheel_accel_rad_s2(const WheelMotorParams& p, double net_torque_Nm,
                          double axis_body_accel_rad_s2) noexcept;

// True if a wheel at rest under this command stays at rest (|tau_m(Omega = 0)| <= Nc).
bool wheel_sticks_at_rest(const WheelMotorParams& p, double voltage_cmd_V,
                          WheelFailure failure) noexcept;

// The stiction rule applied after an integration step from speed before to speed after with the
// voltage held for dt_s: true if the wheel should be put at exactly 0, i.e. it cannot break away
// (wheel_sticks_at_rest) and it was at rest, crossed 0, or would reach 0 within dt_s at its
// present deceleration (without the last case RK4 can hover just off 0 for ever).
bool wheel_stops_within_step(const WheelMotorParams& p, double voltage_cmd_V, WheelFailure failure,
                             double before_rad_s, double after_rad_s, double dt_s) noexcept;

// One wheel alone on a static bench (body not rotating), advanced by dt_s with the voltage held
// (zero-order hold), exactly. Between events Eq. 4.26 is linear in Omega,
//   Jw dOmega/dt = (Kt e_a / Ra - Nc s) - (Kt Kb / Ra + f) Omega   (Eqs. 4.21, 4.22, 4.24-4.26,
// s = sgn(Omega); e_a = 0 and no back-emf term in the dead zone or coasting; e_a = 0 with the
// back-emf term when shorted), whose solution over t is Omega + (beta - gamma Omega) t phi / Jw,
// phi = (1 - e^-x) / x, x = gamma t / Jw. The events inside a step are solved for, not sampled:
// Omega reaching 0 (the wheel sticks there if it cannot break away, |tau_m(0)| <= Nc, or
// continues the other way), reaching the speed limit with the motor pushing outward (the
// limiter holds it there: the motor torque is cut just above the limit and restored just below,
// the sliding solution), and, above the limit, the motor torque changing sign. So the result
// does not depend on how a span of time is cut into steps (against the 1 ms RK4 steps it
// replaced: docs/performance.md, "simulate speed"). Construct once per (params, dt_s): the
// decay over a whole step is computed once; a step cut by an event computes its own.
class WheelBenchStep {
 public:
  WheelBenchStep(const WheelMotorParams& p, double dt_s) noexcept;

  // The wheel speed dt_s after wheel_speed_rad_s with voltage_cmd_V held.
  [[nodiscard]] double operator()(WheelFailure failure, double wheel_speed_rad_s,
                                  double voltage_cmd_V) const noexcept {
    return after(failure, wheel_speed_rad_s, voltage_cmd_V, dt_s_);
  }
  // The same after t_s instead (any t_s >= 0; t_s = k dt_s is k steps in one).
  [[nodiscard]] double after(WheelFailure failure, double wheel_speed_rad_s, double voltage_cmd_V,
                             double t_s) const noexcept;

 private:
  // Jw dOmega/dt = beta - gamma Omega on one side of 0, as above, for the drive of a step.
  struct Drive {
    double u_Nm = 0.0;          // motor torque at Omega = 0: Kt e_a / Ra (0 when not driven)
    double k_Nm_s_rad = 0.0;    // back-emf slope of the motor torque: Kt Kb / Ra (0 when open)
    bool limited = false;       // the speed limiter acts (healthy windings, energised)
  };
  [[nodiscard]] Drive drive_of(WheelFailure failure, double voltage_cmd_V) const noexcept;
  // t phi(gamma t / Jw) / Jw: the gain from beta - gamma Omega to the change over t.
  [[nodiscard]] double gain(double gamma, double t_s) const noexcept;

  WheelMotorParams p_;
  double dt_s_;
  double k_Nm_s_rad_;       // Kt Kb / Ra
  double gain_driven_dt_;   // gain(Kt Kb / Ra + f, dt_s)
  double gain_open_dt_;     // gain(f, dt_s)
};

// Stateful convenience wrapper around WheelBenchStep: one wheel stepped by varying dt_s.
class WheelBench {
 public:
  explicit WheelBench(const WheelMotorParams& params, double wheel_speed_rad_s = 0.0) noexcept
      : params_(params), wheel_speed_rad_s_(wheel_speed_rad_s) {}

  // Advances by dt_s with voltage_cmd_V held; returns the motor output at the start of the step.
  WheelMotorOutput step(double voltage_cmd_V, double dt_s) noexcept;

  void set_failure(WheelFailure failure) noexcept { failure_ = failure; }
  [[nodiscard]] WheelFailure failure() const noexcept { return failure_; }
  [[nodiscard]] double wheel_speed_rad_s() const noexcept { return wheel_speed_rad_s_; }
  [[nodiscard]] const WheelMotorParams& params() const noexcept { return params_; }

 private:
  WheelMotorParams params_;
  double wheel_speed_rad_s_;
  WheelFailure failure_ = WheelFailure::Healthy;
};

}  // namespace hilstation::sim
