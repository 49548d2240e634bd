// Tests for controllers/formation/formation_scenario.hpp: fault invariants in closed loop (spec ch2
// check 7) and the Table 2.2 orderings (check 12) for the lab profiles.
#include "controllers/formation/formation_scenario.hpp"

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

// Eq. 3.56 on a case with a closed form: every thruster locked in place from t = 0 at the first,
// saturated command, so |u_f| = 1e-3 m/s^2 per axis all run long: J = 3 (1e-3)^2 tau, and the
// Cauchy-Schwarz bound J >= sum_i (integral |u_i| dt)^2 / tau is met with equality.
TEST(FormationScenario, ControlEffortOfEq3_56IsTheIntegralOfTheSquaredSpecificForce) {
  FormationScenario sc;
  sc.initial_offset.head<3>().setConstant(100.0);
  sc.duration_orbits = 0.1;
  sc.faults = faults_on_all_axes(ThrusterFaultKind::LockInPlace, 0.0, 1e9);
  Eigen::Vector3d first_command_N = Eigen::Vector3d::Zero();
  const FormationRunResult r = run_formation_scenario(
      sc, lab_controller(FormationLaw::Asmc, sc.orbit), [&](const FormationStepRecord& rec) {
        if (rec.t_s == 0.0) first_command_N = rec.control.thrust_N;
      });
  ASSERT_TRUE(r.finite);
  ASSERT_EQ(first_command_N.cwiseAbs(), Eigen::Vector3d::Constant(0.01));  // saturated, 10 mN
  const double tau_s = std::round(sc.duration_orbits * r.orbit_period_s / sc.step_s) * sc.step_s;
  EXPECT_NEAR(r.control_effort_m2_s3, 3.0 * 1e-6 * tau_s, 1e-9 * r.control_effort_m2_s3);
  const Eigen::Vector3d impulse_m_s = r.delta_v_per_orbit_m_s * sc.duration_orbits;
  EXPECT_NEAR(r.control_effort_m2_s3, impulse_m_s.squaredNorm() / tau_s,
              1e-9 * r.control_effort_m2_s3);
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

FormationRunResult run_case(const FormationScenario& sc, UnderactuatedCase c,
                            const FormationObserver& observer = {}) {
  const double n = sc.orbit.perigee_rate_rad_s();
  const auto law = UnderactuatedFormationController::make(
      table_3_2_config(c, Table3_2Reading::Corrected, n, sc.step_s), n);
  return run_formation_scenario(sc, law.value(), observer);
}

// J of Eq. 3.56 from `from_orbits` to the end of the run.
double effort_after(const FormationScenario& sc, UnderactuatedCase c, double from_orbits) {
  double at_from = 0.0;
  const FormationRunResult r = run_case(sc, c, [&](const FormationStepRecord& rec) {
    if (rec.t_s <= from_orbits * sc.orbit.period_s()) at_from = rec.control_effort_m2_s3;
  });
  EXPECT_TRUE(r.finite);
  return r.control_effort_m2_s3 - at_from;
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

// Fig. 3.12 ordering (no disturbance): Case I spends less control effort J than Case II once the
// start is over (in the first samples the printed law saturates; docs/results-formation.md).
TEST(FormationScenario, Fig3_12OrderingCaseIBelowCaseIIAfterTheStart) {
  const FormationScenario sc = underactuated_scenario(3.0);
  const double one = effort_after(sc, UnderactuatedCase::NoRadialThrust, 1.0);
  const double two = effort_after(sc, UnderactuatedCase::NoAlongTrackThrust, 1.0);
  EXPECT_GT(one, 0.0);
  EXPECT_LT(one, two);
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
