// Tests for sim/attitude/spacecraft.hpp: Eqs. 4.1-4.5 (S-1), 4.7, 4.9, 4.11; conservation laws, analytic
// single-axis motion, integrator order, wheel failure modes.
#include "sim/attitude/spacecraft.hpp"

#include "sim/common/rk4_integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hilstation::sim {
namespace {

// Eq. 4.57 (A1, 3 orthogonal + 1 skew) and Eq. 4.58 (A2, pyramid), phi1 = phi2 = 45 deg.
WheelAxes_B a1() {
  const double c = std::cos(M_PI / 4.0);
  const double s = std::sin(M_PI / 4.0);
  WheelAxes_B A(3, 4);
  A << 1, 0, 0, -c * c, 0, 1, 0, -c * s, 0, 0, 1, s;
  return A;
}
WheelAxes_B a2() {
  const double c = std::cos(M_PI / 4.0);
  const double s = std::sin(M_PI / 4.0);
  WheelAxes_B A(3, 4);
  A << c * s, -c * s, -c * s, c * s, -c * c, -c * c, c * c, c * c, s, s, s, s;
  return A;
}

Quaternion thesis_initial_quaternion() { return Quaternion(0.4, 0.4, 0.4, std::sqrt(0.52)); }

SpacecraftParams torque_free(SpacecraftParams p) {
  p.disturbance.gravity_gradient = false;
  p.disturbance.sinusoid_scale = 0.0;
  return p;
}

TEST(Spacecraft, ThesisWheelInertiaMakesJIndefiniteForA1AndSingularForA2Flag2) {
  EXPECT_EQ(check_params(spacecraft_params(ModelProfile::Thesis, a1())),
            SpacecraftParamsStatus::InertiaNotPositiveDefinite);
  EXPECT_EQ(check_params(spacecraft_params(ModelProfile::Thesis, a2())),
            SpacecraftParamsStatus::InertiaNotPositiveDefinite);
  const SpacecraftParams i3 = spacecraft_params(ModelProfile::Thesis, WheelAxes_B::Identity(3, 3));
  ASSERT_EQ(check_params(i3), SpacecraftParamsStatus::Ok);
  const SpacecraftModel m(i3);
  EXPECT_LT((m.hub_inertia_B_kg_m2() -
             Eigen::Vector3d(0.0005, 0.0007, 0.0010).asDiagonal().toDenseMatrix())
                .norm(),
            1e-15);
  EXPECT_EQ(check_params(spacecraft_params(ModelProfile::Lab, a1())), SpacecraftParamsStatus::Ok);
  EXPECT_EQ(check_params(spacecraft_params(ModelProfile::Lab, a2())), SpacecraftParamsStatus::Ok);
  SpacecraftParams excl = spacecraft_params(ModelProfile::Thesis, a2());
  excl.inertia_convention = InertiaConvention::JsExcludesWheelAxialInertia;
  EXPECT_EQ(check_params(excl), SpacecraftParamsStatus::Ok);
  SpacecraftParams bad = spacecraft_params(ModelProfile::Lab, 2.0 * a1());
  EXPECT_EQ(check_params(bad), SpacecraftParamsStatus::WheelAxisNotUnit);
}

TEST(Spacecraft, StateHeldInLvlhHasOrbitRateOfEq4_59AndNoRelativeRate) {
  const SpacecraftModel m(SpacecraftParams{});
  const SpacecraftState x = m.state_held_in_lvlh(thesis_initial_quaternion());
  EXPECT_LT((x.omega_BI_B_rad_s - Eigen::Vector3d(-9.9269e-4, -3.9845e-4, 2.8433e-4)).norm(), 1e-8);
  EXPECT_LT(m.omega_BL_B_rad_s(x).norm(), 1e-18);
  EXPECT_EQ(x.wheel_speed_rad_s.size(), 3);
}

// Torque-free run with wheels driven by time-varying voltages through the DC-motor model (friction,
// dead zone, limits on): motor and friction torques are internal, so H_N is constant.
TEST(Spacecraft, ConservesInertialAngularMomentumWithoutExternalTorque) {
  for (const WheelAxes_B& A : {WheelAxes_B(WheelAxes_B::Identity(3, 3)), a1(), a2()}) {
    const SpacecraftModel m(torque_free(spacecraft_params(ModelProfile::Lab, A)));
    SpacecraftState x = m.state_held_in_lvlh(thesis_initial_quaternion());
    x.omega_BI_B_rad_s += Eigen::Vector3d(0.05, -0.03, 0.02);
    x.wheel_speed_rad_s.setConstant(20.0);
    const Eigen::Vector3d H0 = m.angular_momentum_N(0.0, x);
    const double dt = 1e-3;
    SpacecraftInput u;
    double max_err = 0.0;
    double max_norm_err = 0.0;
    for (int k = 0; k < 5000; ++k) {
      const double t = k * dt;
      for (int i = 0; i < m.wheel_count(); ++i) {
        u.voltage_V(i) = 4.0 * std::sin(1.3 * t + i);  // passes in and out of the dead zone
      }
      x = m.step(t, x, u, dt);
      max_err = std::max(max_err, (m.angular_momentum_N(t + dt, x) - H0).norm());
      max_norm_err = std::max(max_norm_err, std::abs(x.q_BL.norm() - 1.0));
    }
    EXPECT_LT(max_err, 1e-10 * H0.norm() + 1e-15) << "H0 = " << H0.transpose();
    EXPECT_LT(max_norm_err, 1e-14);
    EXPECT_GT(x.wheel_speed_rad_s.cwiseAbs().maxCoeff(), 50.0);  // the wheels really moved
  }
}

TEST(Spacecraft, ConservesInertialAngularMomentumWithGivenReactionTorques) {
  const SpacecraftModel m(torque_free(spacecraft_params(ModelProfile::Lab, a1())));
  SpacecraftState x = m.state_held_in_lvlh(thesis_initial_quaternion());
  x.wheel_speed_rad_s = WheelVector::Constant(4, -30.0);
  const Eigen::Vector3d H0 = m.angular_momentum_N(0.0, x);
  SpacecraftInput u;
  u.drive = WheelDrive::ReactionTorque;
  const double dt = 1e-3;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * dt;
    u.reaction_torque_Nm << 2e-4 * std::sin(t), -1e-4, 3e-4 * std::cos(2.0 * t), 1e-4;
    x = m.step(t, x, u, dt);
  }
  EXPECT_LT((m.angular_momentum_N(5000 * dt, x) - H0).norm(), 1e-10 * H0.norm());
  EXPECT_GT(x.omega_BI_B_rad_s.norm(), 0.3);  // the torques really spun the body
}

// steps() shares Eq. 4.13's sines between the RK4 stages of consecutive steps: the numbers must
// be the ones step() by step gives, bit for bit (`simulate`'s summaries depend on it).
TEST(Spacecraft, StepsGiveExactlyTheStatesOfOneStepAtATimeWithEveryDisturbance) {
  SpacecraftParams p = spacecraft_params(ModelProfile::Lab, a1());
  p.disturbance.sinusoid_scale = 1e-3;  // gravity gradient on too
  const SpacecraftModel m(p);
  SpacecraftState one = m.state_held_in_lvlh(thesis_initial_quaternion());
  one.wheel_speed_rad_s = WheelVector::Constant(4, 12.0);
  SpacecraftState many = one;
  SpacecraftInput u;
  u.drive = WheelDrive::ReactionTorque;
  u.reaction_torque_Nm << 2e-4, -1e-4, 3e-4, 1e-4;
  const double h = 0.002;
  for (int cycle = 0; cycle < 50; ++cycle) {
    const double t = cycle * 0.02;
    for (int k = 0; k < 10; ++k) one = m.step(t + k * h, one, u, h);
    many = m.steps(t, many, u, h, 10);
    ASSERT_EQ(many.q_BL, one.q_BL) << cycle;
    ASSERT_EQ(many.omega_BI_B_rad_s, one.omega_BI_B_rad_s) << cycle;
    ASSERT_EQ(many.wheel_speed_rad_s, one.wheel_speed_rad_s) << cycle;
  }
  EXPECT_GT((one.omega_BI_B_rad_s - m.state_held_in_lvlh(thesis_initial_quaternion()).omega_BI_B_rad_s).norm(), 1e-3);
}

TEST(Spacecraft, ConservesKineticEnergyWhenWheelsCoastWithoutFriction) {
  for (const InertiaConvention conv : {InertiaConvention::JsIncludesWheelAxialInertia,
                                       InertiaConvention::JsExcludesWheelAxialInertia}) {
    SpacecraftParams p = torque_free(spacecraft_params(ModelProfile::Lab, a1()));
    p.inertia_convention = conv;
    for (auto& w : p.wheels) {
      w.coulomb_friction_Nm = 0.0;
      w.viscous_friction_Nm_s_rad = 0.0;
    }
    const SpacecraftModel m(p);
    SpacecraftState x = m.state_held_in_lvlh(thesis_initial_quaternion());
    x.omega_BI_B_rad_s = Eigen::Vector3d(0.4, -0.7, 0.25);  // tumbling
    x.wheel_speed_rad_s << 100.0, -200.0, 50.0, 300.0;
    SpacecraftInput u;
    u.failure.fill(WheelFailure::Coasting);
    const double T0 = m.kinetic_energy_J(x);
    const Eigen::Vector3d H0 = m.angular_momentum_N(0.0, x);
    const double dt = 1e-3;
    for (int k = 0; k < 10000; ++k) {
      x = m.step(k * dt, x, u, dt);
    }
    EXPECT_NEAR(m.kinetic_energy_J(x), T0, 1e-11 * T0);
    EXPECT_LT((m.angular_momentum_N(10000 * dt, x) - H0).norm(), 1e-11 * H0.norm());
    // Coasting frictionless wheels keep their absolute axial rate Omega + a^T w.
  }
}

// Power balance: dT/dt = w^T tau_e - Omega^T tau_rw, a consistency check of derivatives().
TEST(Spacecraft, KineticEnergyRateEqualsExternalPowerMinusWheelPower) {
  SpacecraftParams p = spacecraft_params(ModelProfile::Lab, a2());
  p.disturbance.sinusoid_scale = 1e-2;
  const SpacecraftModel m(p);
  SpacecraftState x = m.state_held_in_lvlh(thesis_initial_quaternion());
  x.omega_BI_B_rad_s += Eigen::Vector3d(0.1, 0.2, -0.3);
  x.wheel_speed_rad_s << 100.0, -50.0, 10.0, 400.0;
  SpacecraftInput u;
  u.voltage_V << 3.0, -2.0, 1.5, 4.5;
  const double t = 1.3;
  const StateDerivative dx = m.derivatives(t, x, u);
  const double h = 1e-6;
  const double dTdt =
      (m.kinetic_energy_J(x + h * dx) - m.kinetic_energy_J(x + (-h) * dx)) / (2.0 * h);
  const double power = x.omega_BI_B_rad_s.dot(m.disturbance_torque_B_Nm(t, x)) -
                       x.wheel_speed_rad_s.dot(m.reaction_torque_Nm(x, u));
  EXPECT_NEAR(dTdt, power, 1e-9 * std::abs(power));
}

TEST(Spacecraft, ConstantWheelTorqueOnPrincipalAxisRampsBodyRateAsTorqueOverInertia) {
  SpacecraftParams p =
      torque_free(spacecraft_params(ModelProfile::Thesis, WheelAxes_B::Identity(3, 3)));
  p.orbit_rate_rad_s = 0.0;  // L inertial
  const SpacecraftModel m(p);
  const double tau = 2e-4;
  SpacecraftInput u;
  u.drive = WheelDrive::ReactionTorque;
  u.reaction_torque_Nm << tau, 0.0, 0.0, 0.0;
  SpacecraftState x = m.state_held_in_lvlh(quat_identity());
  const double dt = 0.005;
  const int steps = 2000;
  for (int k = 0; k < steps; ++k) {
    x = m.step(k * dt, x, u, dt);
  }
  const double t = dt * steps;
  const double J = m.hub_inertia_B_kg_m2()(0, 0);  // 0.0005 = Js_xx - Jw
  EXPECT_NEAR(x.omega_BI_B_rad_s.x(), tau / J * t, 1e-12);
  EXPECT_NEAR(x.omega_BI_B_rad_s.tail<2>().norm(), 0.0, 1e-15);
  // S-1: Jw (dOmega/dt + dw/dt) = -tau  =>  Omega = -(tau/Jw + tau/J) t.
  EXPECT_NEAR(x.wheel_speed_rad_s(0), -(tau / 1e-3 + tau / J) * t, 1e-11);
  const Quaternion expected = quat_from_axis_angle(Eigen::Vector3d::UnitX(), 0.5 * tau / J * t * t);
  EXPECT_LT((x.q_BL - expected).norm(), 1e-9);
}

TEST(Spacecraft, Rk4StepConvergesWithFourthOrderOnTumblingBodyWithVoltageDrivenWheels) {
  SpacecraftParams p = spacecraft_params(ModelProfile::Lab, a1());
  p.disturbance.sinusoid_scale = 1e-3;
  const SpacecraftModel m(p);
  SpacecraftState x0 = m.state_held_in_lvlh(thesis_initial_quaternion());
  x0.omega_BI_B_rad_s += Eigen::Vector3d(0.6, -0.4, 0.5);
  // Voltages above the dead zone, speeds that stay positive and below the limiter: smooth ODE.
  x0.wheel_speed_rad_s << 100.0, 150.0, 200.0, 250.0;
  SpacecraftInput u;
  u.voltage_V << 3.0, 3.5, 4.0, 4.0;
  const double t_end = 1.0;
  const auto solve = [&](int steps) {
    SpacecraftState x = x0;
    const double dt = t_end / steps;
    for (int k = 0; k < steps; ++k) {
      x = Rk4Integrator::step(
          [&](double t, const SpacecraftState& s) { return m.derivatives(t, s, u); }, k * dt, x,
          dt);
    }
    Eigen::Matrix<double, 11, 1> flat;
    flat << x.q_BL, x.omega_BI_B_rad_s, 1e-3 * x.wheel_speed_rad_s;
    return flat;
  };
  const auto x1 = solve(100);
  const auto x2 = solve(200);
  const auto x3 = solve(400);
  const double order = std::log2((x1 - x2).norm() / (x2 - x3).norm());
  EXPECT_GE(order, 3.7);
  EXPECT_LE(order, 4.3);
}

// Wheel 1 (x axis) spinning, body at rest in N. A shorted wheel brakes through its back-emf and
// hands its momentum to the body; a coasting wheel only loses it through bearing friction.
TEST(Spacecraft, ShortedWheelDumpsMomentumIntoBodyCoastingWheelMuchLess) {
  SpacecraftParams p =
      torque_free(spacecraft_params(ModelProfile::Lab, WheelAxes_B::Identity(3, 3)));
  p.orbit_rate_rad_s = 0.0;
  const SpacecraftModel m(p);
  const auto body_rate_after = [&](WheelFailure failure, double duration_s) {
    SpacecraftState x = m.state_held_in_lvlh(quat_identity());
    x.wheel_speed_rad_s << 400.0, 0.0, 0.0;
    SpacecraftInput u;
    u.failure[0] = failure;
    const double dt = 1e-4;
    const int steps = static_cast<int>(std::lround(duration_s / dt));
    for (int k = 0; k < steps; ++k) {
      x = m.step(k * dt, x, u, dt);
    }
    return x;
  };
  const double window_s = 0.05;
  const SpacecraftState shorted = body_rate_after(WheelFailure::Shorted, window_s);
  const SpacecraftState coasting = body_rate_after(WheelFailure::Coasting, window_s);
  EXPECT_GT(shorted.omega_BI_B_rad_s.x(), 0.0);  // momentum went to the body, same sign
  EXPECT_GT(shorted.omega_BI_B_rad_s.x(), 4.0 * coasting.omega_BI_B_rad_s.x());
  EXPECT_LT(shorted.wheel_speed_rad_s(0), 0.7 * 400.0);
  EXPECT_GT(coasting.wheel_speed_rad_s(0), 0.9 * 400.0);
  // Long enough, the shorted wheel stops relative to the body and all its momentum is in the body.
  const SpacecraftState stopped = body_rate_after(WheelFailure::Shorted, 2.0);
  EXPECT_EQ(stopped.wheel_speed_rad_s(0), 0.0);
  const double H = m.wheel_inertia_kg_m2()(0) * 400.0;
  EXPECT_NEAR(stopped.omega_BI_B_rad_s.x(), H / m.total_inertia_B_kg_m2()(0, 0), 1e-12);
}

TEST(Spacecraft, LossOfEffectivenessScalesTheReactionTorqueFlag8) {
  const SpacecraftModel m(SpacecraftParams{});
  SpacecraftState x = m.state_held_in_lvlh(quat_identity());
  x.wheel_speed_rad_s << 100.0, 100.0, 100.0;
  SpacecraftInput u;
  u.voltage_V << 3.0, 3.0, 3.0, 0.0;
  const WheelVector healthy = m.reaction_torque_Nm(x, u);
  u.loss_of_effectiveness << 0.0, 0.5, 1.0, 0.0;
  const WheelVector faulty = m.reaction_torque_Nm(x, u);
  EXPECT_DOUBLE_EQ(faulty(0), healthy(0));
  EXPECT_DOUBLE_EQ(faulty(1), 0.5 * healthy(1));
  EXPECT_EQ(faulty(2), 0.0);
}

}  // namespace
}  // namespace hilstation::sim
