#pragma once
// Per-wheel voltage-offset observer (lab profile; not in the thesis, docs/thesis-deviations.md).
//
// Why: on the static bench a wheel answers a voltage step with a first-order speed change
// (tau_m = Jw Ra / (Kt Kb) ~ 89 ms for the Lab wheels), so a +0.1 V bias (Eqs. 4.68-4.70) does
// not act as a lasting torque but moves Jw * 0.1 / Kb ~ 1.2e-4 N m s of momentum into the body
// within ~0.1 s: a 4.6 deg/s kick that the attitude law alone only notices after the attitude
// has moved (about 1 deg behind the radio). The tachometer sees the same offset directly, as a
// wheel running off the speed its commands predict.
//
// How: the wheel's own model (sim/wheel_motor.hpp, Eqs. 4.21-4.27 on the bench: dead zone,
// friction, limits) predicts the speed from the commanded voltage plus the estimated offset b;
// each new tachometer sample corrects both (a two-state filter-then-predict observer):
//     e = Omega_meas - Omega_hat;  Omega_hat += L1 e;  b += L2 e;
//     Omega_hat = bench_step(Omega_hat, v_cmd + b, dt)
// L1, L2 place both error poles at p = exp(-2 pi f dt) on the linearised wheel
// (a = exp(-dt / tau_m), g = (1 - a) / Kb per volt):  L1 = 1 - p^2 / a,  L2 = (1 - p)^2 / g.
// At 50 Hz and f = 5 Hz the observer stays stable with the measurement two samples late (the
// radio's round trip), so it needs no model of the delay. The caller subtracts b from the
// voltage it sends; a failed or stuck wheel drives b to its limit, which is harmless (its
// commands do nothing) and visible (a failure indicator).

#include "controllers/controller_types.hpp"
#include "sim/wheel_motor.hpp"

namespace hilstation::controllers {

struct WheelOffsetObserverConfig {
  double bandwidth_Hz = 5.0;    // double error pole; 0 switches the observer off
  double offset_limit_V = 0.5;  // |b| never exceeds this (a larger offset is a failure)
};

class WheelOffsetObserver {
 public:
  // motor: the board's wheel model; dt_s: the control period. Refuses a non-positive dt, a
  // negative or non-finite bandwidth or limit, and a bandwidth at or above the Nyquist rate.
  static Result<WheelOffsetObserver> make(const sim::WheelMotorParams& motor,
                                          const WheelOffsetObserverConfig& config, double dt_s);

  // A fresh tachometer sample (the first one only initialises the predicted speed).
  void correct(double measured_rad_s) noexcept;
  // The command sent this period, as the controller meant it (before any fault downstream);
  // advances the prediction by one period.
  void predict(double commanded_V) noexcept;

  [[nodiscard]] double offset_V() const noexcept { return offset_V_; }
  [[nodiscard]] double predicted_speed_rad_s() const noexcept { return speed_hat_rad_s_; }
  [[nodiscard]] double speed_gain() const noexcept { return l1_; }
  [[nodiscard]] double offset_gain_V_per_rad_s() const noexcept { return l2_; }
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }

 private:
  WheelOffsetObserver() = default;

  sim::WheelMotorParams motor_;
  double dt_s_ = 0.0;
  double l1_ = 0.0, l2_ = 0.0;
  double limit_V_ = 0.0;
  bool enabled_ = false;
  bool initialised_ = false;
  double speed_hat_rad_s_ = 0.0;
  double offset_V_ = 0.0;
};

}  // namespace hilstation::controllers
