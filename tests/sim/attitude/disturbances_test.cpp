// Tests for sim/attitude/disturbances.hpp: Eqs. 4.11-4.13, spec §13.1 U1 and U13.
#include "sim/attitude/disturbances.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hilstation::sim {
namespace {

const Eigen::Matrix3d kJs = Eigen::Vector3d(0.0015, 0.0017, 0.0020).asDiagonal();  // Table 4.2

Quaternion thesis_initial_quaternion() {
  return Quaternion(0.4, 0.4, 0.4, std::sqrt(1.0 - 0.48));  // Eq. 4.59
}

TEST(Disturbances, OrbitRateOfEq4_11ForTable4_2IsU1Value) {
  const double w0 = circular_orbit_rate_rad_s(kEarthGravParam_m3_s2, kThesisOrbitRadius_m);
  EXPECT_NEAR(w0, 1.10682e-3, 1e-8);
  EXPECT_NEAR(2.0 * M_PI / w0, 5676.8, 0.1);
}

TEST(Disturbances, OrbitRateInBodyIsAlongMinusYWhenBodyAlignsWithLvlh) {
  const Eigen::Vector3d w = orbit_rate_B_rad_s(quat_identity(), 1e-3);
  EXPECT_LT((w - Eigen::Vector3d(0.0, -1e-3, 0.0)).norm(), 1e-18);
  // Spec §11.1: omega_LI(0) at the initial attitude (4.59).
  const double w0 = circular_orbit_rate_rad_s(kEarthGravParam_m3_s2, kThesisOrbitRadius_m);
  const Eigen::Vector3d w_q0 = orbit_rate_B_rad_s(thesis_initial_quaternion(), w0);
  EXPECT_LT((w_q0 - Eigen::Vector3d(-9.9269e-4, -3.9845e-4, 2.8433e-4)).norm(), 1e-8);
}

TEST(Disturbances, GravityGradientOfEq4_12VanishesWhenAlignedAndMatchesU13AtInitialAttitude) {
  const double w0 = circular_orbit_rate_rad_s(kEarthGravParam_m3_s2, kThesisOrbitRadius_m);
  EXPECT_EQ(gravity_gradient_torque_B_Nm(quat_identity(), kJs, w0), Eigen::Vector3d::Zero());
  const Eigen::Vector3d tau = gravity_gradient_torque_B_Nm(thesis_initial_quaternion(), kJs, w0);
  EXPECT_NEAR(tau.x(), 3.5599e-10, 1e-14);
  EXPECT_NEAR(tau.y(), 1.6994e-10, 1e-14);
  EXPECT_NEAR(tau.z(), -1.6935e-10, 1e-14);
}

TEST(Disturbances, SinusoidOfEq4_13ScalesWithKdAndGrowsWithRateSquared) {
  const double t = 2.7;
  const Eigen::Vector3d w(0.1, -0.2, 0.3);
  const Eigen::Vector3d shape(std::sin(0.8 * t), std::cos(0.5 * t), std::cos(0.3 * t));
  EXPECT_LT((sinusoidal_disturbance_B_Nm(t, Eigen::Vector3d::Zero(), 1.0) - 0.5 * shape).norm(),
            1e-15);
  EXPECT_LT((sinusoidal_disturbance_B_Nm(t, w, 1e-3) - 1e-3 * (0.5 + 0.14) * shape).norm(), 1e-17);
  EXPECT_EQ(sinusoidal_disturbance_B_Nm(t, w, 0.0), Eigen::Vector3d::Zero());
}

// The forms the spacecraft model calls (C_BL computed once, the sines once per stage time) give
// exactly the numbers of the quaternion and time forms.
TEST(Disturbances, DcmAndWaveFormsOfEqs4_11To4_13EqualTheQuaternionAndTimeForms) {
  const Quaternion q = quat_normalized(Quaternion(0.3, -0.5, 0.2, 0.7));
  const Eigen::Matrix3d C = dcm_from_quat(q);
  const Eigen::Matrix3d J = Eigen::Vector3d(0.0015, 0.0017, 0.0020).asDiagonal();
  const double w0 = 0.0011;
  EXPECT_EQ(orbit_rate_B_rad_s(C, w0), orbit_rate_B_rad_s(q, w0));
  EXPECT_EQ(gravity_gradient_torque_B_Nm(C, J, w0), gravity_gradient_torque_B_Nm(q, J, w0));
  const Eigen::Vector3d w(0.01, -0.2, 0.05);
  for (const double t : {0.0, 0.001, 12.345, 600.0}) {
    EXPECT_EQ(sinusoidal_disturbance_B_Nm(disturbance_waves(t), w, 1e-4),
              sinusoidal_disturbance_B_Nm(t, w, 1e-4));
  }
}

}  // namespace
}  // namespace hilstation::sim
