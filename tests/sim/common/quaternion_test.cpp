// Tests for sim/common/quaternion.hpp: Eqs. 4.6-4.10, 4.14 and the 3-2-1 Euler set (spec S-2).
#include "sim/common/quaternion.hpp"

#include <gtest/gtest.h>
#include <Eigen/LU>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace hilstation::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<Quaternion> random_unit_quaternions(int count) {
  std::mt19937 rng(12345);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Quaternion> out;
  for (int i = 0; i < count; ++i) {
    Quaternion q(n(rng), n(rng), n(rng), n(rng));
    out.push_back(q.normalized());
  }
  return out;
}

Quaternion thesis_initial_quaternion() {
  const double q4 = std::sqrt(1.0 - 3.0 * 0.4 * 0.4);  // Eq. 4.59, positive root
  return Quaternion(0.4, 0.4, 0.4, q4);
}

TEST(Quaternion, SkewMatrixOfEq4_8ReproducesCrossProduct) {
  const Eigen::Vector3d a(0.3, -1.2, 2.5);
  const Eigen::Vector3d b(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_LT((skew(a) + skew(a).transpose()).norm(), 1e-15);
}

TEST(Quaternion, InitialQuaternionOfEq4_59HasUnitNormU2) {
  const Quaternion q0 = thesis_initial_quaternion();
  EXPECT_NEAR(q0.w(), 0.7211103, 1e-7);
  EXPECT_NEAR(q0.norm(), 1.0, 1e-15);
}

TEST(Quaternion, DcmOfEq4_10IsProperOrthogonalAndMatchesSpecAtInitialAttitudeU4) {
  for (const Quaternion& q : random_unit_quaternions(50)) {
    const Eigen::Matrix3d C = dcm_from_quat(q);
    EXPECT_LT((C * C.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(C.determinant(), 1.0, 1e-14);
  }
  Eigen::Matrix3d expected;
  expected << 0.36, 0.896888, -0.256888, -0.256888, 0.36, 0.896888, 0.896888, -0.256888, 0.36;
  EXPECT_LT((dcm_from_quat(thesis_initial_quaternion()) - expected).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Quaternion, SingleAxisQuaternionGivesPassiveRotationMapsLToB) {
  // A frame B rotated by +30 deg about z_L sees the L x axis at -30 deg: v_B = Rz(30) v_L.
  const double a = 30.0 * kDeg;
  const Quaternion q = quat_from_axis_angle(Eigen::Vector3d::UnitZ(), a);
  const Eigen::Vector3d x_B = dcm_from_quat(q) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_B.x(), std::cos(a), 1e-15);
  EXPECT_NEAR(x_B.y(), -std::sin(a), 1e-15);
  EXPECT_NEAR(x_B.z(), 0.0, 1e-15);
}

TEST(Quaternion, MultiplyComposesInDcmOrder) {
  const auto qs = random_unit_quaternions(40);
  for (std::size_t i = 0; i + 1 < qs.size(); i += 2) {
    const Eigen::Matrix3d lhs = dcm_from_quat(quat_multiply(qs[i], qs[i + 1]));
    const Eigen::Matrix3d rhs = dcm_from_quat(qs[i]) * dcm_from_quat(qs[i + 1]);
    EXPECT_LT((lhs - rhs).norm(), 1e-14);
    EXPECT_LT((quat_multiply(qs[i], quat_conjugate(qs[i])) - quat_identity()).norm(), 1e-15);
  }
}

TEST(Quaternion, ErrorOfEq4_14EqualsDcmOfBodyTimesDesiredTransposeU3) {
  const auto qs = random_unit_quaternions(60);
  for (std::size_t i = 0; i + 1 < qs.size(); i += 2) {
    const Quaternion qe = quat_error(qs[i], qs[i + 1]);
    EXPECT_NEAR(qe.norm(), 1.0, 1e-14);
    const Eigen::Matrix3d Ce = dcm_from_quat(qe);
    const Eigen::Matrix3d expected = dcm_from_quat(qs[i]) * dcm_from_quat(qs[i + 1]).transpose();
    EXPECT_LT((Ce - expected).norm(), 1e-12);
    EXPECT_LT((qe - quat_multiply(qs[i], quat_conjugate(qs[i + 1]))).norm(), 1e-15);
  }
  const Quaternion q0 = thesis_initial_quaternion();
  EXPECT_LT((quat_error(q0, quat_identity()) - q0).norm(), 1e-15);
}

TEST(Quaternion, DerivativeOfEq4_7MatchesFiniteDifferenceOfAnalyticRotation) {
  // Constant omega_BL_B: q(t) = q_axis(|w| t) (x) q0 exactly. Central difference at t = 0.
  const Quaternion q0 = thesis_initial_quaternion();
  const Eigen::Vector3d w(0.3, -0.2, 0.5);
  const auto q_at = [&](double t) {
    return quat_multiply(quat_from_axis_angle(w, w.norm() * t), q0);
  };
  const double h = 1e-5;
  const Quaternion fd = (q_at(h) - q_at(-h)) / (2.0 * h);
  EXPECT_LT((fd - quat_derivative(q0, w)).norm(), 1e-10);
  // Tangent to the unit sphere.
  EXPECT_NEAR(q0.dot(quat_derivative(q0, w)), 0.0, 1e-15);
}

TEST(Quaternion, DcmAndQuaternionRoundTripUpToSign) {
  for (const Quaternion& q : random_unit_quaternions(50)) {
    const Quaternion back = quat_from_dcm(dcm_from_quat(q));
    const Quaternion q_pos = q.w() >= 0.0 ? q : Quaternion(-q);
    EXPECT_LT((back - q_pos).norm(), 1e-12);
  }
}

TEST(Quaternion, NormalizedOfZeroIsIdentityNotNaN) {
  EXPECT_EQ(quat_normalized(Quaternion::Zero()), quat_identity());
  EXPECT_LT((quat_normalized(Quaternion(0, 0, 0, 3)) - quat_identity()).norm(), 1e-15);
}

TEST(Euler321, InitialAttitudeMatchesSpecAnglesS2) {
  // Spec §3: alpha0 = 68.130 deg (about z), phi0 = 14.885 deg (about y), gamma0 = 68.130 (x).
  const Eigen::Vector3d e = euler321_from_quat(thesis_initial_quaternion());
  EXPECT_NEAR(e.x() / kDeg, 68.130, 1e-3);
  EXPECT_NEAR(e.y() / kDeg, 14.885, 1e-3);
  EXPECT_NEAR(e.z() / kDeg, 68.130, 1e-3);
}

TEST(Euler321, SequenceIsRxRyRzOfPassiveRotations) {
  const Eigen::Vector3d e(0.3, -0.4, 1.1);
  const Eigen::Matrix3d C = dcm_from_quat(quat_from_euler321(e));
  const auto rx = [](double a) {
    Eigen::Matrix3d r;
    r << 1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a);
    return r;
  };
  const auto ry = [](double a) {
    Eigen::Matrix3d r;
    r << std::cos(a), 0, -std::sin(a), 0, 1, 0, std::sin(a), 0, std::cos(a);
    return r;
  };
  const auto rz = [](double a) {
    Eigen::Matrix3d r;
    r << std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1;
    return r;
  };
  EXPECT_LT((C - rx(e.x()) * ry(e.y()) * rz(e.z())).norm(), 1e-14);
}

TEST(Euler321, AnglesAndQuaternionRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> a(-3.1, 3.1);
  std::uniform_real_distribution<double> b(-1.5, 1.5);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d e(a(rng), b(rng), a(rng));
    EXPECT_LT((euler321_from_quat(quat_from_euler321(e)) - e).norm(), 1e-12);
  }
  for (const Quaternion& q : random_unit_quaternions(50)) {
    const Quaternion back = quat_from_euler321(euler321_from_quat(q));
    EXPECT_LT((dcm_from_quat(back) - dcm_from_quat(q)).norm(), 1e-12);
  }
}

TEST(Euler321, GimbalLockStillReproducesTheDcm) {
  const Quaternion q = quat_from_euler321(Eigen::Vector3d(0.2, std::numbers::pi / 2.0, 0.7));
  const Quaternion back = quat_from_euler321(euler321_from_quat(q));
  EXPECT_LT((dcm_from_quat(back) - dcm_from_quat(q)).norm(), 1e-6);
}

}  // namespace
}  // namespace hilstation::sim
