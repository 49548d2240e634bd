#include "controllers/rwa/sliding_mode_attitude_controller.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace hilstation::controllers {

double sgn_q4e(double q4e) noexcept { return q4e >= 0.0 ? 1.0 : -1.0; }  // Eq. 4.30

double sgn_sigma(double sigma) noexcept {
  return sigma > 0.0 ? 1.0 : (sigma < 0.0 ? -1.0 : 0.0);
}

double sat_unit(double x) noexcept { return std::clamp(x, -1.0, 1.0); }

Result<SmcGains> SmcGains::make(const SmcConfig& c) {
  const double finite_values[] = {c.alpha_Nm_s, c.beta_1_s, c.b1_1_s,   c.b2_1_Nm,
                                  c.p0_Nm,      c.p1_Nm,    c.rho0,     c.max_dt_s};
  for (const double v : finite_values) {
    if (!std::isfinite(v)) {
      return unexpected(ConfigError::not_finite);
    }
  }
  if (std::isnan(c.rho_max) || std::isnan(c.boundary_layer_rad_s)) {
    return unexpected(ConfigError::not_finite);
  }
  if (!(c.integral_gain_Nm >= 0.0) || !(c.integral_limit_Nm >= 0.0)) {
    return unexpected(ConfigError::gain_negative);
  }
  if (!(c.surface_rate_limit_rad_s > 0.0)) {
    return unexpected(ConfigError::limit_not_positive);
  }
  if (!(c.alpha_Nm_s > 0.0) || !(c.beta_1_s > 0.0) || !(c.b1_1_s > 0.0) || !(c.p0_Nm > 0.0)) {
    return unexpected(ConfigError::gain_not_positive);
  }
  if (c.b2_1_Nm < 0.0 || c.p1_Nm < 0.0 || c.rho0 < 0.0) {
    return unexpected(ConfigError::gain_negative);
  }
  if (c.rho_max < c.rho0) {
    return unexpected(ConfigError::rho_limit_below_rho0);
  }
  if (c.switching == SwitchingFunction::boundary_layer &&
      !(c.boundary_layer_rad_s > 0.0 && std::isfinite(c.boundary_layer_rad_s))) {
    return unexpected(ConfigError::boundary_layer_not_positive);
  }
  if (!(c.max_dt_s > 0.0)) {
    return unexpected(ConfigError::limit_not_positive);
  }
  if (!(c.b1_1_s * c.max_dt_s < 1.0)) {
    return unexpected(ConfigError::adaptation_step_unstable);
  }
  return SmcGains(c);
}

SlidingModeAttitudeController::SlidingModeAttitudeController(
    const SmcGains& gains, const WheelDistribution& A, const WheelDriveStage& drive,
    std::optional<NullSpaceMomentumManager> null_space)
    : gains_(gains),
      A_(A),
      drive_(drive),
      null_space_(std::move(null_space)),
      effectiveness_(all_healthy(A.wheel_count())) {
  assert(drive_.wheel_count() == A_.wheel_count());
  refresh_allocation();
  reset();
}

void SlidingModeAttitudeController::refresh_allocation() noexcept {
  allocator_ = pseudo_inverse_allocator(A_, effectiveness_);
  if (null_space_.has_value()) null_space_projector_ = null_space_->projector(effectiveness_);
}

void SlidingModeAttitudeController::reset() noexcept {
  rho_ = gains_.config().rho0;
  has_previous_ = false;
  previous_saturated_ = false;
  previous_eta_Nm_ = 0.0;
  previous_sigma_norm_rad_s_ = 0.0;
  previous_sigma_B_rad_s_.setZero();
  sigma_integral_rad_.setZero();
  status_ = SmcStatus{};
  status_.profile = gains_.config().profile;
  status_.rho = rho_;
}

void SlidingModeAttitudeController::set_wheel_effectiveness(
    const WheelVector& effectiveness) noexcept {
  assert(effectiveness.size() == A_.wheel_count());
  effectiveness_ = effectiveness.cwiseMax(0.0).cwiseMin(1.0);
  refresh_allocation();
}

AttitudeCommand SlidingModeAttitudeController::update(const AttitudeError& error,
                                                 const WheelVector& wheel_speed_rad_s,
                                                 double dt_s) noexcept {
  // Thesis §4.2: adaptive sliding-mode law (4.29, 4.38-4.40) and Eq. 4.28.
  const SmcConfig& g = gains_.config();
  const int n = A_.wheel_count();
  assert(wheel_speed_rad_s.size() == n);
  if (reject_non_finite_input(status_, error, wheel_speed_rad_s)) return rejected_command(g.profile, n);
  AttitudeCommand command;
  command.profile = g.profile;

  // Adaptation over the elapsed interval, with the sigma and eta held during it.
  status_.first_update = !has_previous_;
  status_.dt_rejected = false;
  status_.dt_clamped = false;
  status_.rho_frozen = false;
  if (has_previous_) {
    double dt = dt_s;
    if (!std::isfinite(dt) || dt <= 0.0) {
      dt = 0.0;
      status_.dt_rejected = true;
      ++status_.dt_rejected_count;
    } else if (dt > g.max_dt_s) {
      dt = g.max_dt_s;
      status_.dt_clamped = true;
      ++status_.dt_clamped_count;
    }
    const double leakage = -g.b1_1_s * rho_;                                 // Eq. 4.40
    double growth = g.b2_1_Nm * previous_eta_Nm_ * previous_sigma_norm_rad_s_;  // Eq. 4.40
    if (g.freeze_rho_when_saturated && previous_saturated_ && growth > 0.0) {
      growth = 0.0;  // anti-windup: conditional integration while a wheel is saturated
      status_.rho_frozen = true;
    }
    rho_ = std::clamp(rho_ + dt * (leakage + growth), 0.0, g.rho_max);  // Eq. 4.40 (Euler)
    // Lab integral term on sigma, integrated (with the previous sigma) only inside the boundary
    // layer, so a slew cannot wind it up, and clamped to integral_limit_Nm.
    if (g.integral_gain_Nm > 0.0) {
      for (int k = 0; k < 3; ++k) {
        if (std::abs(previous_sigma_B_rad_s_(k)) < g.boundary_layer_rad_s) {
          sigma_integral_rad_(k) += dt * previous_sigma_B_rad_s_(k);
        }
      }
      const double limit_rad = g.integral_limit_Nm / g.integral_gain_Nm;
      sigma_integral_rad_ = sigma_integral_rad_.cwiseMax(-limit_rad).cwiseMin(limit_rad);
    }
  }
  status_.rho_at_limit = rho_ >= g.rho_max;

  const Eigen::Vector3d q_e = error.q_e_BBd.head<3>();
  const double s_q4e = sgn_q4e(error.q_e_BBd.w());                              // Eq. 4.30
  // Eq. 4.29; the lab profile caps the rate the surface asks for (surface_rate_limit_rad_s) so
  // that a steep surface for a stiff hold does not demand a slew the wheels cannot store.
  Eigen::Vector3d rate_demand = g.beta_1_s * s_q4e * q_e;
  if (const double norm = rate_demand.norm(); norm > g.surface_rate_limit_rad_s) {
    rate_demand *= g.surface_rate_limit_rad_s / norm;
  }
  const Eigen::Vector3d sigma = error.omega_e_B_rad_s + rate_demand;  // Eq. 4.29

  Eigen::Matrix<double, 6, 1> X;  // Eq. 4.38 (FLAG-11)
  if (g.eta_state == EtaState::thesis_qv_omega_BL) {
    X << error.q_BL.head<3>(), error.omega_BL_B_rad_s;
  } else {
    X << q_e, error.omega_e_B_rad_s;
  }
  const double eta = g.p0_Nm + g.p1_Nm * X.norm();  // Eq. 4.38

  Eigen::Vector3d switching;
  for (int k = 0; k < 3; ++k) {
    switching(k) = g.switching == SwitchingFunction::sign
                       ? sgn_sigma(sigma(k))                          // Eq. 4.39 sgn(sigma)
                       : sat_unit(sigma(k) / g.boundary_layer_rad_s);  // boundary layer option
  }
  // Eq. 4.39 with A^T factored out: u_r = A^T (-alpha sigma - (rho + 1) eta sgn(sigma)).
  const Eigen::Vector3d u_B = -g.alpha_Nm_s * sigma - (rho_ + 1.0) * eta * switching  // Eq. 4.39
                             - g.integral_gain_Nm * sigma_integral_rad_  // lab: not in the thesis
                             + error.feedforward_torque_B_Nm;           // lab: slew guidance

  WheelVector u_r;
  if (g.allocation == Allocation::transpose) {
    u_r = A_.matrix().transpose() * u_B;  // Eq. 4.39: u_r = A^T u_B
  } else {
    u_r = allocate_pseudo_inverse(allocator_, u_B).wheel_torque_Nm;
  }
  if (null_space_.has_value()) {
    u_r += null_space_->torque_Nm(wheel_speed_rad_s, null_space_projector_);
  }

  const WheelDriveOutput drive = drive_.apply(u_r, wheel_speed_rad_s);  // Eq. 4.28 + limits

  command.valid = true;
  command.torque_request_B_Nm = u_B;
  command.wheel_torque_Nm = drive.wheel_torque_Nm;
  command.wheel_voltage_V = drive.wheel_voltage_V;
  command.torque_delivered_B_Nm = A_.matrix() * effectiveness_.asDiagonal() * drive.wheel_torque_Nm;

  status_.sigma_B_rad_s = sigma;
  status_.sigma_norm_rad_s = sigma.norm();
  status_.sgn_q4e = s_q4e;
  status_.eta_Nm = eta;
  status_.rho = rho_;
  status_.torque_saturated = drive.torque_saturated;
  status_.voltage_saturated = drive.voltage_saturated;

  has_previous_ = true;
  previous_eta_Nm_ = eta;
  previous_sigma_norm_rad_s_ = status_.sigma_norm_rad_s;
  previous_sigma_B_rad_s_ = sigma;
  previous_saturated_ = ((drive.torque_saturated | drive.voltage_saturated) & healthy_mask(effectiveness_)).any();
  return command;
}

}  // namespace hilstation::controllers
