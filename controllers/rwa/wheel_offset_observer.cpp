#include "controllers/rwa/wheel_offset_observer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hilstation::controllers {

Result<WheelOffsetObserver> WheelOffsetObserver::make(const sim::WheelMotorParams& motor,
                                                      const WheelOffsetObserverConfig& config,
                                                      double dt_s) {
  if (!std::isfinite(dt_s) || !std::isfinite(config.bandwidth_Hz) ||
      !std::isfinite(config.offset_limit_V)) {
    return unexpected(ConfigError::not_finite);
  }
  if (dt_s <= 0.0 || config.offset_limit_V <= 0.0)
    return unexpected(ConfigError::limit_not_positive);
  if (config.bandwidth_Hz < 0.0) return unexpected(ConfigError::gain_negative);
  if (config.bandwidth_Hz * 2.0 * dt_s >= 1.0)
    return unexpected(ConfigError::bandwidth_above_nyquist);
  const double kt = motor.torque_constant_Nm_A, kb = motor.back_emf_constant_V_s_rad;
  const double ra = motor.armature_resistance_ohm, jw = motor.rotor_inertia_kg_m2;
  if (!(kt > 0.0 && kb > 0.0 && ra > 0.0 && jw > 0.0)) {
    return unexpected(ConfigError::motor_constant_not_positive);
  }
  WheelOffsetObserver o(sim::WheelBenchStep(motor, dt_s));
  o.limit_V_ = config.offset_limit_V;
  o.enabled_ = config.bandwidth_Hz > 0.0;
  if (o.enabled_) {
    const double tau_m_s = jw * ra / (kt * kb);
    const double a = std::exp(-dt_s / tau_m_s);
    const double g = (1.0 - a) / kb;
    const double p = std::exp(-2.0 * std::numbers::pi * config.bandwidth_Hz * dt_s);
    for (std::size_t m = 1; m <= kHistory; ++m) {
      const double am = std::pow(a, static_cast<double>(m));
      const double pm = std::pow(p, static_cast<double>(m));
      const double gm = g * (1.0 - am) / (1.0 - a);
      o.l1_[m] = 1.0 - pm * pm / am;
      o.l2_[m] = (1.0 - pm) * (1.0 - pm) / gm;
    }
  }
  return o;
}

double WheelOffsetObserver::step(double speed_rad_s, double commanded_V) const noexcept {
  return bench_(sim::WheelFailure::Healthy, speed_rad_s, commanded_V + offset_V_);
}

void WheelOffsetObserver::predict(double commanded_V, std::uint16_t seq) noexcept {
  if (!enabled_ || !std::isfinite(commanded_V)) return;
  // Recorded before the first sample too, so that the first answer is placed in time.
  newest_ = sent_count_ == 0 ? 0 : (newest_ + 1) % kHistory;
  sent_count_ = std::min(sent_count_ + 1, kHistory);
  sent_[newest_] =
      SentCommand{.seq = seq, .commanded_V = commanded_V, .speed_before_rad_s = speed_hat_rad_s_};
  if (initialised_) {
    speed_hat_rad_s_ = step(speed_hat_rad_s_, commanded_V);
    placed_age_ = std::min(placed_age_ + 1, kHistory);
  }
}

void WheelOffsetObserver::correct(double measured_rad_s, std::uint16_t ack_seq) noexcept {
  if (!enabled_ || !std::isfinite(measured_rad_s)) return;
  // Commands since ack_seq; age == sent_count_ if it is not in the history.
  std::size_t age = 0;
  while (age < sent_count_ && sent_[(newest_ + kHistory - age) % kHistory].seq != ack_seq) ++age;
  const bool placed = age < sent_count_;
  double speed = measured_rad_s;
  // A sample for a command it did not see (sent before it started, or older than the history
  // after an outage) says nothing about the offset: the voltages that made that speed, and the
  // time it was measured, are not known. It places the speed and leaves the history unaligned,
  // so that the next sample it can place initialises it, as the first sample does (comparing
  // that one with a prediction started from the unplaced speed read 0.1 V of offset out of the
  // pyramid's spin-up).
  if (initialised_ && placed) {
    const double predicted = sent_[(newest_ + kHistory - age) % kHistory].speed_before_rad_s;
    const double innovation = measured_rad_s - predicted;
    // An answer older than (or the same as) the last placed one corrects as one period on.
    const std::size_t m = placed_age_ > age ? placed_age_ - age : 1;
    offset_V_ = std::clamp(offset_V_ + l2_[m] * innovation, -limit_V_, limit_V_);
    speed = predicted + l1_[m] * innovation;
  }
  initialised_ = placed;
  placed_age_ = age;
  if (placed) {
    for (std::size_t k = age + 1; k-- > 0;) {
      SentCommand& c = sent_[(newest_ + kHistory - k) % kHistory];
      c.speed_before_rad_s = speed;
      speed = step(speed, c.commanded_V);
    }
  }
  speed_hat_rad_s_ = speed;
}

}  // namespace hilstation::controllers
