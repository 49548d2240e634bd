// Tests for controllers/formation/formation_smc.hpp: spec ch2 §10 checks 7-11 and 19 (ASMC §2.2.3,
// ANTSMC §2.2.4).
#include "controllers/formation/formation_smc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "controllers/formation/formation_scenario.hpp"
#include "sim/common/rk4_integrator.hpp"

namespace hilstation::controllers {
namespace {

const sim::LeaderOrbit kCircular;
const sim::DesignModel kModel = sim::DesignModel::for_orbit(kCircular);

FormationSmcController make_controller(const FormationSmcConfig& config) {
  auto c = FormationSmcController::make(config, kModel);
  EXPECT_TRUE(c.has_value());
  return std::move(c).value();
}

TEST(FormationSmc, FractionalPowersAreRealOddRootsWithTheIdentityOfEq2_77) {
  const double p = 11.0;
  const double q = 9.0;
  for (const double v : {-2.5, -1e-7, 0.0, 3e-9, 0.7}) {
    const double low = std::pow(std::abs(v), p / q - 1.0);  // deps^(p/q-1), even
    EXPECT_NEAR(low * signed_power(v, 2.0 - p / q), v, 1e-15 * (1.0 + std::abs(v)));
    EXPECT_EQ(signed_power(-v, p / q), -signed_power(v, p / q));
    EXPECT_TRUE(std::isfinite(signed_power(v, 2.0 - p / q)));
  }
  EXPECT_EQ(signed_power(0.0, 7.0 / 9.0), 0.0);
}

TEST(FormationSmc, SwitchingFunctionsOfTable2_1Psi) {
  EXPECT_EQ(formation_switching(FormationSwitching::Sign, -3.0, 0.8), -1.0);
  EXPECT_EQ(formation_switching(FormationSwitching::Sign, 0.0, 0.8), 0.0);
  EXPECT_EQ(formation_switching(FormationSwitching::Saturation, 0.4, 0.8), 0.5);
  EXPECT_EQ(formation_switching(FormationSwitching::Saturation, -2.0, 0.8), -1.0);
  EXPECT_DOUBLE_EQ(formation_switching(FormationSwitching::Sigmoid, 0.8, 0.8), 0.5);
}

TEST(FormationSmc, MakeRejectsInvalidExponentsAndGains) {
  FormationSmcConfig c = table_2_1_config(FormationLaw::Antsmc);
  c.p = 9;
  c.q = 11;  // p/q < 1
  EXPECT_EQ(FormationSmcController::make(c, kModel).error(),
            ConfigError::terminal_exponent_invalid);
  c.p = 10;  // even
  c.q = 9;
  EXPECT_EQ(FormationSmcController::make(c, kModel).error(),
            ConfigError::terminal_exponent_invalid);
  c = table_2_1_config(FormationLaw::Asmc);
  c.boundary_layer.x() = 0.0;
  EXPECT_EQ(FormationSmcController::make(c, kModel).error(),
            ConfigError::boundary_layer_not_positive);
  c.switching = FormationSwitching::Sign;
  EXPECT_TRUE(FormationSmcController::make(c, kModel).has_value());
  c.switching_gain_N.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FormationSmcController::make(c, kModel).error(), ConfigError::not_finite);
}

// Check 9: with p/q = 11/9 the ANTSMC command (Eq. 2.71) is finite for deps = 0 and deps < 0,
// and saturated to 10 mN per axis (Eq. 2.27).
TEST(FormationSmc, AntsmcCommandOfEq2_71IsFiniteAtZeroAndNegativeRelativeVelocity) {
  for (const FormationSmcConfig& config :
       {table_2_1_config(FormationLaw::Antsmc), lab_config(FormationLaw::Antsmc)}) {
    const FormationSmcController ctl = make_controller(config);
    const sim::FormationReferencePoint ref =
        sim::formation_reference({}, kModel.orbit_rate_rad_s, 0.0);
    for (const double dv : {0.0, -1e-9, -0.3, 1e-12}) {
      sim::RelativeState X = ref.state();
      X.head<3>() += Eigen::Vector3d(5.0, -3.0, 0.0);
      X.tail<3>() += Eigen::Vector3d(dv, 0.0, -dv);
      const FormationSmcOutput out = ctl.evaluate(X, ref);
      EXPECT_TRUE(out.thrust_demand_N.allFinite()) << dv;
      EXPECT_TRUE(out.estimate_rates.bound_N.allFinite());
      EXPECT_TRUE(std::isfinite(out.estimate_rates.mass_kg));
      EXPECT_LE(out.thrust_N.cwiseAbs().maxCoeff(), 0.01);
    }
  }
}

// Check 10: on S = 0 the NTSM reduced dynamics deps = -sig^(q/p)(eps / C) reach 0 in
// t_s = C^(q/p) p/(p-q) |eps0|^(1-q/p) (Eq. 2.86) = 0.019312 |eps0|^(2/11) for C = 1e-3.
TEST(FormationSmc, TerminalSlidingTimeOfEq2_86) {
  const double C = 1e-3;
  const double p = 11.0;
  const double q = 9.0;
  for (const double eps0 : {1.0, 1e-3, 50.0}) {
    const double t_expected = 0.019312 * std::pow(eps0, 2.0 / 11.0);
    EXPECT_NEAR(t_expected, std::pow(C, q / p) * p / (p - q) * std::pow(eps0, 1.0 - q / p),
                1e-4 * t_expected);  // the spec's constant has 5 digits
    const auto f = [&](double, double eps) { return -signed_power(eps / C, q / p); };
    const double dt = t_expected / 20000.0;
    double eps = eps0;
    double t = 0.0;
    // RK4 crosses zero or, near the non-Lipschitz origin, stalls below 1e-20 eps0: the time
    // left from there is (1e-20)^(2/11) = 2e-4 of t_s.
    for (int k = 0; k < 40000 && eps > 1e-20 * eps0; ++k) {
      const double next = sim::Rk4Integrator::step(f, t, eps, dt);
      t += next > 0.0 ? dt : dt * eps / (eps - next);  // linear interpolation of the crossing
      eps = next;
    }
    EXPECT_LE(eps, 1e-20 * eps0);
    EXPECT_NEAR(t, t_expected, 0.01 * t_expected) << eps0;
  }
}

// Check 8 (ASMC): with the true mass, sgn, no saturation and |F_d,i| <= g_i <= eta_i / 2, the
// Lyapunov function of Eq. 2.35 is non-increasing, up to the chattering of a sampled sgn.
TEST(FormationSmc, AsmcLyapunovFunctionOfEq2_35IsNonIncreasing) {
  FormationSmcConfig c = table_2_1_config(FormationLaw::Asmc);
  c.profile = GainProfile::custom;
  c.length_unit_m = 1.0;
  c.switching = FormationSwitching::Sign;
  c.thrust_limit_N = 1e9;
  const FormationSmcController initial = make_controller(c);
  const double m_f = 10.0;
  const Eigen::Vector3d G(3e-3, 0.6e-3, 1.2e-3);
  const double dt_s = 2e-3;
  FormationScenario sc;
  sc.initial_offset << 2.0, -1.0, 1.5, 0.0, 0.3, 0.0;
  sc.duration_orbits = 400.0 / 5676.8;  // t_r <= m |S(0)| / (eta - g) = 260 s (Eq. 2.54)
  sc.step_s = dt_s;
  double v_prev = std::numeric_limits<double>::infinity();
  double worst_increase = 0.0;
  double v0 = 0.0;
  double v_first = 0.0;
  Eigen::Vector3d S_last = Eigen::Vector3d::Zero();
  run_formation_scenario(sc, initial, [&](const FormationStepRecord& r) {
    const Eigen::Vector3d S = r.control.surface;
    const double m_err = m_f - r.estimates.mass_kg;
    const Eigen::Vector3d g_err = G - r.estimates.bound_N;
    const double v = 0.5 * m_f * S.squaredNorm() + 0.5 * m_err * m_err / c.mass_adaptation_gain +
                     0.5 * g_err.cwiseQuotient(c.bound_adaptation_gain).dot(g_err);
    EXPECT_LE(r.disturbance_N.cwiseAbs().maxCoeff(), 3e-3 + 1e-12);
    if (r.t_s == 0.0) {
      v0 = 0.5 * m_f * S.squaredNorm();
      v_first = v;
    }
    worst_increase = std::max(worst_increase, v - v_prev);
    S_last = S;
    v_prev = v;
  });
  // One sample of sgn chattering moves S by ~eta dt / m = 2e-5: V changes by ~m S dS ~ 4e-9.
  EXPECT_LT(worst_increase, 1e-8);
  EXPECT_GT(v0, 1.0);
  EXPECT_LT(v_prev, v_first);
  EXPECT_LT(S_last.cwiseAbs().maxCoeff(), 1e-4);  // the surface is reached (Theorem 2.2)
}

FormationScenario table_2_2_case(double eccentricity, double orbits) {
  FormationScenario sc;
  sc.orbit.eccentricity = eccentricity;
  sc.initial_offset.head<3>().setConstant(100.0);  // Table 2.2: 100 m on each axis
  sc.duration_orbits = orbits;
  sc.steady_state_from_orbits = orbits / 2.0;
  return sc;
}

// A closed loop on the true model (check 7, 11, 19): thrust never above 10 mN, the 100 m offset
// is not removed faster than the rest-to-rest bound 2 sqrt(d / a), it converges to the
// centimetre level, and the estimates stay bounded.
void expect_converges_within_physical_bound(FormationLaw law, double max_error_m) {
  const FormationSmcController ctl = make_controller(lab_config(law));
  const FormationScenario sc = table_2_2_case(0.0, 2.0);
  const double a_max = 0.01 / sc.follower_mass_kg;
  double settled_s = -1.0;
  double max_thrust_N = 0.0;
  const FormationRunResult r = run_formation_scenario(sc, ctl, [&](const FormationStepRecord& rec) {
    max_thrust_N = std::max(max_thrust_N, rec.applied_thrust_N.cwiseAbs().maxCoeff());
    const double e = (rec.state.head<3>() - rec.reference.position_m).cwiseAbs().maxCoeff();
    if (e > 1.0) {
      settled_s = -1.0;
    } else if (settled_s < 0.0) {
      settled_s = rec.t_s;
    }
  });
  ASSERT_TRUE(r.finite);
  EXPECT_LE(max_thrust_N, 0.01);
  EXPECT_GE(settled_s, 2.0 * std::sqrt(99.0 / a_max));
  EXPECT_LT(settled_s, 0.5 * r.orbit_period_s);
  EXPECT_LT(r.max_steady_error_m.maxCoeff(), max_error_m);
  EXPECT_NEAR(r.final_estimates.mass_kg, 10.0, 0.1);
  EXPECT_LT(r.final_estimates.bound_N.cwiseAbs().maxCoeff(), 0.01);
}

TEST(FormationSmc, AsmcLabProfileRemovesA100MetreOffsetOnTheTrueModel) {
  expect_converges_within_physical_bound(FormationLaw::Asmc, 0.03);
}

TEST(FormationSmc, AntsmcLabProfileRemovesA100MetreOffsetOnTheTrueModel) {
  expect_converges_within_physical_bound(FormationLaw::Antsmc, 0.01);
}

// Not hidden: Table 2.1 in km with sat(S / psi) leaves the 100 m offset in place for an orbit.
TEST(FormationSmc, Table2_1GainsInKilometresDoNotRemoveTheOffsetWithinAnOrbit) {
  for (const FormationLaw law : {FormationLaw::Asmc, FormationLaw::Antsmc}) {
    const FormationRunResult r =
        run_formation_scenario(table_2_2_case(0.0, 1.0), make_controller(table_2_1_config(law)));
    ASSERT_TRUE(r.finite);
    EXPECT_GT(r.final_error_m.cwiseAbs().maxCoeff(), 40.0);
  }
}

}  // namespace
}  // namespace hilstation::controllers
