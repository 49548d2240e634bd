// Tests for sim/common/rk4_integrator.hpp: convergence order, and Eq. 4.7 integrated (spec U14).
#include "sim/common/rk4_integrator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "sim/common/quaternion.hpp"

namespace hilstation::sim {
namespace {

// Nonlinear pendulum: x = [angle, rate], no closed form needed: errors by successive halving.
Eigen::Vector2d pendulum(double /*t_s*/, const Eigen::Vector2d& x) {
  return Eigen::Vector2d(x.y(), -std::sin(x.x()));
}

TEST(Rk4Integrator, ConvergesWithFourthOrderMeasuredByHalvingTheStep) {
  const Eigen::Vector2d x0(1.2, 0.0);
  const double t_end = 4.0;
  const auto solve = [&](int steps) {
    return Rk4Integrator::integrate(pendulum, 0.0, x0, t_end / steps, steps);
  };
  const Eigen::Vector2d x1 = solve(20);
  const Eigen::Vector2d x2 = solve(40);
  const Eigen::Vector2d x3 = solve(80);
  const double order = std::log2((x1 - x2).norm() / (x2 - x3).norm());
  EXPECT_GE(order, 3.7);
  EXPECT_LE(order, 4.3);
}

TEST(Rk4Integrator, IsExactForCubicPolynomialInTime) {
  const auto f = [](double t, const Eigen::Matrix<double, 1, 1>& /*x*/) {
    return Eigen::Matrix<double, 1, 1>(3.0 * t * t - 2.0 * t + 1.0);
  };
  const Eigen::Matrix<double, 1, 1> x =
      Rk4Integrator::integrate(f, 0.0, Eigen::Matrix<double, 1, 1>(0.5), 0.37, 7);
  const double t = 0.37 * 7;
  EXPECT_NEAR(x(0), 0.5 + t * t * t - t * t + t, 1e-12);
}

TEST(Rk4Integrator, QuaternionKinematicsOfEq4_7MatchesAnalyticRotationAndKeepsUnitNormU14) {
  const Quaternion q0(0.4, 0.4, 0.4, std::sqrt(0.52));
  const Eigen::Vector3d w_BL(0.05, -0.12, 0.2);
  const auto f = [&](double /*t_s*/, const Quaternion& q) { return quat_derivative(q, w_BL); };
  const double dt = 0.01;
  const int steps = 1000;
  const Quaternion q = Rk4Integrator::integrate(f, 0.0, q0, dt, steps);  // no renormalisation
  const Quaternion expected =
      quat_multiply(quat_from_axis_angle(w_BL, w_BL.norm() * dt * steps), q0);
  EXPECT_NEAR(q.norm(), 1.0, 1e-10);
  EXPECT_LT((q - expected).norm(), 1e-9);
  EXPECT_LT((quat_normalized(q) - expected).norm(), 1e-9);
}

}  // namespace
}  // namespace hilstation::sim
