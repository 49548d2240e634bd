#include "sim/orbit/relative_orbit.hpp"

#include <cmath>
#include <numbers>

namespace hilstation::sim {

double LeaderOrbit::semi_major_axis_m() const noexcept {
  return perigee_radius_m / (1.0 - eccentricity);
}

double LeaderOrbit::period_s() const noexcept {
  return 2.0 * std::numbers::pi / mean_motion_rad_s();
}

double LeaderOrbit::angular_momentum_m2_s() const noexcept {
  return std::sqrt(grav_param_m3_s2 * perigee_radius_m * (1.0 + eccentricity));
}

double LeaderOrbit::perigee_rate_rad_s() const noexcept {
  return circular_orbit_rate_rad_s(grav_param_m3_s2, perigee_radius_m);  // Eq. 2.1 at r_p
}

double LeaderOrbit::mean_motion_rad_s() const noexcept {
  return circular_orbit_rate_rad_s(grav_param_m3_s2, semi_major_axis_m());
}

TrueOrbitState true_state_at_perigee(const LeaderOrbit& orbit,
                                     const RelativeState& relative_state) noexcept {
  TrueOrbitState s = TrueOrbitState::Zero();
  s[kLeaderRadius] = orbit.perigee_radius_m;
  s[kTrueAnomalyRate] =
      orbit.angular_momentum_m2_s() / (orbit.perigee_radius_m * orbit.perigee_radius_m);
  return with_relative_state(s, relative_state);
}

RelativeState relative_state_of(const TrueOrbitState& state) noexcept {
  RelativeState X;
  X << state[kRelX], state[kRelY], state[kRelZ], state[kRelXRate], state[kRelYRate],
      state[kRelZRate];
  return X;
}

TrueOrbitState with_relative_state(const TrueOrbitState& state,
                                   const RelativeState& relative_state) noexcept {
  TrueOrbitState s = state;
  s[kRelX] = relative_state[0];
  s[kRelY] = relative_state[1];
  s[kRelZ] = relative_state[2];
  s[kRelXRate] = relative_state[3];
  s[kRelYRate] = relative_state[4];
  s[kRelZRate] = relative_state[5];
  return s;
}

TrueOrbitState true_model_derivative(double grav_param_m3_s2, const TrueOrbitState& state,
                                     const Eigen::Vector3d& force_lvlh_N,
                                     double follower_mass_kg) noexcept {
  const double mu = grav_param_m3_s2;
  const double r_l = state[kLeaderRadius];
  const double v_r = state[kLeaderRadialRate];
  const double w = state[kTrueAnomalyRate];
  const double x = state[kRelX];
  const double y = state[kRelY];
  const double z = state[kRelZ];
  const double dx = state[kRelXRate];
  const double dy = state[kRelYRate];
  const double r_f = std::sqrt((r_l + x) * (r_l + x) + y * y + z * z);
  const double r_f3 = r_f * r_f * r_f;
  const double dw = -2.0 * w * v_r / r_l;  // Eq. 2.4
  const Eigen::Vector3d a_u = force_lvlh_N / follower_mass_kg;

  TrueOrbitState d;
  d[kLeaderRadius] = v_r;
  d[kLeaderRadialRate] = r_l * w * w - mu / (r_l * r_l);  // Eq. 2.3
  d[kTrueAnomaly] = w;
  d[kTrueAnomalyRate] = dw;
  d[kRelX] = dx;
  d[kRelXRate] = 2.0 * w * dy + dw * y + w * w * x - mu * (r_l + x) / r_f3 + mu / (r_l * r_l) +
                 a_u.x();  // Eq. 2.5
  d[kRelY] = dy;
  d[kRelYRate] = -2.0 * w * dx - dw * x + w * w * y - mu * y / r_f3 + a_u.y();  // Eq. 2.6
  d[kRelZ] = state[kRelZRate];
  d[kRelZRate] = -mu * z / r_f3 + a_u.z();  // Eq. 2.7
  return d;
}

double leader_specific_energy_m2_s2(double grav_param_m3_s2, const TrueOrbitState& state) noexcept {
  const double r = state[kLeaderRadius];
  const double v_r = state[kLeaderRadialRate];
  const double v_t = r * state[kTrueAnomalyRate];
  return 0.5 * (v_r * v_r + v_t * v_t) - grav_param_m3_s2 / r;
}

DesignModel DesignModel::for_orbit(const LeaderOrbit& orbit) noexcept {
  return DesignModel{.grav_param_m3_s2 = orbit.grav_param_m3_s2,
                     .orbit_rate_rad_s = orbit.perigee_rate_rad_s(),
                     .leader_radius_m = orbit.perigee_radius_m};
}

Matrix6d design_state_matrix(double orbit_rate_rad_s) noexcept {
  const double n = orbit_rate_rad_s;
  Matrix6d A = Matrix6d::Zero();  // Eq. 2.25
  A.topRightCorner<3, 3>().setIdentity();
  A(3, 0) = 3.0 * n * n;
  A(3, 4) = 2.0 * n;
  A(4, 3) = -2.0 * n;
  A(5, 2) = -n * n;
  return A;
}

RelativeState design_nonlinearity(const DesignModel& model, const RelativeState& X) noexcept {
  const double mu = model.grav_param_m3_s2;
  const double n2 = model.orbit_rate_rad_s * model.orbit_rate_rad_s;
  const double r_l = model.leader_radius_m;
  const double r_f = std::sqrt((r_l + X[0]) * (r_l + X[0]) + X[1] * X[1] + X[2] * X[2]);
  const double r_f3 = r_f * r_f * r_f;
  RelativeState E = RelativeState::Zero();  // Eq. 2.25
  E[3] = mu * (1.0 / (r_l * r_l) - (r_l + X[0]) / r_f3) - 2.0 * n2 * X[0];
  E[4] = n2 * X[1] - mu * X[1] / r_f3;
  E[5] = n2 * X[2] - mu * X[2] / r_f3;
  return E;
}

Eigen::Vector3d design_unforced_acceleration_m_s2(const DesignModel& model,
                                                  const RelativeState& X) noexcept {
  const RelativeState f =
      design_state_matrix(model.orbit_rate_rad_s) * X + design_nonlinearity(model, X);
  return f.tail<3>();  // M = B^T [A X + E(X)]
}

RelativeState design_model_derivative(const DesignModel& model, const RelativeState& X,
                                      const Eigen::Vector3d& force_lvlh_N,
                                      double follower_mass_kg) noexcept {
  RelativeState d = design_state_matrix(model.orbit_rate_rad_s) * X + design_nonlinearity(model, X);
  d.tail<3>() += force_lvlh_N / follower_mass_kg;  // Eq. 2.26: (1/m_f) B [U_f + F_d]
  return d;
}

Eigen::Vector3d saturate_per_axis(const Eigen::Vector3d& value, double limit) noexcept {
  return value.cwiseMax(-limit).cwiseMin(limit);  // Eq. 2.27
}

Eigen::Vector3d sinusoidal_formation_disturbance_N(double t_s, double rate_rad_s) noexcept {
  const double nt = rate_rad_s * t_s;
  return 1.2e-3 * Eigen::Vector3d(1.0 - 1.5 * std::sin(nt), 0.5 * std::sin(2.0 * nt),
                                  std::sin(nt));  // Eq. 2.87
}

}  // namespace hilstation::sim
