// Tests for controllers/formation_scenario.hpp: fault invariants in closed loop (spec ch2
// check 7) and the Table 2.2 orderings (check 12) for the lab profiles.
#include "controllers/formation_scenario.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace hilstation::controllers
