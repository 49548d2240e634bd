// Tests for sim/orbit/formation_reference.hpp: spec ch2 §10 check 1, §4 schedule; spec ch3 AC-10.
#include "sim/orbit/formation_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace hilstation::sim {
namespace {

const double kN = LeaderOrbit{}.perigee_rate_rad_s();

// Check 1: Eq. 2.8 keeps |rho| = r_dc, Eq. 2.9 keeps y^2 + z^2 = r_dpc^2, both satisfy the CW
// equations and the no-drift condition dy = -2 n x.
TEST(FormationReference, CircularAndProjectedCircularOfEqs2_8And2_9AreCwSolutions) {
  const FormationGeometry cf{FormationShape::Circular, 20000.0, 0.3};
  const FormationGeometry pcf{FormationShape::ProjectedCircular, 1000.0, -1.1};
  for (int k = 0; k < 500; ++k) {
    const double t_s = 37.3 * k;
    const FormationReferencePoint c = formation_reference(cf, kN, t_s);
    const FormationReferencePoint p = formation_reference(pcf, kN, t_s);
    EXPECT_NEAR(c.position_m.norm() / cf.radius_m, 1.0, 1e-12);
    EXPECT_NEAR(p.position_m.tail<2>().norm() / pcf.radius_m, 1.0, 1e-12);
    for (const auto& [ref, r] : {std::pair{c, cf.radius_m}, std::pair{p, pcf.radius_m}}) {
      const Eigen::Vector3d& q = ref.position_m;
      const Eigen::Vector3d& v = ref.velocity_m_s;
      const Eigen::Vector3d& a = ref.acceleration_m_s2;
      const double tol = 1e-12 * kN * kN * r;
      EXPECT_NEAR(a.x() - 2.0 * kN * v.y() - 3.0 * kN * kN * q.x(), 0.0, tol);
      EXPECT_NEAR(a.y() + 2.0 * kN * v.x(), 0.0, tol);
      EXPECT_NEAR(a.z() + kN * kN * q.z(), 0.0, tol);
      EXPECT_NEAR(v.y() + 2.0 * kN * q.x(), 0.0, 1e-12 * kN * r);
    }
  }
}

TEST(FormationReference, VelocityAndAccelerationAreTimeDerivatives) {
  const FormationGeometry cf{FormationShape::Circular, 2000.0, 0.7};
  const double t_s = 1234.5;
  const double h = 1.0;
  const FormationReferencePoint p = formation_reference(cf, kN, t_s);
  const FormationReferencePoint ahead = formation_reference(cf, kN, t_s + h);
  const FormationReferencePoint behind = formation_reference(cf, kN, t_s - h);
  const Eigen::Vector3d v_fd = (ahead.position_m - behind.position_m) / (2.0 * h);
  const Eigen::Vector3d a_fd = (ahead.velocity_m_s - behind.velocity_m_s) / (2.0 * h);
  // Central difference error: (n h)^2 / 6 relative.
  EXPECT_LT((v_fd - p.velocity_m_s).norm(), 1e-6 * p.velocity_m_s.norm());
  EXPECT_LT((a_fd - p.acceleration_m_s2).norm(), 1e-6 * p.acceleration_m_s2.norm());
}

// AC-10 / Eq. 3.55: X(0) = [0, r, 0, n r / 2, 0, n r] for the PCF with phi = 0.
TEST(FormationReference, PcfInitialStateMatchesEq3_55) {
  const double r = 1000.0;
  const RelativeState X0 =
      formation_reference({FormationShape::ProjectedCircular, r, 0.0}, kN, 0.0).state();
  RelativeState expected;
  expected << 0.0, r, 0.0, 0.5 * kN * r, 0.0, kN * r;
  EXPECT_LT((X0 - expected).norm(), 1e-12);
  EXPECT_NEAR(X0[3], 5.534080e-4 * 1000.0, 1e-6);
}

// Spec ch2 §4: PCF 1 km, PCF 10 km at 2 orbits, CF 20 km at 6 orbits; the y_d steps of [D].
TEST(FormationReference, ThesisReconfigurationStepsAtTwoAndSixOrbits) {
  const FormationSchedule schedule = FormationSchedule::thesis_reconfiguration(kN);
  const double T = 2.0 * std::numbers::pi / kN;
  EXPECT_EQ(schedule.geometry_at(2.0 * T - 1.0).radius_m, 1000.0);
  EXPECT_EQ(schedule.geometry_at(2.0 * T).radius_m, 10000.0);
  EXPECT_EQ(schedule.geometry_at(6.0 * T).shape, FormationShape::Circular);
  EXPECT_EQ(schedule.geometry_at(60.0 * T).radius_m, 20000.0);
  EXPECT_NEAR(schedule.at(2.0 * T - 1e-6).position_m.y(), 1000.0, 1e-3);
  EXPECT_NEAR(schedule.at(2.0 * T).position_m.y(), 10000.0, 1e-3);
  EXPECT_NEAR(schedule.at(6.0 * T).velocity_m_s.z(), 10000.0 * std::sqrt(3.0) * kN, 1e-6);
}

}  // namespace
}  // namespace hilstation::sim
