#include "sim/attitude/spacecraft.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <array>
#include <cassert>
#include <cmath>

#include "sim/common/rk4_integrator.hpp"

namespace hilstation::sim {
namespace {

constexpr double kAxisNormTolerance = 1e-9;
constexpr double kSymmetryTolerance = 1e-12;
constexpr double kMinInertiaEigenRatio = 1e-6;

Eigen::Matrix3d hub_inertia(const SpacecraftParams& p, const WheelVector& Jw) {
  const WheelAxes_B& A = p.wheel_axes_B;
  switch (p.inertia_convention) {
    case InertiaConvention::JsIncludesWheelAxialInertia:
      return p.inertia_B_kg_m2 - A * Jw.asDiagonal() * A.transpose();  // Eq. 4.2: J = Js - A Jw A^T
    case InertiaConvention::JsExcludesWheelAxialInertia:
      return p.inertia_B_kg_m2;
  }
  return p.inertia_B_kg_m2;
}

WheelVector wheel_inertias(const SpacecraftParams& p) {
  const auto n = p.wheel_axes_B.cols();
  WheelVector Jw(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Jw(i) = p.wheels[static_cast<std::size_t>(i)].rotor_inertia_kg_m2;
  }
  return Jw;
}

}  // namespace

SpacecraftParams spacecraft_params(ModelProfile profile, const WheelAxes_B& wheel_axes_B) {
  SpacecraftParams p;
  p.wheel_axes_B = wheel_axes_B;
  for (int i = 0; i < kMaxWheels; ++i) {
    p.wheels[static_cast<std::size_t>(i)] = wheel_motor_params(i + 1, profile);
  }
  p.disturbance.sinusoid_scale =
      profile == ModelProfile::Thesis ? kThesisDisturbanceScale : kLabDisturbanceScale;
  return p;
}

const char* to_string(SpacecraftParamsStatus status) noexcept {
  switch (status) {
    case SpacecraftParamsStatus::Ok: return "ok";
    case SpacecraftParamsStatus::BadWheelCount: return "wheel count out of range";
    case SpacecraftParamsStatus::WheelAxisNotUnit: return "a wheel axis is not a unit vector";
    case SpacecraftParamsStatus::NonPositiveWheelInertia: return "a wheel inertia is <= 0";
    case SpacecraftParamsStatus::InertiaNotSymmetric: return "inertia is not symmetric";
    case SpacecraftParamsStatus::InertiaNotPositiveDefinite:
      return "J = Js - A Jw A^T is not positive definite (thesis FLAG-2: Table 4.2's "
             "Jw = 1e-3 kg m^2 cannot be integrated with this wheel set)";
  }
  return "unknown";
}

SpacecraftParamsStatus check_params(const SpacecraftParams& params) {
  const auto n = params.wheel_axes_B.cols();
  if (n < 1 || n > kMaxWheels) {
    return SpacecraftParamsStatus::BadWheelCount;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(std::abs(params.wheel_axes_B.col(i).norm() - 1.0) <= kAxisNormTolerance)) {
      return SpacecraftParamsStatus::WheelAxisNotUnit;
    }
    const double Jw = params.wheels[static_cast<std::size_t>(i)].rotor_inertia_kg_m2;
    if (!(Jw > 0.0) || !std::isfinite(Jw)) {
      return SpacecraftParamsStatus::NonPositiveWheelInertia;
    }
  }
  const Eigen::Matrix3d& Js = params.inertia_B_kg_m2;
  if (!((Js - Js.transpose()).cwiseAbs().maxCoeff() <= kSymmetryTolerance * Js.norm())) {
    return SpacecraftParamsStatus::InertiaNotSymmetric;
  }
  const Eigen::Matrix3d J = hub_inertia(params, wheel_inertias(params));
  // Relative test: a J that is singular in exact arithmetic (A2 with Jw = 1e-3) must fail too.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (J + J.transpose()));
  const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  if (eig.info() != Eigen::Success || !(lambda(0) > kMinInertiaEigenRatio * lambda(2))) {
    return SpacecraftParamsStatus::InertiaNotPositiveDefinite;
  }
  return SpacecraftParamsStatus::Ok;
}

Eigen::Matrix3d dcm_LN(double t_s, double orbit_rate_rad_s) noexcept {
  // omega_LN = [0, -omega_0, 0] in L (Eq. 4.11) => C_LN = Ry(-omega_0 t), passive.
  return dcm_from_quat(quat_from_axis_angle(Eigen::Vector3d::UnitY(), -orbit_rate_rad_s * t_s));
}

// The sines of Eq. 4.13 at the last two stage times asked for. RK4 asks for t, t + h/2 twice and
// t + h, and the next step starts where this one ends: two of the four stage times of a step
// are new. Keyed by the exact time, so a hit returns the very numbers a fresh evaluation gives.
class SpacecraftModel::WaveCache {
 public:
  const Eigen::Vector3d& at(double t_s) noexcept {
    for (Entry& e : entries_) {
      if (e.valid && e.t_s == t_s) return e.waves;
    }
    Entry& e = entries_[next_];
    next_ = 1 - next_;
    e = {true, t_s, disturbance_waves(t_s)};
    return e.waves;
  }

 private:
  struct Entry {
    bool valid = false;
    double t_s = 0.0;
    Eigen::Vector3d waves;
  };
  std::array<Entry, 2> entries_{};
  int next_ = 0;
};

SpacecraftModel::SpacecraftModel(const SpacecraftParams& params)
    : params_(params), n_(static_cast<int>(params.wheel_axes_B.cols())) {
  assert(check_params(params_) == SpacecraftParamsStatus::Ok);
  Jw_ = wheel_inertias(params_);
  J_hub_ = hub_inertia(params_, Jw_);
  const WheelAxes_B& A = params_.wheel_axes_B;
  J_tot_ = J_hub_ + A * Jw_.asDiagonal() * A.transpose();
  J_hub_inv_ = J_hub_.inverse();
  J_tot_inv_ = J_tot_.inverse();
}

SpacecraftState SpacecraftModel::state_held_in_lvlh(const Quaternion& q_BL) const noexcept {
  SpacecraftState x;
  x.q_BL = q_BL;
  x.omega_BI_B_rad_s = orbit_rate_B_rad_s(q_BL, params_.orbit_rate_rad_s);  // Eq. 4.9, w_BL = 0
  x.wheel_speed_rad_s = WheelVector::Zero(n_);
  return x;
}

WheelVector SpacecraftModel::reaction_torque_Nm(const SpacecraftState& x,
                                                const SpacecraftInput& u) const noexcept {
  if (u.drive == WheelDrive::ReactionTorque) {
    assert(u.reaction_torque_Nm.size() >= n_);
    return u.reaction_torque_Nm.head(n_);
  }
  assert(u.voltage_V.size() >= n_ && u.loss_of_effectiveness.size() >= n_);
  WheelVector tau_rw(n_);
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const WheelMotorOutput out =
        wheel_motor(params_.wheels[k], u.voltage_V(i), x.wheel_speed_rad_s(i), u.failure[k]);
    tau_rw(i) = (1.0 - u.loss_of_effectiveness(i)) * out.reaction_torque_Nm;  // Eq. 4.27, §8.1
  }
  return tau_rw;
}

Eigen::Vector3d SpacecraftModel::omega_BL_B_rad_s(const SpacecraftState& x) const noexcept {
  return x.omega_BI_B_rad_s - orbit_rate_B_rad_s(x.q_BL, params_.orbit_rate_rad_s);  // Eq. 4.9
}

Eigen::Vector3d SpacecraftModel::disturbance_torque_B_Nm(double t_s,
                                                         const SpacecraftState& x) const noexcept {
  WaveCache waves;
  return disturbance_torque_B_Nm(t_s, dcm_from_quat(x.q_BL), omega_BL_B_rad_s(x), waves);
}

Eigen::Vector3d SpacecraftModel::disturbance_torque_B_Nm(double t_s, const Eigen::Matrix3d& C_BL,
                                                         const Eigen::Vector3d& omega_BL_B_rad_s,
                                                         WaveCache& waves) const noexcept {
  Eigen::Vector3d tau_e = Eigen::Vector3d::Zero();
  if (params_.disturbance.gravity_gradient) {
    tau_e += gravity_gradient_torque_B_Nm(C_BL, J_tot_,  // = Js under the thesis convention
                                          params_.orbit_rate_rad_s);  // Eq. 4.12
  }
  if (params_.disturbance.sinusoid_scale != 0.0) {
    tau_e += sinusoidal_disturbance_B_Nm(waves.at(t_s), omega_BL_B_rad_s,
                                         params_.disturbance.sinusoid_scale);  // Eq. 4.13
  }
  return tau_e;
}

StateDerivative SpacecraftModel::derivatives(double t_s, const SpacecraftState& x,
                                             const SpacecraftInput& u) const noexcept {
  WaveCache waves;
  return derivatives(t_s, x, u, waves);
}

StateDerivative SpacecraftModel::derivatives(double t_s, const SpacecraftState& x,
                                             const SpacecraftInput& u,
                                             WaveCache& waves) const noexcept {
  // Thesis §4.1.2-§4.1.3: rigid body with reaction wheels, quaternion kinematics relative to L.
  assert(x.wheel_speed_rad_s.size() == n_);
  const WheelAxes_B& A = params_.wheel_axes_B;
  const Eigen::Vector3d& w = x.omega_BI_B_rad_s;
  const WheelVector tau_rw = reaction_torque_Nm(x, u);
  // C_BL once for the orbit rate and the gravity gradient.
  const Eigen::Matrix3d C_BL = dcm_from_quat(x.q_BL);
  const Eigen::Vector3d omega_BL = w - orbit_rate_B_rad_s(C_BL, params_.orbit_rate_rad_s);  // Eq. 4.9
  const Eigen::Vector3d tau_e = disturbance_torque_B_Nm(t_s, C_BL, omega_BL, waves) + u.extra_torque_B_Nm;

  const Eigen::Vector3d H_B =
      J_tot_ * w + A * Jw_.cwiseProduct(x.wheel_speed_rad_s);  // Eqs. 4.2-4.3: Js w + A Jw Omega
  StateDerivative dx;
  dx.omega_BI_B_dot_rad_s2 = J_hub_inv_ * (-w.cross(H_B)  // Eq. 4.4: -w x (Js w + A Jw Omega)
                                           + A * tau_rw   // Eq. 4.4: + A tau_rw
                                           + tau_e);      // Eq. 4.4: + tau_e
  dx.wheel_accel_rad_s2 = -tau_rw.cwiseQuotient(Jw_)      // S-1: -Jw^-1 tau_rw
                          - A.transpose() * dx.omega_BI_B_dot_rad_s2;  // S-1: - A^T dw/dt
  dx.q_BL_dot = quat_derivative(x.q_BL, omega_BL);                    // Eqs. 4.7, 4.9, 4.11
  return dx;
}

SpacecraftState SpacecraftModel::step(double t_s, const SpacecraftState& x,
                                      const SpacecraftInput& u, double dt_s) const noexcept {
  WaveCache waves;
  return step(t_s, x, u, dt_s, waves);
}

SpacecraftState SpacecraftModel::steps(double t_s, const SpacecraftState& x,
                                       const SpacecraftInput& u, double dt_s,
                                       int count) const noexcept {
  WaveCache waves;
  SpacecraftState next = x;
  for (int k = 0; k < count; ++k) next = step(t_s + k * dt_s, next, u, dt_s, waves);
  return next;
}

SpacecraftState SpacecraftModel::step(double t_s, const SpacecraftState& x,
                                      const SpacecraftInput& u, double dt_s,
                                      WaveCache& waves) const noexcept {
  const auto f = [&](double t, const SpacecraftState& s) { return derivatives(t, s, u, waves); };
  SpacecraftState next = Rk4Integrator::step(f, t_s, x, dt_s);
  next.q_BL = quat_normalized(next.q_BL);
  if (u.drive != WheelDrive::Voltage) {
    return next;
  }
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double before = x.wheel_speed_rad_s(i);
    const double after = next.wheel_speed_rad_s(i);
    if (params_.wheels[k].coulomb_friction_Nm > 0.0 &&
        wheel_stops_within_step(params_.wheels[k], u.voltage_V(i), u.failure[k], before, after,
                                dt_s)) {
      // Stop the wheel relative to the body; keep H_B: J_tot dw = -a_i Jw_i dOmega_i.
      const double d_Omega = -after;
      next.wheel_speed_rad_s(i) = 0.0;
      next.omega_BI_B_rad_s -= J_tot_inv_ * (params_.wheel_axes_B.col(i) * (Jw_(i) * d_Omega));
    }
  }
  return next;
}

Eigen::Vector3d SpacecraftModel::angular_momentum_B(const SpacecraftState& x) const noexcept {
  return J_tot_ * x.omega_BI_B_rad_s +
         params_.wheel_axes_B * Jw_.cwiseProduct(x.wheel_speed_rad_s);  // Eqs. 4.2-4.3
}

Eigen::Vector3d SpacecraftModel::angular_momentum_N(double t_s,
                                                    const SpacecraftState& x) const noexcept {
  const Eigen::Matrix3d C_BN = dcm_from_quat(x.q_BL) * dcm_LN(t_s, params_.orbit_rate_rad_s);
  return C_BN.transpose() * angular_momentum_B(x);
}

double SpacecraftModel::kinetic_energy_J(const SpacecraftState& x) const noexcept {
  const Eigen::Vector3d& w = x.omega_BI_B_rad_s;
  const WheelVector wheel_abs_rate =
      x.wheel_speed_rad_s + params_.wheel_axes_B.transpose() * w;  // Omega + A^T w
  return 0.5 * w.dot(J_hub_ * w) + 0.5 * wheel_abs_rate.dot(Jw_.cwiseProduct(wheel_abs_rate));
}

}  // namespace hilstation::sim
