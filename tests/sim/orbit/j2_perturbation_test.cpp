// Tests for sim/orbit/j2_perturbation.hpp: spec ch2 §10 checks 4 and 5 (Eqs. 2.2, 2.10-2.15).
#include "sim/orbit/j2_perturbation.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <numbers>

#include "sim/orbit/formation_reference.hpp"

namespace hilstation::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(J2Perturbation, LvlhToEciOfEq2_2IsARotationAndReducesToT3WithZeroAngles) {
  const Eigen::Matrix3d T = lvlh_to_eci(0.4, 45.0 * kDeg, 1.3);
  EXPECT_LT((T.transpose() * T - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR(T.determinant(), 1.0, 1e-15);
  const double theta = 0.9;
  const Eigen::Matrix3d T3 = lvlh_to_eci(0.0, 0.0, theta);
  Eigen::Matrix3d expected;
  expected << std::cos(theta), -std::sin(theta), 0, std::sin(theta), std::cos(theta), 0, 0, 0, 1;
  EXPECT_LT((T3 - expected).norm(), 1e-15);
  const Eigen::Vector3d R_l = T3 * Eigen::Vector3d(6878.0e3, 0, 0);
  EXPECT_LT((R_l - 6878.0e3 * Eigen::Vector3d(std::cos(theta), std::sin(theta), 0)).norm(), 1e-8);
}

TEST(J2Perturbation, EquatorialJ2AccelerationOfEq2_13IsRadialWithClosedFormMagnitude) {
  const double r = 6878.0e3;
  const Eigen::Vector3d a = j2_acceleration_eci_m_s2({r, 0, 0}, kEarthGravParam_m3_s2);
  const double expected =
      -1.5 * kEarthGravParam_m3_s2 * kEarthJ2 * kEarthRadius_m * kEarthRadius_m / std::pow(r, 4);
  EXPECT_NEAR(a.x(), expected, 1e-15);
  EXPECT_EQ(a.y(), 0.0);
  EXPECT_EQ(a.z(), 0.0);
  // Over the pole the sign flips and the magnitude doubles: (3 - 5) z.
  const Eigen::Vector3d a_pole = j2_acceleration_eci_m_s2({0, 0, r}, kEarthGravParam_m3_s2);
  EXPECT_NEAR(a_pole.z(), -2.0 * expected, 1e-15);
}

// Check 5: the differential acceleration vanishes at rho = 0 and scales linearly with |rho|.
TEST(J2Perturbation, DifferentialJ2VanishesAtLeaderAndScalesLinearly) {
  const LeaderOrbit orbit{.inclination_rad = 45.0 * kDeg};
  const Eigen::Vector3d rho(300.0, -700.0, 400.0);
  EXPECT_EQ(differential_j2_lvlh_m_s2(orbit, 6878.0e3, 0.7, Eigen::Vector3d::Zero()),
            Eigen::Vector3d::Zero());
  const Eigen::Vector3d a1 = differential_j2_lvlh_m_s2(orbit, 6878.0e3, 0.7, rho);
  const Eigen::Vector3d a2 = differential_j2_lvlh_m_s2(orbit, 6878.0e3, 0.7, 2.0 * rho);
  EXPECT_GT(a1.norm(), 0.0);
  // Second-order term relative to the first is ~ |rho| / r ~ 1e-4.
  EXPECT_LT((a2 - 2.0 * a1).norm(), 1e-3 * a2.norm());
}

// Fig. 2.2 set-up (circular 6878 km, i = 45 deg, PCF 0.5 km, phi = 0): peak |dJ2| of order
// 1e-6 m/s^2; the spec author's values are 4.28e-6 / 1.74e-6 / 2.14e-6 m/s^2.
TEST(J2Perturbation, Figure2_2PeaksMatchSpecOrderOfMagnitude) {
  const LeaderOrbit orbit{.inclination_rad = 45.0 * kDeg};
  const double n = orbit.perigee_rate_rad_s();
  const FormationGeometry pcf{FormationShape::ProjectedCircular, 500.0, 0.0};
  Eigen::Vector3d peak = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2000; ++k) {
    const double t_s = k * orbit.period_s() / 2000.0;
    const Eigen::Vector3d rho = formation_reference(pcf, n, t_s).position_m;
    peak = peak.cwiseMax(differential_j2_lvlh_m_s2(orbit, 6878.0e3, n * t_s, rho).cwiseAbs());
  }
  EXPECT_NEAR(peak.x(), 4.28e-6, 0.05e-6);
  EXPECT_NEAR(peak.y(), 1.74e-6, 0.05e-6);
  EXPECT_NEAR(peak.z(), 2.14e-6, 0.05e-6);
}

}  // namespace
}  // namespace hilstation::sim
