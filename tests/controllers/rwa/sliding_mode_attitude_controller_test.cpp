// Thesis §4.2: adaptive sliding-mode law (Eqs. 4.29, 4.30, 4.38-4.40, 4.28).
#include "controllers/rwa/sliding_mode_attitude_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "controllers/rwa/gain_profiles.hpp"
#include "sim/attitude/spacecraft.hpp"
#include "sim/common/quaternion.hpp"

namespace hilstation::controllers {
namespace {

constexpr double kDt_s = 0.02;  // 50 Hz

std::vector<sim::WheelMotorParams> table_motors(int n) {
  std::vector<sim::WheelMotorParams> m;
  for (int i = 0; i < n; ++i) {
    m.push_back(sim::wheel_motor_params(i + 1, sim::ModelProfile::Lab));
  }
  return m;
}

SlidingModeAttitudeController make_controller(const AttitudeControlProfile& profile,
                                              WheelConfiguration config) {
  const auto A = WheelDistribution::of(config);
  const auto motors = table_motors(A.wheel_count());
  return make_sliding_mode_controller(profile, A, motors).value();
}

sim::Quaternion thesis_q0() {
  const double q4 = std::sqrt(1.0 - 3.0 * 0.16);  // Eq. 4.59, positive root
  return sim::Quaternion(0.4, 0.4, 0.4, q4);
}

AttitudeError error_at(const sim::Quaternion& q_BL, const Eigen::Vector3d& omega_BL) {
  return make_attitude_error(q_BL, omega_BL, Eigen::Vector3d::Zero());
}

TEST(SlidingModeAttitudeController, SurfaceMatchesEq4_29AtThesisInitialState) {
  // U10: sigma(0) = beta q_v0 = [0.24, 0.24, 0.24] (omega_e = 0, q4e > 0).
  auto c = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  c.update(error_at(thesis_q0(), Eigen::Vector3d::Zero()), WheelVector::Zero(3), kDt_s);
  EXPECT_LT((c.status().sigma_B_rad_s - Eigen::Vector3d::Constant(0.24)).norm(), 1e-12);
  EXPECT_EQ(c.status().sgn_q4e, 1.0);
}

TEST(SlidingModeAttitudeController, SurfaceFlipsWithTheSignOfQ4eEq4_29) {
  auto c = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  const sim::Quaternion q(0.1, -0.2, 0.3, -std::sqrt(1.0 - 0.14));
  const Eigen::Vector3d w(0.01, 0.02, -0.03);
  c.update(error_at(q, w), WheelVector::Zero(3), kDt_s);
  const Eigen::Vector3d expected = w - 0.6 * q.head<3>();
  EXPECT_LT((c.status().sigma_B_rad_s - expected).norm(), 1e-15);
  EXPECT_EQ(c.status().sgn_q4e, -1.0);
}

TEST(SlidingModeAttitudeController, LabSurfaceCapsTheRateItDemands) {
  // Eq. 4.29 with |beta q_e| limited to surface_rate_limit_rad_s (lab): at the thesis initial
  // attitude beta q_v0 = 2 * 0.4 per axis, capped to 0.15 rad/s along the same direction.
  auto profile = lab_profile();
  auto c = make_controller(profile, WheelConfiguration::orthogonal3);
  const Eigen::Vector3d w(0.01, 0.0, -0.02);
  c.update(error_at(thesis_q0(), w), WheelVector::Constant(3, 200.0), kDt_s);
  const Eigen::Vector3d expected =
      w + profile.smc.surface_rate_limit_rad_s * Eigen::Vector3d::Constant(1.0).normalized();
  EXPECT_LT((c.status().sigma_B_rad_s - expected).norm(), 1e-12);
  // Near the target the cap is inactive and the printed surface applies.
  const sim::Quaternion small(0.001, -0.002, 0.0005, std::sqrt(1.0 - 5.25e-6));
  c.update(error_at(small, w), WheelVector::Constant(3, 200.0), kDt_s);
  EXPECT_LT((c.status().sigma_B_rad_s - (w + profile.smc.beta_1_s * small.head<3>())).norm(),
            1e-12);
}

TEST(SlidingModeAttitudeController, IntegralTermAccumulatesSigmaInsideTheLayerOnly) {
  // u_B -= k_i * integral(sigma dt), integrated with the previous update's sigma and only while
  // |sigma_k| < epsilon. Compared with the same law without the term.
  auto with = lab_profile();
  auto without = lab_profile();
  without.smc.integral_gain_Nm = 0.0;
  auto a = make_controller(with, WheelConfiguration::orthogonal3);
  auto b = make_controller(without, WheelConfiguration::orthogonal3);
  const sim::Quaternion q(0.0005, 0.0, 0.0, std::sqrt(1.0 - 2.5e-7));
  const Eigen::Vector3d w(0.0, 0.0, 0.1);  // sigma_z = 0.1 > epsilon: never integrated
  constexpr int kSteps = 50;
  AttitudeCommand ca, cb;
  for (int k = 0; k < kSteps; ++k) {
    ca = a.update(error_at(q, w), WheelVector::Constant(3, 200.0), kDt_s);
    cb = b.update(error_at(q, w), WheelVector::Constant(3, 200.0), kDt_s);
  }
  const double sigma_x = a.status().sigma_B_rad_s.x();
  ASSERT_LT(std::abs(sigma_x), with.smc.boundary_layer_rad_s);
  const Eigen::Vector3d du = ca.torque_request_B_Nm - cb.torque_request_B_Nm;
  EXPECT_NEAR(du.x(), -with.smc.integral_gain_Nm * sigma_x * (kSteps - 1) * kDt_s, 1e-12);
  EXPECT_NEAR(du.y(), 0.0, 1e-15);
  EXPECT_NEAR(du.z(), 0.0, 1e-15);
}

TEST(SlidingModeAttitudeController, SignOfQ4eIsPlusOneAtZeroEq4_30) {
  // U11.
  EXPECT_EQ(sgn_q4e(0.0), 1.0);
  EXPECT_EQ(sgn_q4e(-0.0), 1.0);
  EXPECT_EQ(sgn_q4e(-1e-300), -1.0);
  EXPECT_EQ(sgn_sigma(0.0), 0.0);  // FLAG-5: sgn(0) = 0 in the switching term
  EXPECT_EQ(sat_unit(3.0), 1.0);
  EXPECT_EQ(sat_unit(-0.25), -0.25);
}

TEST(SlidingModeAttitudeController, ThesisGainsGiveTheoremBoundEps0OfFiveHundredths) {
  // U12: eps0 = b1 zeta^2 / (4 b2) = 0.05 for zeta = 1 (Theorem 4.1).
  const SmcConfig g = thesis_profile().smc;
  constexpr double kZeta = 1.0;
  EXPECT_NEAR(g.b1_1_s * kZeta * kZeta / (4.0 * g.b2_1_Nm), 0.05, 1e-15);
}

TEST(SlidingModeAttitudeController, ThesisProfileCarriesPrintedGains) {
  const SmcConfig g = thesis_profile().smc;
  EXPECT_EQ(g.alpha_Nm_s, 0.1);
  EXPECT_EQ(g.beta_1_s, 0.6);
  EXPECT_EQ(g.b1_1_s, 0.5);
  EXPECT_EQ(g.b2_1_Nm, 2.5);
  EXPECT_EQ(g.p0_Nm, 1.0);
  EXPECT_EQ(g.p1_Nm, 2.0);
  EXPECT_EQ(g.switching, SwitchingFunction::sign);
  EXPECT_EQ(g.allocation, Allocation::transpose);
  EXPECT_EQ(g.rho0, 0.0);
  EXPECT_TRUE(std::isinf(g.rho_max));
}

TEST(SlidingModeAttitudeController, GainsFactoryRejectsInvalidGains) {
  SmcConfig c = thesis_profile().smc;
  c.alpha_Nm_s = 0.0;
  EXPECT_EQ(SmcGains::make(c).error(), ConfigError::gain_not_positive);
  c = thesis_profile().smc;
  c.b2_1_Nm = -1.0;
  EXPECT_EQ(SmcGains::make(c).error(), ConfigError::gain_negative);
  c = thesis_profile().smc;
  c.switching = SwitchingFunction::boundary_layer;
  EXPECT_EQ(SmcGains::make(c).error(), ConfigError::boundary_layer_not_positive);
  c = thesis_profile().smc;
  c.rho0 = 3.0;
  c.rho_max = 2.0;
  EXPECT_EQ(SmcGains::make(c).error(), ConfigError::rho_limit_below_rho0);
  c = thesis_profile().smc;
  c.max_dt_s = 3.0;  // b1 * max_dt = 1.5
  EXPECT_EQ(SmcGains::make(c).error(), ConfigError::adaptation_step_unstable);
  c = thesis_profile().smc;
  c.beta_1_s = std::nan("");
  EXPECT_EQ(SmcGains::make(c).error(), ConfigError::not_finite);
  EXPECT_TRUE(SmcGains::make(thesis_profile().smc).has_value());
  EXPECT_TRUE(SmcGains::make(lab_profile().smc).has_value());
}

TEST(SlidingModeAttitudeController, FirstUpdateIgnoresDtAndUsesRho0) {
  AttitudeControlProfile p = thesis_profile();
  p.smc.rho0 = 0.7;
  auto c = make_controller(p, WheelConfiguration::orthogonal3);
  c.update(error_at(thesis_q0(), Eigen::Vector3d::Zero()), WheelVector::Zero(3), 1e6);
  EXPECT_TRUE(c.status().first_update);
  EXPECT_EQ(c.status().rho, 0.7);
  EXPECT_FALSE(c.status().dt_clamped);
  c.update(error_at(thesis_q0(), Eigen::Vector3d::Zero()), WheelVector::Zero(3), kDt_s);
  EXPECT_FALSE(c.status().first_update);
  EXPECT_NE(c.status().rho, 0.7);
}

TEST(SlidingModeAttitudeController, RhoFollowsForwardEulerOfEq4_40OverTheElapsedInterval) {
  auto c = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  const AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d(0.01, 0.0, -0.02));
  c.update(e, WheelVector::Zero(3), kDt_s);
  const double eta0 = c.status().eta_Nm;
  const double sigma0 = c.status().sigma_norm_rad_s;
  c.update(e, WheelVector::Zero(3), kDt_s);
  EXPECT_NEAR(c.status().rho, kDt_s * (2.5 * eta0 * sigma0), 1e-15);  // rho0 = 0
  const double rho1 = c.status().rho;
  c.update(e, WheelVector::Zero(3), 0.05);
  EXPECT_NEAR(c.status().rho, rho1 + 0.05 * (-0.5 * rho1 + 2.5 * eta0 * sigma0), 1e-15);
}

TEST(SlidingModeAttitudeController, InvalidDtAdvancesNothingAndIsCounted) {
  auto c = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  const AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d::Zero());
  c.update(e, WheelVector::Zero(3), kDt_s);
  c.update(e, WheelVector::Zero(3), kDt_s);
  const double rho = c.status().rho;
  for (const double bad : {0.0, -0.02, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const AttitudeCommand cmd = c.update(e, WheelVector::Zero(3), bad);
    EXPECT_TRUE(cmd.valid);
    EXPECT_TRUE(c.status().dt_rejected);
    EXPECT_EQ(c.status().rho, rho);
  }
  EXPECT_EQ(c.status().dt_rejected_count, 4u);
}

TEST(SlidingModeAttitudeController, LongDtIsClampedToMaxDt) {
  auto c = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  const AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d::Zero());
  c.update(e, WheelVector::Zero(3), kDt_s);
  const double drive = 2.5 * c.status().eta_Nm * c.status().sigma_norm_rad_s;
  c.update(e, WheelVector::Zero(3), 10.0);
  EXPECT_TRUE(c.status().dt_clamped);
  EXPECT_EQ(c.status().dt_clamped_count, 1u);
  EXPECT_NEAR(c.status().rho, 0.5 * drive, 1e-15);  // max_dt_s = 0.5
}

TEST(SlidingModeAttitudeController, RhoStopsAtItsUpperLimit) {
  AttitudeControlProfile p = thesis_profile();
  p.smc.rho_max = 0.05;
  auto c = make_controller(p, WheelConfiguration::orthogonal3);
  const AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d::Zero());
  for (int k = 0; k < 200; ++k) {
    c.update(e, WheelVector::Zero(3), kDt_s);
  }
  EXPECT_EQ(c.status().rho, 0.05);
  EXPECT_TRUE(c.status().rho_at_limit);
}

TEST(SlidingModeAttitudeController, RhoGrowthFreezesWhileAWheelIsSaturated) {
  // Lab profile: the large thesis error saturates the wheels; rho must not wind up.
  auto c = make_controller(lab_profile(), WheelConfiguration::orthogonal3);
  const AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d(3.0, 3.0, 3.0));
  c.update(e, WheelVector::Zero(3), kDt_s);
  ASSERT_TRUE(c.status().any_saturated());
  c.update(e, WheelVector::Zero(3), kDt_s);
  EXPECT_TRUE(c.status().rho_frozen);
  EXPECT_EQ(c.status().rho, 0.0);
}

TEST(SlidingModeAttitudeController, NonFiniteInputGivesNaNCommandAndKeepsRho) {
  auto c = make_controller(thesis_profile(), WheelConfiguration::skew3p1);
  const AttitudeError good = error_at(thesis_q0(), Eigen::Vector3d::Zero());
  c.update(good, WheelVector::Zero(4), kDt_s);
  c.update(good, WheelVector::Zero(4), kDt_s);
  const double rho = c.status().rho;
  AttitudeError bad = good;
  bad.omega_e_B_rad_s.x() = std::nan("");
  const AttitudeCommand cmd = c.update(bad, WheelVector::Zero(4), kDt_s);
  EXPECT_FALSE(cmd.valid);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(std::isnan(cmd.wheel_voltage_V(i)));
  }
  EXPECT_TRUE(c.status().input_rejected);
  EXPECT_EQ(c.status().input_rejected_count, 1u);
  WheelVector nan_speeds = WheelVector::Zero(4);
  nan_speeds(3) = std::nan("");
  EXPECT_FALSE(c.update(good, nan_speeds, kDt_s).valid);
  EXPECT_EQ(c.status().rho, rho);
  EXPECT_TRUE(c.update(good, WheelVector::Zero(4), kDt_s).valid);
}

TEST(SlidingModeAttitudeController, ResetRestoresRho0AndTheFirstUpdateRule) {
  auto c = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  const AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d::Zero());
  for (int k = 0; k < 10; ++k) {
    c.update(e, WheelVector::Zero(3), kDt_s);
  }
  ASSERT_GT(c.status().rho, 0.0);
  c.reset();
  EXPECT_EQ(c.status().rho, 0.0);
  EXPECT_EQ(c.status().update_count, 0u);
  c.update(e, WheelVector::Zero(3), kDt_s);
  EXPECT_TRUE(c.status().first_update);
  EXPECT_EQ(c.status().rho, 0.0);
}

TEST(SlidingModeAttitudeController, StatusAndCommandSayWhichProfile) {
  auto thesis = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  auto lab = make_controller(lab_profile(), WheelConfiguration::orthogonal3);
  const AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d::Zero());
  EXPECT_EQ(thesis.update(e, WheelVector::Zero(3), kDt_s).profile, GainProfile::thesis);
  EXPECT_EQ(thesis.status().profile, GainProfile::thesis);
  EXPECT_EQ(lab.update(e, WheelVector::Zero(3), kDt_s).profile, GainProfile::lab);
  EXPECT_EQ(lab.status().profile, GainProfile::lab);
  EXPECT_EQ(to_string(GainProfile::lab), "lab");
}

TEST(SlidingModeAttitudeController, ThesisLawDemandsAtLeastOneNewtonMetreFLAG13) {
  // With p0 = 1 the switching term alone is >= 1 N m per axis, > 100x the 8.68 mNm rating.
  auto c = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  const AttitudeCommand cmd =
      c.update(error_at(thesis_q0(), Eigen::Vector3d::Zero()), WheelVector::Zero(3), kDt_s);
  EXPECT_GE(cmd.torque_request_B_Nm.cwiseAbs().minCoeff(), 1.0);
}

TEST(SlidingModeAttitudeController, BoundaryLayerIsContinuousAcrossSigmaZero) {
  AttitudeControlProfile p = lab_profile();
  p.drive_limits = {};  // look at the law, not the clamps
  p.dead_zone_compensation = false;
  auto c = make_controller(p, WheelConfiguration::orthogonal3);
  const double eps = p.smc.boundary_layer_rad_s;
  double previous = std::nan("");
  double max_jump = 0.0;
  for (double w = -2.0 * eps; w <= 2.0 * eps; w += eps / 1000.0) {
    c.reset();
    const AttitudeCommand cmd = c.update(error_at(sim::quat_identity(), Eigen::Vector3d(w, 0, 0)),
                                         WheelVector::Zero(3), kDt_s);
    if (!std::isnan(previous)) {
      max_jump = std::max(max_jump, std::abs(cmd.torque_request_B_Nm.x() - previous));
    }
    previous = cmd.torque_request_B_Nm.x();
  }
  // Lipschitz bound: (alpha + (rho + 1) eta / eps) * step, rho = 0, eta ~ p0 + p1 |w|.
  const double eta_max = p.smc.p0_Nm + p.smc.p1_Nm * 2.0 * eps;
  EXPECT_LE(max_jump, (p.smc.alpha_Nm_s + eta_max / eps) * eps / 1000.0 * 1.0001);
  // The printed sgn law jumps by 2 (rho + 1) eta = 2 p0 at sigma = 0.
  auto t = make_controller(thesis_profile(), WheelConfiguration::orthogonal3);
  const double below = t.update(error_at(sim::quat_identity(), Eigen::Vector3d(-1e-9, 0, 0)),
                                WheelVector::Zero(3), kDt_s)
                           .torque_request_B_Nm.x();
  t.reset();
  const double above = t.update(error_at(sim::quat_identity(), Eigen::Vector3d(1e-9, 0, 0)),
                                WheelVector::Zero(3), kDt_s)
                           .torque_request_B_Nm.x();
  EXPECT_NEAR(below - above, 2.0, 1e-6);
}

TEST(SlidingModeAttitudeController, BoundaryLayerEqualsSignLawOutsideTheLayer) {
  AttitudeControlProfile bl = thesis_profile();
  bl.smc.switching = SwitchingFunction::boundary_layer;
  bl.smc.boundary_layer_rad_s = 0.01;
  auto a = make_controller(bl, WheelConfiguration::pyramid4);
  auto b = make_controller(thesis_profile(), WheelConfiguration::pyramid4);
  const AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d(0.05, -0.1, 0.2));
  const AttitudeCommand ca = a.update(e, WheelVector::Zero(4), kDt_s);
  const AttitudeCommand cb = b.update(e, WheelVector::Zero(4), kDt_s);
  EXPECT_LT((ca.wheel_torque_Nm - cb.wheel_torque_Nm).norm(), 1e-15);
}

// Lab slew guidance: the reference's own torque adds to the bracket of Eq. 4.39, nothing else.
TEST(SlidingModeAttitudeController, AddsTheGuidanceFeedforwardToTheBodyTorque) {
  auto plain = make_controller(lab_profile(), WheelConfiguration::orthogonal3);
  auto guided = plain;
  AttitudeError e = error_at(thesis_q0(), Eigen::Vector3d(0.01, 0.02, 0.03));
  const Eigen::Vector3d u_plain = plain.update(e, WheelVector::Zero(3), kDt_s).torque_request_B_Nm;
  e.feedforward_torque_B_Nm = Eigen::Vector3d(1e-4, -2e-4, 3e-4);
  const Eigen::Vector3d u_guided = guided.update(e, WheelVector::Zero(3), kDt_s).torque_request_B_Nm;
  EXPECT_LT((u_guided - u_plain - e.feedforward_torque_B_Nm).norm(), 1e-15);
}

TEST(SlidingModeAttitudeController, VoltagesFollowEq4_28FromTheWheelTorques) {
  auto c = make_controller(thesis_profile(), WheelConfiguration::skew3p1);
  WheelVector omega(4);
  omega << 10.0, -20.0, 30.0, 5.0;
  const AttitudeCommand cmd =
      c.update(error_at(thesis_q0(), Eigen::Vector3d(0.01, 0.02, 0.03)), omega, kDt_s);
  const double k[4] = {0.0082, 0.0080, 0.0071, 0.0075};  // Table 4.1, Kb = Kt
  for (int i = 0; i < 4; ++i) {
    const double s_rpm = omega(i) * 60.0 / (2.0 * M_PI);
    const double tau_f = 7.06e-4 * (s_rpm > 0 ? 1.0 : -1.0) + 1.21e-6 * s_rpm;
    const double e_a = k[i] * omega(i) - 0.6 / k[i] * (cmd.wheel_torque_Nm(i) - tau_f);
    EXPECT_NEAR(cmd.wheel_voltage_V(i), e_a, 1e-9 * std::max(1.0, std::abs(e_a)));
  }
}

// --- Independent slow reference transcription of Eqs. 4.29, 4.38, 4.39, 4.40 ---------------

struct ReferenceLaw {
  SmcConfig g;
  DistributionMatrix A;
  double rho;
  bool has_previous = false;
  double previous_eta = 0.0;
  double previous_sigma_norm = 0.0;

  // Returns u_r exactly as Eq. 4.39 is printed: A^T inside each term, element-wise sgn.
  std::vector<double> step(const double qe[4], const double we[3], const double qv[3],
                           const double w_BL[3], double dt) {
    if (has_previous) {
      rho = rho + dt * (-g.b1_1_s * rho + g.b2_1_Nm * previous_eta * previous_sigma_norm);
      rho = std::min(std::max(rho, 0.0), g.rho_max);
    }
    const double s = qe[3] >= 0.0 ? 1.0 : -1.0;
    double sigma[3];
    double sigma_sq = 0.0;
    for (int k = 0; k < 3; ++k) {
      sigma[k] = we[k] + g.beta_1_s * s * qe[k];
      sigma_sq += sigma[k] * sigma[k];
    }
    double x_sq = 0.0;
    for (int k = 0; k < 3; ++k) {
      x_sq += qv[k] * qv[k] + w_BL[k] * w_BL[k];
    }
    const double eta = g.p0_Nm + g.p1_Nm * std::sqrt(x_sq);
    const int n = static_cast<int>(A.cols());
    std::vector<double> u(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
      double term1 = 0.0;
      double term2 = 0.0;
      for (int k = 0; k < 3; ++k) {
        double sw = 0.0;
        if (g.switching == SwitchingFunction::sign) {
          sw = sigma[k] > 0 ? 1.0 : (sigma[k] < 0 ? -1.0 : 0.0);
        } else {
          sw = std::min(1.0, std::max(-1.0, sigma[k] / g.boundary_layer_rad_s));
        }
        term1 += A(k, i) * sigma[k];
        term2 += A(k, i) * sw;
      }
      u[static_cast<std::size_t>(i)] = -g.alpha_Nm_s * term1 - (rho + 1.0) * eta * term2;
    }
    has_previous = true;
    previous_eta = eta;
    previous_sigma_norm = std::sqrt(sigma_sq);
    return u;
  }
};

struct SweepCase {
  const char* name;
  WheelConfiguration config;
  double alpha, beta, b1, b2, p0, p1;
  SwitchingFunction switching;
  double epsilon;
  double rho_max;
};

class SlidingModeReferenceSweep : public ::testing::TestWithParam<SweepCase> {};

TEST_P(SlidingModeReferenceSweep, MatchesSlowReferenceTranscriptionOfEq4_39And4_40) {
  // Tolerance: 1e-12 relative to the command size (the two differ only in summation order).
  const SweepCase& sc = GetParam();
  AttitudeControlProfile p = thesis_profile();
  p.smc.alpha_Nm_s = sc.alpha;
  p.smc.beta_1_s = sc.beta;
  p.smc.b1_1_s = sc.b1;
  p.smc.b2_1_Nm = sc.b2;
  p.smc.p0_Nm = sc.p0;
  p.smc.p1_Nm = sc.p1;
  p.smc.switching = sc.switching;
  p.smc.boundary_layer_rad_s = sc.epsilon;
  p.smc.rho_max = sc.rho_max;
  auto c = make_controller(p, sc.config);
  const auto A = WheelDistribution::of(sc.config);
  ReferenceLaw ref{p.smc, A.matrix(), p.smc.rho0};

  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_real_distribution<double> dt_dist(0.005, 0.05);
  for (int step = 0; step < 200; ++step) {
    const sim::Quaternion q_BL =
        sim::quat_normalized(sim::Quaternion(uni(rng), uni(rng), uni(rng), uni(rng)));
    const sim::Quaternion q_BdL =
        sim::quat_normalized(sim::Quaternion(0.2 * uni(rng), 0.2 * uni(rng), 0.2 * uni(rng), 1.0));
    const Eigen::Vector3d w_BL(0.3 * uni(rng), 0.3 * uni(rng), 0.3 * uni(rng));
    const Eigen::Vector3d w_d(0.05 * uni(rng), 0.05 * uni(rng), 0.05 * uni(rng));
    const double dt = dt_dist(rng);
    const AttitudeError e = make_attitude_error(q_BL, w_BL, Eigen::Vector3d::Zero(), q_BdL, w_d);
    const AttitudeCommand cmd = c.update(e, WheelVector::Constant(A.wheel_count(), 1.0), dt);
    const double qe[4] = {e.q_e_BBd(0), e.q_e_BBd(1), e.q_e_BBd(2), e.q_e_BBd(3)};
    const double we[3] = {e.omega_e_B_rad_s(0), e.omega_e_B_rad_s(1), e.omega_e_B_rad_s(2)};
    const double qv[3] = {q_BL(0), q_BL(1), q_BL(2)};
    const double wbl[3] = {w_BL(0), w_BL(1), w_BL(2)};
    const std::vector<double> u_ref = ref.step(qe, we, qv, wbl, dt);
    ASSERT_NEAR(c.status().rho, ref.rho, 1e-12 * std::max(1.0, ref.rho)) << "step " << step;
    for (int i = 0; i < A.wheel_count(); ++i) {
      const double scale = std::max(1e-3, std::abs(u_ref[static_cast<std::size_t>(i)]));
      ASSERT_NEAR(cmd.wheel_torque_Nm(i), u_ref[static_cast<std::size_t>(i)], 1e-12 * scale)
          << "step " << step << " wheel " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    GainsAndConfigurations, SlidingModeReferenceSweep,
    ::testing::Values(
        SweepCase{"ThesisI3", WheelConfiguration::orthogonal3, 0.1, 0.6, 0.5, 2.5, 1.0, 2.0,
                  SwitchingFunction::sign, 0.0, std::numeric_limits<double>::infinity()},
        SweepCase{"ThesisA1", WheelConfiguration::skew3p1, 0.1, 0.6, 0.5, 2.5, 1.0, 2.0,
                  SwitchingFunction::sign, 0.0, std::numeric_limits<double>::infinity()},
        SweepCase{"ThesisA2", WheelConfiguration::pyramid4, 0.1, 0.6, 0.5, 2.5, 1.0, 2.0,
                  SwitchingFunction::sign, 0.0, std::numeric_limits<double>::infinity()},
        SweepCase{"LiteralP1Only", WheelConfiguration::orthogonal3, 0.1, 0.6, 0.5, 2.5, 1e-9, 1.0,
                  SwitchingFunction::sign, 0.0, std::numeric_limits<double>::infinity()},
        SweepCase{"FastAdaptationA2", WheelConfiguration::pyramid4, 0.3, 1.2, 1.5, 40.0, 0.2,
                  0.5, SwitchingFunction::sign, 0.0, std::numeric_limits<double>::infinity()},
        SweepCase{"BoundaryLayerA1", WheelConfiguration::skew3p1, 0.01, 0.6, 0.5, 5000.0, 5e-4,
                  1e-3, SwitchingFunction::boundary_layer, 0.15, 2.0},
        SweepCase{"ThinLayerLimitedRho", WheelConfiguration::orthogonal3, 0.05, 0.3, 0.1, 10.0,
                  0.5, 0.5, SwitchingFunction::boundary_layer, 0.02, 0.3}),
    [](const ::testing::TestParamInfo<SweepCase>& param_info) {
      return std::string(param_info.param.name);
    });

// --- Closed loop on sim's spacecraft: what the lab profile is for ----------------------------

struct ClosedLoopResult {
  double max_late_angle_deg = 0.0;  // largest principal angle of q_BL in the last 20 s
  double max_abs_voltage_V = 0.0;
  double max_abs_wheel_speed_rad_s = 0.0;
  double final_rho = 0.0;
  bool all_valid = true;
};

// Lab plant of sim/ (Jw = 9.93e-6, +-5 V, 5000 rpm) at 50 Hz from the thesis initial attitude.
// The board dead zone is switched off here: with it the loop limit-cycles (see
// docs/thesis-deviations.md), which this test does not claim to fix.
ClosedLoopResult run_lab_regulation(WheelConfiguration config, double disturbance_scale,
                                    double duration_s) {
  const auto A = WheelDistribution::of(config);
  sim::SpacecraftParams params = sim::spacecraft_params(sim::ModelProfile::Lab, A.matrix());
  for (auto& w : params.wheels) {
    w.dead_zone_V = 0.0;
  }
  params.disturbance.sinusoid_scale = disturbance_scale;
  EXPECT_EQ(sim::check_params(params), sim::SpacecraftParamsStatus::Ok);
  const sim::SpacecraftModel model(params);
  const std::vector<sim::WheelMotorParams> motors(params.wheels.begin(),
                                                  params.wheels.begin() + A.wheel_count());
  AttitudeControlProfile profile = lab_profile();
  profile.dead_zone_compensation = false;
  auto c = make_sliding_mode_controller(profile, A, motors).value();
  sim::SpacecraftState x = model.state_held_in_lvlh(thesis_q0());
  sim::SpacecraftInput u;
  u.drive = sim::WheelDrive::Voltage;
  ClosedLoopResult r;
  constexpr int kSubsteps = 4;
  double t = 0.0;
  const int steps = static_cast<int>(duration_s / kDt_s);
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector3d w_BL = model.omega_BL_B_rad_s(x);
    const AttitudeError e = make_attitude_error(x.q_BL, w_BL, x.omega_BI_B_rad_s - w_BL);
    const WheelVector omega = x.wheel_speed_rad_s;
    const AttitudeCommand cmd = c.update(e, omega, kDt_s);
    r.all_valid = r.all_valid && cmd.valid && x.q_BL.allFinite();
    if (!r.all_valid) {
      break;
    }
    u.voltage_V = sim::WheelVector::Zero(sim::kMaxWheels);
    u.voltage_V.head(A.wheel_count()) = cmd.wheel_voltage_V;
    r.max_abs_voltage_V = std::max(r.max_abs_voltage_V, cmd.wheel_voltage_V.cwiseAbs().maxCoeff());
    for (int s = 0; s < kSubsteps; ++s) {
      x = model.step(t, x, u, kDt_s / kSubsteps);
      t += kDt_s / kSubsteps;
    }
    r.max_abs_wheel_speed_rad_s =
        std::max(r.max_abs_wheel_speed_rad_s, x.wheel_speed_rad_s.cwiseAbs().maxCoeff());
    if (t > duration_s - 20.0) {
      const double angle_deg =
          2.0 * std::acos(std::min(1.0, std::abs(x.q_BL.w()))) * 180.0 / M_PI;
      r.max_late_angle_deg = std::max(r.max_late_angle_deg, angle_deg);
    }
  }
  r.final_rho = c.status().rho;
  return r;
}

void expect_within_hardware(const ClosedLoopResult& r) {
  EXPECT_TRUE(r.all_valid);
  EXPECT_LE(r.max_abs_voltage_V, 5.0);          // Table 4.3 module voltage
  EXPECT_LT(r.max_abs_wheel_speed_rad_s, 523.6);  // Table 4.3, 5000 rpm
}

TEST(SlidingModeAttitudeController, LabProfileSettlesInsideHalfADegreeAt50HzWithoutDisturbance) {
  // Cases I-III fault-free, k_d = 0: inside the thesis' HIL band of 0.5 deg after 40 s.
  for (const auto config : {WheelConfiguration::orthogonal3, WheelConfiguration::skew3p1,
                            WheelConfiguration::pyramid4}) {
    const ClosedLoopResult r = run_lab_regulation(config, 0.0, 60.0);
    expect_within_hardware(r);
    EXPECT_LT(r.max_late_angle_deg, 0.5) << "config " << static_cast<int>(config);
  }
}

TEST(SlidingModeAttitudeController, LabProfileStaysBoundedUnderLabDisturbanceAt50Hz) {
  // k_d = 1e-3 (sim lab default, FLAG-4): >= 0.5 mNm per axis, 60x the gravity gradient. The
  // boundary layer trades it for a bounded residual; 4 deg is our tolerance, not a thesis number.
  for (const auto config : {WheelConfiguration::orthogonal3, WheelConfiguration::skew3p1,
                            WheelConfiguration::pyramid4}) {
    const ClosedLoopResult r = run_lab_regulation(config, 1e-3, 60.0);
    expect_within_hardware(r);
    EXPECT_LT(r.max_late_angle_deg, 4.0) << "config " << static_cast<int>(config);
  }
}

}  // namespace
}  // namespace hilstation::controllers
