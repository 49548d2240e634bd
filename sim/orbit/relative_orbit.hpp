#pragma once
// Thesis §2.1: leader-follower relative motion about a Keplerian (possibly elliptic) leader orbit.
//
// Units: SI everywhere (m, s, rad, N, kg). The thesis states mu_e in km^3/s^2 and sizes in km but
// forces in N and mass in kg (spec ch2 §1.5); converting at the edges keeps F/m in m/s^2 exact.
//
// Two models of the follower:
//   true model (Eqs. 2.3-2.7): 10 states [r_l, dr_l, theta, dtheta, x, dx, y, dy, z, dz], the
//     leader's planar Kepler orbit and the follower's exact relative motion in the leader LVLH
//     frame (x radial, y along-track, z orbit normal).
//   design model (Eqs. 2.25-2.26, ch3 Eq. 3.12): 6 states X = [x, y, z, dx, dy, dz], the
//     controller's circular-orbit assumption dtheta = n, ddtheta = 0, r_l = r_p:
//     dX/dt = A X + E(X) + B (U + F_d) / m_f.
//
// All functions are pure, noexcept and allocation-free.

#include <Eigen/Core>

#include "sim/common/circular_orbit.hpp"

namespace hilstation::sim {

using TrueOrbitState = Eigen::Matrix<double, 10, 1>;  // Eqs. 2.3-2.7 ordering (spec §1.4)
using RelativeState = Eigen::Matrix<double, 6, 1>;    // X = [x, y, z, dx, dy, dz] (Eq. 2.25)
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Indices into TrueOrbitState, named after the thesis symbols.
enum TrueStateIndex : int {
  kLeaderRadius = 0,
  kLeaderRadialRate = 1,
  kTrueAnomaly = 2,
  kTrueAnomalyRate = 3,
  kRelX = 4,
  kRelXRate = 5,
  kRelY = 6,
  kRelYRate = 7,
  kRelZ = 8,
  kRelZRate = 9,
};

// The leader orbit of spec §2.1: perigee radius r_p, eccentricity e and the orientation angles
// used by T_IB (Eq. 2.2). Defaults: Table 3.1 / §2.3 circular 6878 km orbit, all angles 0.
struct LeaderOrbit {
  double grav_param_m3_s2 = kEarthGravParam_m3_s2;  // mu_e = 398600 km^3/s^2
  double perigee_radius_m = kThesisOrbitRadius_m;   // r_p = 6878 km (500 km altitude)
  double eccentricity = 0.0;
  double raan_rad = 0.0;         // Omega_l
  double inclination_rad = 0.0;  // i_l
  double arg_perigee_rad = 0.0;  // omega_l

  [[nodiscard]] double semi_major_axis_m() const noexcept;
  [[nodiscard]] double period_s() const noexcept;  // 2 pi sqrt(a^3 / mu)
  // h = sqrt(mu a (1 - e^2)) = r_l^2 dtheta (conserved by Eq. 2.4).
  [[nodiscard]] double angular_momentum_m2_s() const noexcept;
  // n = sqrt(mu / r_p^3): the controller's dtheta (spec §3, "n" of Eq. 2.25).
  [[nodiscard]] double perigee_rate_rad_s() const noexcept;
  // n = sqrt(mu / a^3): the mean motion of the references (2.8)-(2.9) (spec Q5).
  [[nodiscard]] double mean_motion_rad_s() const noexcept;
};

// Leader at perigee (spec §2.1 [A]): theta = 0, r_l = r_p, dr_l = 0, dtheta = h / r_p^2, with the
// follower at relative_state (X ordering).
TrueOrbitState true_state_at_perigee(const LeaderOrbit& orbit,
                                     const RelativeState& relative_state) noexcept;

// X = [x, y, z, dx, dy, dz] read out of the true state, and the inverse (leader part kept).
RelativeState relative_state_of(const TrueOrbitState& state) noexcept;
TrueOrbitState with_relative_state(const TrueOrbitState& state,
                                   const RelativeState& relative_state) noexcept;

// d/dt of the true model (Eqs. 2.3-2.7 solved for the accelerations, spec §2 first-order form).
// force_lvlh_N = U_f + F_d acting on the follower of mass follower_mass_kg.
TrueOrbitState true_model_derivative(double grav_param_m3_s2, const TrueOrbitState& state,
                                     const Eigen::Vector3d& force_lvlh_N,
                                     double follower_mass_kg) noexcept;

// Leader orbit energy per unit mass, v^2/2 - mu/r (conserved by Eqs. 2.3-2.4).
double leader_specific_energy_m2_s2(double grav_param_m3_s2, const TrueOrbitState& state) noexcept;

// The circular reference orbit the controller assumes (spec §3): dtheta = n, r_l constant.
struct DesignModel {
  double grav_param_m3_s2 = kEarthGravParam_m3_s2;
  double orbit_rate_rad_s = 0.0;  // n = sqrt(mu / r_p^3)
  double leader_radius_m = 0.0;   // r_l inside E(X) (spec Q6: r_p by default)

  static DesignModel for_orbit(const LeaderOrbit& orbit) noexcept;
};

// A of Eq. 2.25 (the Hill/Clohessy-Wiltshire matrix).
Matrix6d design_state_matrix(double orbit_rate_rad_s) noexcept;

// E(X) of Eq. 2.25: the nonlinear remainder, so that A X + E(X) is the exact circular-orbit
// acceleration.
RelativeState design_nonlinearity(const DesignModel& model, const RelativeState& X) noexcept;

// M(q, dq) = B^T [A X + E(X)] (spec §3, used in Eq. 2.62): the unforced acceleration, m/s^2.
Eigen::Vector3d design_unforced_acceleration_m_s2(const DesignModel& model,
                                                  const RelativeState& X) noexcept;

// dX/dt of Eq. 2.26 for force U_f + F_d [N] on mass m_f.
RelativeState design_model_derivative(const DesignModel& model, const RelativeState& X,
                                      const Eigen::Vector3d& force_lvlh_N,
                                      double follower_mass_kg) noexcept;

// Eq. 2.27: each component clipped to [-limit, +limit].
Eigen::Vector3d saturate_per_axis(const Eigen::Vector3d& value, double limit) noexcept;

// Eq. 2.87: F_d = 1.2e-3 [1 - 1.5 sin(n t), 0.5 sin(2 n t), sin(n t)] N (spec §5.3).
Eigen::Vector3d sinusoidal_formation_disturbance_N(double t_s, double rate_rad_s) noexcept;

}  // namespace hilstation::sim
