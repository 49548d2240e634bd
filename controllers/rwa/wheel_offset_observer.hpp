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
// How: the wheel's own model (sim/attitude/wheel_motor.hpp, Eqs. 4.21-4.27 on the bench: dead zone,
// friction, limits) predicts the speed from the commanded voltage plus the estimated offset b;
// each new tachometer sample corrects both (a two-state filter-then-predict observer):
//     e = Omega_meas - Omega_hat;  Omega_hat += L1 e;  b += L2 e;
//     Omega_hat = bench_step(Omega_hat, v_cmd + b, dt)
// L1, L2 place both error poles at p = exp(-2 pi f dt) on the linearised wheel
// (a = exp(-dt / tau_m), g = (1 - a) / Kb per volt):  L1 = 1 - p^2 / a,  L2 = (1 - p)^2 / g.
// The tachometer answer to command s (its ack_seq) is the speed the board measured when s
// arrived, one or two periods before the daemon reads it behind the radio. Comparing it with
// the prediction for now would read the wheel's own acceleration as an offset (and spin the
// wheels up behind a 20 ms round trip), so the observer keeps the last kHistory commands with
// the speed it predicted at each, corrects at command s and predicts forward again through the
// commands sent since: the poles above hold whatever the delay. A sample the daemon never sees
// (two answers in one period, of which it reads the newer; a lost one) leaves m > 1 commands
// between two corrections, and the one-period gains on that m-period innovation overshoot (a
// +0.1 V step read as 0.15 V when the first answer to show it was skipped). The gains are those
// of the m-period map instead, a^m for a and g (1 - a^m) / (1 - a) for g, with the poles at p^m:
// the error decays at the same rate per second whichever answers arrive. The caller subtracts b
// from the voltage it sends; a failed or stuck wheel drives b to its limit, which is harmless
// (its commands do nothing) and visible (a failure indicator).

#include <array>
#include <cstddef>
#include <cstdint>

#include "controllers/common/controller_types.hpp"
#include "sim/attitude/wheel_motor.hpp"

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

  // The command sent this period with its sequence number, as the controller meant it (before
  // any fault downstream); advances the prediction by one period.
  void predict(double commanded_V, std::uint16_t seq) noexcept;
  // A fresh tachometer sample, measured when command ack_seq reached the board. The first one
  // it can place in its history only initialises the predicted speed. One for a command older
  // than the history or never seen (a wheel spun up before the observer started) only places
  // the speed, and the next placed one initialises again: comparing either with a prediction
  // read 0.1-0.25 V of offset out of the spin-up at 20 Hz.
  void correct(double measured_rad_s, std::uint16_t ack_seq) noexcept;

  [[nodiscard]] double offset_V() const noexcept { return offset_V_; }
  [[nodiscard]] double predicted_speed_rad_s() const noexcept { return speed_hat_rad_s_; }
  // The gains for corrections one period apart (the design values above).
  [[nodiscard]] double speed_gain() const noexcept { return l1_[1]; }
  [[nodiscard]] double offset_gain_V_per_rad_s() const noexcept { return l2_[1]; }
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }

 private:
  static constexpr std::size_t kHistory = 16;  // commands: 320 ms at 50 Hz
  struct SentCommand {
    std::uint16_t seq = 0;
    double commanded_V = 0.0;
    double speed_before_rad_s = 0.0;  // predicted speed when this command reached the board
  };

  explicit WheelOffsetObserver(const sim::WheelBenchStep& bench) : bench_(bench) {}
  [[nodiscard]] double step(double speed_rad_s, double commanded_V) const noexcept;

  sim::WheelBenchStep bench_;  // the motor model over one period
  // Indexed by m, the commands between two corrections (1..kHistory).
  std::array<double, kHistory + 1> l1_{}, l2_{};
  double limit_V_ = 0.0;
  bool enabled_ = false;
  bool initialised_ = false;
  std::size_t placed_age_ = 0;  // commands since the one the last correction was placed at
  double speed_hat_rad_s_ = 0.0;
  double offset_V_ = 0.0;
  std::array<SentCommand, kHistory> sent_{};
  std::size_t sent_count_ = 0;  // commands in sent_ (<= kHistory)
  std::size_t newest_ = 0;      // index of the newest command in sent_
};

}  // namespace hilstation::controllers
