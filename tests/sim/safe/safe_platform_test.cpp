// Tests for sim/safe/safe_platform.hpp: thesis §3.3.2.1 (Eqs. 3.57-3.63), thruster layout, tank
// depletion, tether and tilt. Analytic cases and invariants only; no tuned numbers.
#include "sim/safe/safe_platform.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hilstation::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

ValveMask mask_of(std::initializer_list<SafeThruster> thrusters) {
  ValveMask mask;
  for (SafeThruster t : thrusters) mask.set(index(t));
  return mask;
}

// No tether, no tilt (the defaults), exhaust velocity so high that no mass is used.
SafePlatformParams massless_gas_params() {
  SafePlatformParams p;
  p.exhaust_velocity_m_s = 1e15;
  return p;
}

SafeState run(const SafePlatformModel& model, SafeState x, const SafePlatformInput& u, double dt_s,
              int steps) {
  for (int k = 0; k < steps; ++k) x = model.step(k * dt_s, x, u, dt_s);
  return x;
}

TEST(SafePlatform, FreeMotionIsExactlyUniformAndConservesBothMomenta) {
  const SafePlatformModel model{SafePlatformParams{}};
  SafeState x0 = model.initial_state({0.3, -0.2}, 0.4);
  x0.velocity_I_m_s = {0.02, -0.013};
  x0.theta_rate_rad_s = 0.0033;
  const double dt_s = 0.01;
  const int steps = 5000;
  const SafeState x = run(model, x0, SafePlatformInput{}, dt_s, steps);
  const double t_s = dt_s * steps;
  EXPECT_LT((x.position_I_m - (x0.position_I_m + t_s * x0.velocity_I_m_s)).norm(), 1e-12);
  EXPECT_NEAR(x.theta_rad, x0.theta_rad + t_s * x0.theta_rate_rad_s, 1e-12);
  EXPECT_EQ(x.velocity_I_m_s, x0.velocity_I_m_s);
  EXPECT_EQ(x.gas_mass_kg, x0.gas_mass_kg);
  EXPECT_LT((model.linear_momentum_I(x) - model.linear_momentum_I(x0)).norm(), 1e-14);
  EXPECT_NEAR(model.angular_momentum_z(x), model.angular_momentum_z(x0), 1e-14);
}

TEST(SafePlatform, SidePairGivesPureForceAndXEqualsFtSquaredOverTwoM) {
  const SafePlatformModel model{massless_gas_params()};
  const SafeState x0 = model.initial_state({0.0, 0.0}, 0.0);
  SafePlatformInput u;
  u.valve_open = mask_of({SafeThruster::Lt, SafeThruster::Lb});
  const SafeWrench w = model.thruster_wrench(u.valve_open, x0.gas_mass_kg);
  EXPECT_EQ(w.torque_Nm, 0.0);
  EXPECT_EQ(w.force_B_N, Eigen::Vector2d(2.0 * model.params().nominal_thrust_N, 0.0));
  const double t_s = 20.0;
  const SafeState x = run(model, x0, u, 0.05, 400);
  const double F = 2.0 * model.params().nominal_thrust_N;
  EXPECT_NEAR(x.position_I_m.x(), F * t_s * t_s / (2.0 * model.mass_kg(x0)), 1e-12);
  EXPECT_EQ(x.position_I_m.y(), 0.0);
  EXPECT_EQ(x.theta_rad, 0.0);
}

TEST(SafePlatform, SidePairWithRealGasFollowsTheRocketEquation) {
  const SafePlatformModel model{SafePlatformParams{}};
  const SafeState x0 = model.initial_state({0.0, 0.0}, kPi / 2.0);  // body x = table Y
  SafePlatformInput u;
  u.valve_open = mask_of({SafeThruster::Lt, SafeThruster::Lb});
  const SafeState x = run(model, x0, u, 0.01, 6000);
  ASSERT_GT(model.tank_pressure_Pa(x.gas_mass_kg), model.params().tank.regulator_pressure_Pa);
  // Constant thrust and constant m_dot = F / v_e: v = v_e ln(m0 / m) (Tsiolkovsky).
  const double v_e = model.params().exhaust_velocity_m_s;
  const double expected = v_e * std::log(model.mass_kg(x0) / model.mass_kg(x));
  EXPECT_NEAR(x.velocity_I_m_s.y(), expected, 1e-10 * expected);  // RK4 truncation only
  EXPECT_NEAR(x.velocity_I_m_s.x(), 0.0, 1e-15);
}

TEST(SafePlatform, DiagonalPairGivesPureCoupleAndThetaEqualsTauTSquaredOverTwoI) {
  const SafePlatformModel model{SafePlatformParams{}};
  const SafeState x0 = model.initial_state({0.1, 0.2}, 0.0);
  SafePlatformInput u;
  u.valve_open = mask_of({SafeThruster::Lt, SafeThruster::Rb});
  const SafeWrench w = model.thruster_wrench(u.valve_open, x0.gas_mass_kg);
  EXPECT_EQ(w.force_B_N, Eigen::Vector2d::Zero());
  const double tau = -2.0 * 0.15 * model.params().nominal_thrust_N;  // 2 l F, clockwise
  EXPECT_NEAR(w.torque_Nm, tau, 1e-15);
  const double t_s = 10.0;
  const SafeState x = run(model, x0, u, 0.05, 200);
  EXPECT_NEAR(x.theta_rad, tau * t_s * t_s / (2.0 * model.params().yaw_inertia_kg_m2), 1e-12);
  EXPECT_EQ(x.position_I_m, x0.position_I_m);
}

TEST(SafePlatform, EveryFiringTablePairIsAPureForceAlongItsBodyAxis) {
  const SafePlatformModel model{SafePlatformParams{}};
  const double F2 = 2.0 * model.params().nominal_thrust_N;
  const double m0 = model.initial_state({0, 0}, 0).gas_mass_kg;
  const struct {
    ValveMask mask;
    Eigen::Vector2d force_B_N;
  } pairs[] = {{mask_of({SafeThruster::Lt, SafeThruster::Lb}), {F2, 0.0}},
               {mask_of({SafeThruster::Rt, SafeThruster::Rb}), {-F2, 0.0}},
               {mask_of({SafeThruster::Bl, SafeThruster::Br}), {0.0, F2}},
               {mask_of({SafeThruster::Tl, SafeThruster::Tr}), {0.0, -F2}}};
  for (const auto& pair : pairs) {
    const SafeWrench w = model.thruster_wrench(pair.mask, m0);
    EXPECT_EQ(w.force_B_N, pair.force_B_N);
    EXPECT_EQ(w.torque_Nm, 0.0);
  }
}

TEST(SafePlatform, Rk4ConvergesWithFourthOrderOnASpinningThrustingPlatform) {
  SafePlatformParams p;
  p.tether.stiffness_N_m = 0.05;
  p.tether.anchor_I_m = {0.5, 0.3};
  const SafePlatformModel model{p};
  SafeState x0 = model.initial_state({0.0, 0.0}, 0.2);
  x0.theta_rate_rad_s = 0.8;
  SafePlatformInput u;
  u.valve_open = mask_of({SafeThruster::Lt});  // force and torque
  const double t_end = 8.0;
  const auto solve = [&](int steps) { return run(model, x0, u, t_end / steps, steps); };
  const SafeState a = solve(40);
  const SafeState b = solve(80);
  const SafeState c = solve(160);
  const double order = std::log2((a.position_I_m - b.position_I_m).norm() /
                                 (b.position_I_m - c.position_I_m).norm());
  EXPECT_GE(order, 3.7);
  EXPECT_LE(order, 4.3);
}

TEST(SafePlatform, BodyFrameMotionSatisfiesEq3_62And3_63ByFiniteDifferences) {
  const SafePlatformModel model{SafePlatformParams{}};
  SafeState x = model.initial_state({0.4, -0.3}, 0.3);
  x.velocity_I_m_s = {0.01, 0.02};
  x.theta_rate_rad_s = 0.5;
  SafePlatformInput u;
  u.valve_open = mask_of({SafeThruster::Lt, SafeThruster::Br});  // f_x, f_y and a torque
  const double h = 1e-3;
  std::vector<SafeState> states;
  for (int k = 0; k < 3000; ++k) {
    states.push_back(x);
    x = model.step(k * h, x, u, h);
  }
  const auto body = [](const SafeState& s) {  // r_xy = x i + y j (Eq. 3.57)
    return Eigen::Vector2d(body_to_table(s.theta_rad).transpose() * s.position_I_m);
  };
  for (std::size_t k = 1000; k < 2999; k += 500) {
    const Eigen::Vector2d r = body(states[k]);
    const Eigen::Vector2d r_dot = (body(states[k + 1]) - body(states[k - 1])) / (2.0 * h);
    const Eigen::Vector2d r_ddot = (body(states[k + 1]) - 2.0 * r + body(states[k - 1])) / (h * h);
    const double w = states[k].theta_rate_rad_s;
    const SafeWrench f = model.thruster_wrench(u.valve_open, states[k].gas_mass_kg);
    const double w_dot = f.torque_Nm / model.params().yaw_inertia_kg_m2;
    const double m = model.mass_kg(states[k]);
    // Eq. 3.62: x'' - 2 w y' - w^2 x - w' y = f_x / m; Eq. 3.63: y'' + 2 w x' - w^2 y + w' x = f_y
    // / m
    EXPECT_NEAR(r_ddot.x() - 2 * w * r_dot.y() - w * w * r.x() - w_dot * r.y(), f.force_B_N.x() / m,
                1e-6);
    EXPECT_NEAR(r_ddot.y() + 2 * w * r_dot.x() - w * w * r.y() + w_dot * r.x(), f.force_B_N.y() / m,
                1e-6);
  }
}

TEST(SafePlatform, BlowdownBelowTheRegulatorDecaysExponentially) {
  SafePlatformParams p;
  p.tank.initial_pressure_Pa = 0.4e6;  // below the 0.55 MPa set point from the start
  const SafePlatformModel model{p};
  const SafeState x0 = model.initial_state({0, 0}, 0);
  SafePlatformInput u;
  u.valve_open = mask_of({SafeThruster::Lt, SafeThruster::Lb, SafeThruster::Rt});
  // m_dot = -n F_nom (m R T / V) / (p_reg v_e) = -m / tau_s
  const double tau_s =
      p.tank.volume_m3 * p.tank.regulator_pressure_Pa * p.exhaust_velocity_m_s /
      (3.0 * p.nominal_thrust_N * p.tank.gas_constant_J_kg_K * p.tank.temperature_K);
  const double t_s = 30.0;
  const SafeState x = run(model, x0, u, 0.01, 3000);
  EXPECT_NEAR(x.gas_mass_kg / x0.gas_mass_kg, std::exp(-t_s / tau_s), 1e-10);
}

TEST(SafePlatform, TankDepletionIsMonotoneAndTheMassFlowIntegralIsTheMassLost) {
  SafePlatformParams p;
  p.tank.initial_pressure_Pa = 1.0e6;  // crosses the regulator set point during the run
  const SafePlatformModel model{p};
  SafeState x = model.initial_state({0, 0}, 0);
  SafePlatformInput u;
  u.valve_open.set();  // all eight: no net force or torque
  const double m0 = x.gas_mass_kg;
  const double dt_s = 0.005;
  double flow_integral_kg = 0.0;
  double previous_flow = 8.0 * model.mass_flow_per_valve_kg_s(x.gas_mass_kg);
  for (int k = 0; k < 40000; ++k) {
    const SafeState next = model.step(k * dt_s, x, u, dt_s);
    ASSERT_LE(next.gas_mass_kg, x.gas_mass_kg);
    ASSERT_LE(model.thrust_per_valve_N(next.gas_mass_kg), model.thrust_per_valve_N(x.gas_mass_kg));
    const double flow = 8.0 * model.mass_flow_per_valve_kg_s(next.gas_mass_kg);
    flow_integral_kg += 0.5 * dt_s * (previous_flow + flow);  // trapezoid
    previous_flow = flow;
    x = next;
  }
  EXPECT_LT(model.tank_pressure_Pa(x.gas_mass_kg), 0.5 * p.tank.regulator_pressure_Pa);
  EXPECT_NEAR(flow_integral_kg, m0 - x.gas_mass_kg, 1e-7 * m0);
  EXPECT_GT(x.gas_mass_kg, 0.0);
}

TEST(SafePlatform, TetherSpringConservesEnergyAboutItsAnchor) {
  SafePlatformParams p = massless_gas_params();
  p.tether.stiffness_N_m = 0.3;
  p.tether.anchor_I_m = {0.2, -0.1};
  const SafePlatformModel model{p};
  SafeState x = model.initial_state({0.5, 0.4}, 0.0);
  x.velocity_I_m_s = {0.01, -0.03};
  const auto energy = [&](const SafeState& s) {
    return 0.5 * model.mass_kg(s) * s.velocity_I_m_s.squaredNorm() +
           0.5 * p.tether.stiffness_N_m * (s.position_I_m - p.tether.anchor_I_m).squaredNorm();
  };
  const double e0 = energy(x);
  const double period_s = 2.0 * kPi * std::sqrt(model.mass_kg(x) / p.tether.stiffness_N_m);
  const int steps = 2000;
  const SafeState end = run(model, x, SafePlatformInput{}, period_s / steps, steps);
  EXPECT_NEAR(energy(end), e0, 1e-9 * e0);
  EXPECT_LT((end.position_I_m - x.position_I_m).norm(), 1e-8);  // back after one period
}

TEST(SafePlatform, TableTiltAcceleratesDownhillAtGSinTiltWhateverTheMass) {
  SafePlatformParams p = massless_gas_params();
  p.table_tilt_rad = 1e-4;
  p.tilt_azimuth_rad = 2.0;
  const SafePlatformModel model{p};
  const SafeState x0 = model.initial_state({0, 0}, 0.0);
  const double t_s = 10.0;
  const SafeState x = run(model, x0, SafePlatformInput{}, 0.1, 100);
  const double s = 0.5 * p.gravity_m_s2 * std::sin(p.table_tilt_rad) * t_s * t_s;
  EXPECT_LT((x.position_I_m - s * Eigen::Vector2d(std::cos(2.0), std::sin(2.0))).norm(), 1e-14);
}

TEST(SafePlatform, TetherNoiseHasTheConfiguredSpreadAndIsReproducibleFromTheSeed) {
  SafeTetherParams tether;
  tether.noise_std_N = 2e-3;
  std::mt19937_64 rng(7);
  std::mt19937_64 same(7);
  double sum = 0.0;
  double sum_sq = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d f = sample_tether_noise_I_N(tether, rng);
    EXPECT_EQ(f, sample_tether_noise_I_N(tether, same));
    sum += f.x();
    sum_sq += f.x() * f.x();
  }
  EXPECT_NEAR(sum / n, 0.0, 4.0 * tether.noise_std_N / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum_sq / n), tether.noise_std_N, 0.03 * tether.noise_std_N);
}

TEST(SafePlatform, CheckParamsRejectsImpossibleHardware) {
  SafePlatformParams p;
  EXPECT_EQ(check_params(p), SafePlatformParamsStatus::Ok);
  p.dry_mass_kg = 0.0;
  EXPECT_EQ(check_params(p), SafePlatformParamsStatus::NonPositiveMassOrInertia);
  p = SafePlatformParams{};
  p.thrusters[3].direction_B = {1.0, 1.0};
  EXPECT_EQ(check_params(p), SafePlatformParamsStatus::ThrusterDirectionNotUnit);
  p = SafePlatformParams{};
  p.nominal_thrust_N = std::nan("");
  EXPECT_EQ(check_params(p), SafePlatformParamsStatus::NonPositiveThrustOrExhaustVelocity);
  p = SafePlatformParams{};
  p.tank.volume_m3 = -1.0;
  EXPECT_EQ(check_params(p), SafePlatformParamsStatus::BadTank);
  p = SafePlatformParams{};
  p.tether.stiffness_N_m = -0.1;
  EXPECT_EQ(check_params(p), SafePlatformParamsStatus::BadDisturbance);
}

}  // namespace
}  // namespace hilstation::sim
