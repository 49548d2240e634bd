// Thesis §4.4: PD baseline (Eqs. 4.60-4.62).
#include "controllers/rwa/pd_attitude_controller.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "controllers/rwa/gain_profiles.hpp"

namespace hilstation::controllers {
namespace {

const Eigen::Matrix3d kJs = Eigen::Vector3d(0.0015, 0.0017, 0.0020).asDiagonal();

std::vector<sim::WheelMotorParams> table_motors(int n) {
  std::vector<sim::WheelMotorParams> m;
  for (int i = 0; i < n; ++i) {
    m.push_back(sim::wheel_motor_params(i + 1, sim::ModelProfile::Lab));
  }
  return m;
}

TEST(PdAttitudeController, GainsAreEq4_62WithThesisDampingAndFrequency) {
  // U9: D = 0.49 J, K = 0.1225 J, t_s = 16.3265 s.
  const Eigen::Matrix3d J = Eigen::Vector3d(0.0005, 0.0007, 0.0010).asDiagonal();
  const PdGains g = PdGains::make(thesis_profile().pd, J).value();
  EXPECT_LT((g.damping_Nm_s() - 0.49 * J).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((g.stiffness_Nm() - 0.1225 * J).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(g.settling_time_s(), 16.3265, 1e-4);
}

TEST(PdAttitudeController, RejectsTheIndefiniteThesisInertiaOfTheSkewSetFLAG2) {
  const auto A1 = distribution_skew_3p1();
  const Eigen::Matrix3d J = kJs - 1e-3 * A1 * A1.transpose();  // Jw = 1e-3 (Table 4.2)
  EXPECT_EQ(PdGains::make(thesis_profile().pd, J).error(),
            ConfigError::inertia_not_positive_definite);
  PdConfig bad = thesis_profile().pd;
  bad.damping_ratio = 0.0;
  EXPECT_EQ(PdGains::make(bad, kJs).error(), ConfigError::gain_not_positive);
}

TEST(PdAttitudeController, CommandIsEq4_60TermByTerm) {
  const auto A = WheelDistribution::of(WheelConfiguration::skew3p1);
  const auto motors = table_motors(4);
  auto c = make_pd_controller(thesis_profile(), A, motors, kJs, kJs).value();
  const sim::Quaternion q = sim::quat_normalized(sim::Quaternion(0.4, 0.4, 0.4, 0.7211103));
  const Eigen::Vector3d w_BL(0.01, -0.02, 0.03);
  const Eigen::Vector3d w_LI(-9.9e-4, -4e-4, 2.8e-4);
  const AttitudeError e = make_attitude_error(q, w_BL, w_LI);
  WheelVector omega(4);
  omega << 10.0, 20.0, -30.0, 40.0;
  const AttitudeCommand cmd = c.update(e, omega, 0.02);
  // Reference, written out.
  const Eigen::Vector3d w_BI = w_BL + w_LI;
  const double Jw = motors[0].rotor_inertia_kg_m2;
  const Eigen::Vector3d H = kJs * w_BI + A.matrix() * (Jw * omega);
  const Eigen::Vector3d u_B = w_BI.cross(H) - 0.49 * kJs * w_BL - 0.1225 * kJs * q.head<3>();
  const WheelVector u_r = A.matrix().transpose() * u_B;
  EXPECT_TRUE(cmd.valid);
  EXPECT_EQ(cmd.profile, GainProfile::thesis);
  EXPECT_LT((cmd.torque_request_B_Nm - u_B).norm(), 1e-15);
  EXPECT_LT((cmd.wheel_torque_Nm - u_r).norm(), 1e-15);
}

// Lab slew guidance: the reference's own torque, Js C_e d(omega_d)/dt, adds to Eq. 4.60.
TEST(PdAttitudeController, AddsTheGuidanceFeedforwardToTheBodyTorque) {
  const auto A = WheelDistribution::of(WheelConfiguration::orthogonal3);
  auto plain = make_pd_controller(lab_profile(), A, table_motors(3), kJs, kJs).value();
  auto guided = plain;
  AttitudeError e = make_attitude_error(sim::quat_identity(), Eigen::Vector3d(0.01, 0.0, 0.0),
                                        Eigen::Vector3d::Zero());
  const Eigen::Vector3d u_plain = plain.update(e, WheelVector::Zero(3), 0.02).torque_request_B_Nm;
  e.feedforward_torque_B_Nm = Eigen::Vector3d(1e-4, -2e-4, 3e-4);
  const Eigen::Vector3d u_guided = guided.update(e, WheelVector::Zero(3), 0.02).torque_request_B_Nm;
  EXPECT_LT((u_guided - u_plain - e.feedforward_torque_B_Nm).norm(), 1e-15);
}

TEST(PdAttitudeController, NonFiniteInputGivesNaNCommand) {
  const auto A = WheelDistribution::of(WheelConfiguration::orthogonal3);
  auto c = make_pd_controller(thesis_profile(), A, table_motors(3), kJs, kJs).value();
  AttitudeError e;
  e.omega_BI_B_rad_s.y() = std::numeric_limits<double>::infinity();
  const AttitudeCommand cmd = c.update(e, WheelVector::Zero(3), 0.02);
  EXPECT_FALSE(cmd.valid);
  EXPECT_TRUE(std::isnan(cmd.wheel_voltage_V(0)));
  EXPECT_EQ(c.status().input_rejected_count, 1u);
}

}  // namespace
}  // namespace hilstation::controllers
