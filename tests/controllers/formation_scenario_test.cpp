// Tests for controllers/formation_scenario.hpp: fault invariants in closed loop (spec ch2
// check 7) and the Table 2.2 orderings (check 12) for the lab profiles.
#include "controllers/formation_scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace hilstation::controllers {
namespace {

FormationSmcController lab_controller(FormationLaw law, const sim::LeaderOrbit& orbit) {
  return FormationSmcController::make(lab_config(law), sim::DesignModel::for_orbit(orbit)).value();
}

// Check 7: F1 (k = 0.1 from 0.02 orbit) and F3 (float for 0.5-1.5 orbit) act on the saturated
// command exactly; the controller is not told.
TEST(FormationScenario, LossOfEffectivenessAndFloatActOnTheSaturatedCommand) {
  FormationScenario sc;
  sc.initial_offset.head<3>().setConstant(100.0);
  sc.duration_orbits = 0.1;
  const double T = sc.orbit.period_s();
  sc.faults = loss_of_effectiveness_on_all_axes(0.1, 0.02 * T);
  int faulted = 0;
  run_formation_scenario(sc, lab_controller(FormationLaw::Asmc, sc.orbit),
                         [&](const FormationStepRecord& r) {
                           EXPECT_LE(r.control.thrust_N.cwiseAbs().maxCoeff(), 0.01);
                           const double k = r.t_s >= 0.02 * T ? 0.1 : 1.0;
                           EXPECT_LT((r.applied_thrust_N - k * r.control.thrust_N).norm(), 1e-18);
                           faulted += k < 1.0 ? 1 : 0;
                         });
  EXPECT_GT(faulted, 0);
  sc.faults = faults_on_all_axes(ThrusterFaultKind::Float, 0.05 * T, 0.08 * T);
  run_formation_scenario(
      sc, lab_controller(FormationLaw::Antsmc, sc.orbit), [&](const FormationStepRecord& r) {
        const bool off = r.t_s >= 0.05 * T && r.t_s < 0.08 * T;
        EXPECT_EQ(r.applied_thrust_N, off ? Eigen::Vector3d::Zero() : r.control.thrust_N);
      });
}

// Check 12 orderings on the Table 2.2 case (100 m offset, Eq. 2.87), shortened to 4 orbits with
// the steady-state window from orbit 2: ANTSMC < ASMC on every axis, elliptic > circular.
TEST(FormationScenario, Table2_2OrderingAntsmcBelowAsmcAndEllipticAboveCircular) {
  Eigen::Vector3d err[2][2];  // [orbit: circular, elliptic][law: ASMC, ANTSMC]
  for (int o = 0; o < 2; ++o) {
    FormationScenario sc;
    sc.orbit.eccentricity = o == 0 ? 0.0 : 0.2;
    sc.initial_offset.head<3>().setConstant(100.0);
    sc.duration_orbits = 4.0;
    sc.steady_state_from_orbits = 2.0;
    for (int l = 0; l < 2; ++l) {
      const FormationLaw law = l == 0 ? FormationLaw::Asmc : FormationLaw::Antsmc;
      const FormationRunResult r = run_formation_scenario(sc, lab_controller(law, sc.orbit));
      ASSERT_TRUE(r.finite);
      err[o][l] = r.max_steady_error_m;
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    for (int o = 0; o < 2; ++o) {
      EXPECT_LT(err[o][1][axis], err[o][0][axis]) << "orbit " << o << " axis " << axis;
    }
    for (int l = 0; l < 2; ++l) {
      EXPECT_GT(err[1][l][axis], err[0][l][axis]) << "law " << l << " axis " << axis;
    }
  }
}

// Thesis §3.2 setup (Table 3.1 leader, PCF on the reference from Eq. 3.55, 1 s loop), shortened.
FormationScenario underactuated_scenario(double orbits) {
  FormationScenario sc;
  sc.orbit.inclination_rad = std::numbers::pi / 4.0;
  sc.disturbance = FormationDisturbance::None;
  sc.duration_orbits = orbits;
  sc.step_s = 1.0;
  sc.steady_state_from_orbits = 0.5;
  return sc;
}

FormationRunResult run_case(const FormationScenario& sc, UnderactuatedCase c) {
  const double n = sc.orbit.perigee_rate_rad_s();
  const auto law = UnderactuatedFormationController::make(
      table_3_2_config(c, Table3_2Reading::Corrected, n, sc.step_s), n);
  return run_formation_scenario(sc, law.value());
}

// Table 3.4 ordering (no disturbance): dropping the radial thruster (Case I) costs less Delta V
// than dropping the along-track one (Case II); the missing thruster never fires.
TEST(FormationScenario, Table3_4OrderingCaseICheaperThanCaseII) {
  const FormationScenario sc = underactuated_scenario(2.0);
  const FormationRunResult one = run_case(sc, UnderactuatedCase::NoRadialThrust);
  const FormationRunResult two = run_case(sc, UnderactuatedCase::NoAlongTrackThrust);
  ASSERT_TRUE(one.finite && two.finite);
  EXPECT_EQ(one.delta_v_per_orbit_m_s.x(), 0.0);
  EXPECT_EQ(two.delta_v_per_orbit_m_s.y(), 0.0);
  EXPECT_LT(one.delta_v_per_orbit_m_s.sum(), two.delta_v_per_orbit_m_s.sum());
  EXPECT_LT(one.max_steady_error_m.maxCoeff(), 10.0);
  EXPECT_LT(two.max_steady_error_m.maxCoeff(), 10.0);
}

// AC-11 through the runner: with no control the along-track error drifts 3.08 m per orbit.
TEST(FormationScenario, NoControlDriftsAlongTrackAsFig3_1) {
  FormationScenario sc = underactuated_scenario(3.0);
  sc.steady_state_from_orbits = 0.0;
  const FormationRunResult r = run_formation_scenario(sc, NoFormationControl{});
  EXPECT_EQ(r.delta_v_per_orbit_m_s, Eigen::Vector3d::Zero());
  EXPECT_NEAR(r.final_error_m.y() / 3.0, -3.08, 0.01);
}

// Spec ch2 checks 16-18 on the circular orbit (100 m offset, Eq. 2.87): every fault case of
// §2.3.2 on all three thrusters stays finite with bounded estimates, and the error comes back to
// the centimetre class of the fault-free run (5-14 mm; Table 2.2's ASMC is 1-6 cm) once the
// thrusters work again, where the fault leaves the physics room:
// lock in place for 0.2 orbit, float for 0.1 orbit, loss of effectiveness to 50 %. Not survived
// and reported in docs/results-formation.md: 10 % effectiveness (1 mN is below the mean radial
// push of Eq. 2.87, 1.2 mN, spec Q15) and the thesis' full orbit of float (F3).
TEST(FormationScenario, FaultCasesStayFiniteAndRecoverWhereTheThrustAllows) {
  FormationScenario sc;
  sc.initial_offset.head<3>().setConstant(100.0);
  sc.duration_orbits = 3.0;
  sc.steady_state_from_orbits = 2.0;
  const double T = sc.orbit.period_s();
  struct Case {
    std::vector<ThrusterFault> faults;
    bool recovers;
  };
  const std::vector<Case> cases = {
      {faults_on_all_axes(ThrusterFaultKind::LockInPlace, 0.5 * T, 0.7 * T), true},
      {faults_on_all_axes(ThrusterFaultKind::Float, 0.5 * T, 0.6 * T), true},
      {loss_of_effectiveness_on_all_axes(0.5, 0.02 * T), true},
      {loss_of_effectiveness_on_all_axes(0.1, 0.02 * T), false},
      {faults_on_all_axes(ThrusterFaultKind::Float, 0.5 * T, 1.5 * T), false}};
  for (const FormationLaw law : {FormationLaw::Asmc, FormationLaw::Antsmc}) {
    const FormationRunResult nominal = run_formation_scenario(sc, lab_controller(law, sc.orbit));
    for (std::size_t k = 0; k < cases.size(); ++k) {
      FormationScenario faulty = sc;
      faulty.faults = cases[k].faults;
      const FormationRunResult r = run_formation_scenario(faulty, lab_controller(law, sc.orbit));
      ASSERT_TRUE(r.finite) << k;
      EXPECT_TRUE(std::isfinite(r.final_estimates.mass_kg) &&
                  r.final_estimates.bound_N.allFinite());
      if (cases[k].recovers) {
        EXPECT_LT(nominal.max_steady_error_m.maxCoeff(), 0.02);
        EXPECT_LT(r.max_steady_error_m.maxCoeff(), 0.05)
            << "law " << static_cast<int>(law) << " case " << k;
      }
    }
  }
}

}  // namespace
}  // namespace hilstation::controllers
