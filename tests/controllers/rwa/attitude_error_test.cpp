// Thesis §4.1.5: tracking errors (Eqs. 4.14-4.16) as the controllers build them.
#include "controllers/rwa/attitude_error.hpp"

#include <gtest/gtest.h>

namespace hilstation::controllers {
namespace {

TEST(AttitudeError, IdentityDesiredGivesBodyQuaternionAndRate) {
  // U3 (second half) and spec §5: q_d = identity, omega_d = 0 => q_e = q_v, q4e = q4, w_e = w_BL.
  const sim::Quaternion q = sim::quat_normalized(sim::Quaternion(0.4, 0.4, 0.4, 0.7211103));
  const Eigen::Vector3d w(0.1, -0.2, 0.3);
  const AttitudeError e = make_attitude_error(q, w, Eigen::Vector3d(1e-3, 0, 0));
  EXPECT_LT((e.q_e_BBd - q).norm(), 1e-15);
  EXPECT_LT((e.omega_e_B_rad_s - w).norm(), 1e-15);
  EXPECT_LT((e.omega_BI_B_rad_s - (w + Eigen::Vector3d(1e-3, 0, 0))).norm(), 1e-15);
}

TEST(AttitudeError, RateErrorIsEq4_16WithCeMappingDesiredToBody) {
  const sim::Quaternion q = sim::quat_normalized(sim::Quaternion(0.1, 0.2, -0.3, 0.9));
  const sim::Quaternion qd = sim::quat_normalized(sim::Quaternion(-0.2, 0.1, 0.05, 0.95));
  const Eigen::Vector3d w(0.01, 0.02, 0.03);
  const Eigen::Vector3d wd(-0.02, 0.01, 0.04);
  const AttitudeError e = make_attitude_error(q, w, Eigen::Vector3d::Zero(), qd, wd);
  const Eigen::Matrix3d Ce = sim::dcm_from_quat(q) * sim::dcm_from_quat(qd).transpose();
  EXPECT_LT((e.C_e_BBd - Ce).cwiseAbs().maxCoeff(), 1e-12);  // U3
  EXPECT_LT((e.omega_e_B_rad_s - (w - Ce * wd)).norm(), 1e-12);
  EXPECT_TRUE(all_finite(e));
}

}  // namespace
}  // namespace hilstation::controllers
