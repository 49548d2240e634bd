// Tests for sim/orbit/relative_orbit.hpp: spec ch2 §10 checks 2, 3 and 11; spec ch3 AC-01, AC-06, AC-11.
#include "sim/orbit/relative_orbit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sim/common/rk4_integrator.hpp"
#include "sim/orbit/formation_reference.hpp"

namespace hilstation::sim {
namespace {

constexpr double kFollowerMass_kg = 10.0;

LeaderOrbit elliptic_orbit() { return LeaderOrbit{.eccentricity = 0.2}; }

TrueOrbitState propagate_uncontrolled(const LeaderOrbit& orbit, const TrueOrbitState& s0,
                                      double t0_s, double dt_s, int steps) {
  const auto f = [&](double, const TrueOrbitState& s) {
    return true_model_derivative(orbit.grav_param_m3_s2, s, Eigen::Vector3d::Zero(),
                                 kFollowerMass_kg);
  };
  return Rk4Integrator::integrate(f, t0_s, s0, dt_s, steps);
}

TEST(RelativeOrbit, CircularOrbitRateAndPeriodMatchAc01) {
  const LeaderOrbit orbit;
  EXPECT_NEAR(orbit.perigee_rate_rad_s(), 1.106816e-3, 1e-9);
  EXPECT_NEAR(orbit.mean_motion_rad_s(), orbit.perigee_rate_rad_s(), 1e-18);
  EXPECT_NEAR(orbit.period_s(), 5676.81, 0.01);
  EXPECT_NEAR(orbit.angular_momentum_m2_s(), 52360.01e6, 0.01e6);
}

TEST(RelativeOrbit, EllipticLeaderConstantsMatchSpecTable2_1) {
  const LeaderOrbit orbit = elliptic_orbit();
  EXPECT_NEAR(orbit.semi_major_axis_m(), 8597.5e3, 1.0);
  EXPECT_NEAR(orbit.mean_motion_rad_s(), 7.919730e-4, 1e-10);
  EXPECT_NEAR(orbit.period_s(), 7933.59, 0.01);
  EXPECT_NEAR(orbit.angular_momentum_m2_s(), 57357.52e6, 0.01e6);
  const TrueOrbitState s0 = true_state_at_perigee(orbit, RelativeState::Zero());
  EXPECT_NEAR(s0[kTrueAnomalyRate], 1.212456e-3, 1e-9);
}

// Check 3: Eqs. 2.3-2.4 for e = 0.2 give T = 7933.6 s, r_apogee = 10317 km and conserve
// h = r^2 dtheta and the energy over 10 orbits.
TEST(RelativeOrbit, EllipticLeaderPeriodApogeeAndConservedIntegralsOfEqs2_3To2_4) {
  const LeaderOrbit orbit = elliptic_orbit();
  const double mu = orbit.grav_param_m3_s2;
  const double dt_s = 1.0;
  TrueOrbitState s = true_state_at_perigee(orbit, RelativeState::Zero());
  const double h0 = s[kLeaderRadius] * s[kLeaderRadius] * s[kTrueAnomalyRate];
  const double e0 = leader_specific_energy_m2_s2(mu, s);
  double max_radius_m = 0.0;
  double period_s = 0.0;
  double max_h_drift = 0.0;
  double t_s = 0.0;
  while (t_s < 10.0 * orbit.period_s()) {
    const TrueOrbitState next = propagate_uncontrolled(orbit, s, t_s, dt_s, 1);
    if (period_s == 0.0 && next[kTrueAnomaly] >= 2.0 * std::numbers::pi) {
      const double frac =
          (2.0 * std::numbers::pi - s[kTrueAnomaly]) / (next[kTrueAnomaly] - s[kTrueAnomaly]);
      period_s = t_s + frac * dt_s;
    }
    s = next;
    t_s += dt_s;
    max_radius_m = std::max(max_radius_m, s[kLeaderRadius]);
    const double h = s[kLeaderRadius] * s[kLeaderRadius] * s[kTrueAnomalyRate];
    max_h_drift = std::max(max_h_drift, std::abs(h - h0) / h0);
  }
  EXPECT_NEAR(period_s, 7933.6, 0.05);
  EXPECT_NEAR(max_radius_m, 10317.0e3, 1.0e3);
  EXPECT_LT(max_h_drift, 1e-9);
  EXPECT_LT(std::abs(leader_specific_energy_m2_s2(mu, s) - e0) / std::abs(e0), 1e-9);
}

TEST(RelativeOrbit, CircularLeaderKeepsRadiusAndRate) {
  const LeaderOrbit orbit;
  const TrueOrbitState s0 = true_state_at_perigee(orbit, RelativeState::Zero());
  const TrueOrbitState s = propagate_uncontrolled(orbit, s0, 0.0, 1.0, 5677);
  EXPECT_NEAR(s[kLeaderRadius], 6878.0e3, 1e-3);
  EXPECT_NEAR(s[kTrueAnomalyRate], 1.106816e-3, 1e-9);
  EXPECT_NEAR(s[kTrueAnomaly], 5677.0 * orbit.perigee_rate_rad_s(), 1e-9);
}

RelativeState random_relative_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-50.0e3 / std::sqrt(3.0), 50.0e3 / std::sqrt(3.0));
  std::uniform_real_distribution<double> vel(-50.0, 50.0);
  RelativeState X;
  X << pos(rng), pos(rng), pos(rng), vel(rng), vel(rng), vel(rng);
  return X;
}

// Check 2: with dtheta = n, ddtheta = 0 and r_l = r_p, A X + E(X) (Eq. 2.25) equals the
// accelerations of Eqs. 2.5-2.7, for random states with |rho| <= 50 km and any force.
TEST(RelativeOrbit, DesignModelOfEq2_25EqualsTrueModelOnCircularOrbit) {
  const LeaderOrbit orbit;
  const DesignModel model = DesignModel::for_orbit(orbit);
  std::mt19937 rng(2010);
  for (int i = 0; i < 200; ++i) {
    const RelativeState X = random_relative_state(rng);
    const Eigen::Vector3d force_N(0.01, -0.004, 0.007);
    const RelativeState d_design = design_model_derivative(model, X, force_N, kFollowerMass_kg);
    const TrueOrbitState s = true_state_at_perigee(orbit, X);
    const RelativeState d_true = relative_state_of(
        true_model_derivative(orbit.grav_param_m3_s2, s, force_N, kFollowerMass_kg));
    // The sums cancel terms of order mu / r_l^2 ~ 8.4 m/s^2: compare at that scale.
    EXPECT_LT((d_design - d_true).norm(), 1e-14 * 8.4) << X.transpose();
  }
}

// The design model is the true model's flow: a central difference of a propagated true-model
// trajectory (circular leader) matches the design derivative at the same state.
TEST(RelativeOrbit, DesignModelMatchesFiniteDifferenceOfTrueTrajectory) {
  const LeaderOrbit orbit;
  const DesignModel model = DesignModel::for_orbit(orbit);
  RelativeState X;
  X << 1200.0, -3400.0, 800.0, 0.6, -1.1, 0.9;
  const TrueOrbitState s0 = true_state_at_perigee(orbit, X);
  const double h = 0.02;  // truncation (h^2/6) x''' ~ 3e-10 m/s, round-off ~ 2e-11 m/s
  const TrueOrbitState ahead = propagate_uncontrolled(orbit, s0, 0.0, h, 1);
  const TrueOrbitState behind = propagate_uncontrolled(orbit, s0, 0.0, -h, 1);
  const RelativeState fd = (relative_state_of(ahead) - relative_state_of(behind)) / (2.0 * h);
  const RelativeState d = design_model_derivative(model, X, Eigen::Vector3d::Zero(), 1.0);
  EXPECT_LT((fd - d).norm(), 1e-9 * d.norm()) << (fd - d).transpose();
}

TEST(RelativeOrbit, SaturationOfEq2_27ClipsEachAxis) {
  const Eigen::Vector3d u = saturate_per_axis(Eigen::Vector3d(0.02, -0.005, -0.3), 0.01);
  EXPECT_EQ(u, Eigen::Vector3d(0.01, -0.005, -0.01));
}

TEST(RelativeOrbit, SinusoidalDisturbanceOfEq2_87HasSpecBounds) {
  const double n = LeaderOrbit{}.perigee_rate_rad_s();
  Eigen::Vector3d max_N = Eigen::Vector3d::Constant(-1.0);
  Eigen::Vector3d min_N = Eigen::Vector3d::Constant(1.0);
  const double period_s = 2.0 * std::numbers::pi / n;
  for (int k = 0; k < 4000; ++k) {
    const Eigen::Vector3d f = sinusoidal_formation_disturbance_N(k * period_s / 4000.0, n);
    max_N = max_N.cwiseMax(f);
    min_N = min_N.cwiseMin(f);
  }
  EXPECT_NEAR(max_N.x(), 3.0e-3, 1e-9);
  EXPECT_NEAR(min_N.x(), -0.6e-3, 1e-9);
  EXPECT_NEAR(max_N.y(), 0.6e-3, 1e-9);
  EXPECT_NEAR(max_N.z(), 1.2e-3, 1e-9);
  EXPECT_NEAR(min_N.z(), -1.2e-3, 1e-9);
}

// AC-06: with u_fy = 0 the linear (HCW) model keeps 2 n x + dy constant (Eq. 3.23), whatever
// the radial and cross-track thrust.
TEST(RelativeOrbit, HcwInvariantTwoNxPlusYRateIsConstantWithoutAlongTrackThrust) {
  const double n = LeaderOrbit{}.perigee_rate_rad_s();
  const Matrix6d A = design_state_matrix(n);
  const auto f = [&](double t_s, const RelativeState& X) {
    RelativeState d = A * X;
    d[3] += 1e-3 * std::sin(0.01 * t_s);  // u_fx / m_f
    d[5] += -4e-4;                        // u_fz / m_f
    return d;
  };
  RelativeState X0;
  X0 << 300.0, -200.0, 50.0, 0.4, -0.3, 0.1;
  const double c0 = 2.0 * n * X0[0] + X0[4];
  const RelativeState X = Rk4Integrator::integrate(f, 0.0, X0, 1.0, 20000);
  EXPECT_NEAR(2.0 * n * X[0] + X[4], c0, 1e-13);  // round-off of 20000 steps
}

// AC-11 (Fig. 3.1): on the true model with a circular leader and the PCF 1 km initial state of
// Eq. 3.55, the uncontrolled along-track error drifts 3.08 m per orbit; x and z stay bounded.
TEST(RelativeOrbit, UncontrolledPcfDriftsAlongTrack3_08MetresPerOrbit) {
  const LeaderOrbit orbit;
  const double n = orbit.perigee_rate_rad_s();
  const FormationGeometry pcf{FormationShape::ProjectedCircular, 1000.0, 0.0};
  TrueOrbitState s = true_state_at_perigee(orbit, formation_reference(pcf, n, 0.0).state());
  const int steps_per_orbit = 5677;
  const double dt_s = orbit.period_s() / steps_per_orbit;
  double max_ex_m = 0.0;
  double max_ez_m = 0.0;
  double ey_prev_m = 0.0;
  for (int k = 1; k <= 30; ++k) {
    for (int i = 0; i < steps_per_orbit; ++i) {
      const double t_s = ((k - 1) * steps_per_orbit + i) * dt_s;
      s = propagate_uncontrolled(orbit, s, t_s, dt_s, 1);
      const Eigen::Vector3d e =
          relative_state_of(s).head<3>() - formation_reference(pcf, n, t_s + dt_s).position_m;
      max_ex_m = std::max(max_ex_m, std::abs(e.x()));
      max_ez_m = std::max(max_ez_m, std::abs(e.z()));
    }
    const double ey_m =
        s[kRelY] - formation_reference(pcf, n, k * steps_per_orbit * dt_s).position_m.y();
    EXPECT_NEAR(ey_m - ey_prev_m, -3.08, 0.01) << "orbit " << k;
    ey_prev_m = ey_m;
  }
  EXPECT_LT(max_ex_m, 1.0);
  EXPECT_LT(max_ez_m, 0.5);
}

}  // namespace
}  // namespace hilstation::sim
