// Tests for sim/attitude/wheel_motor.hpp: Eqs. 4.21-4.27, Tables 4.1 and 4.3, spec §13.1 U6-U8.
#include "sim/attitude/wheel_motor.hpp"

#include <gtest/gtest.h>

#include "sim/common/rk4_integrator.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <utility>

namespace hilstation::sim {
namespace {

// Independent transcription of Eq. 4.28 (the controller's torque -> voltage map), used only to
// check Eq. 4.27 here: e_a = Kb Omega - Ra Kt^-1 (u_r - tau_f).
double voltage_for_reaction_torque_eq4_28(const WheelMotorParams& p, double u_r_Nm,
                                          double Omega_rad_s) {
  const double s_rpm = Omega_rad_s * 60.0 / (2.0 * M_PI);
  const double tau_f = 7.06e-4 * (s_rpm > 0 ? 1.0 : -1.0) + 1.21e-6 * s_rpm;  // Eq. 4.25
  return p.back_emf_constant_V_s_rad * Omega_rad_s -
         p.armature_resistance_ohm / p.torque_constant_Nm_A * (u_r_Nm - tau_f);
}

TEST(WheelMotor, DefaultsAreTable4_1Wheel1WithTable4_3LimitsAndDatasheetInertia) {
  const WheelMotorParams p;
  EXPECT_EQ(p, wheel_motor_params(1, ModelProfile::Lab));
  EXPECT_DOUBLE_EQ(p.torque_constant_Nm_A, 0.0082);
  EXPECT_DOUBLE_EQ(p.back_emf_constant_V_s_rad, 0.0082);
  EXPECT_DOUBLE_EQ(p.armature_resistance_ohm, 0.6);
  EXPECT_DOUBLE_EQ(p.dead_zone_V, 1.10);
  EXPECT_DOUBLE_EQ(p.voltage_limit_V, 5.0);
  EXPECT_NEAR(p.speed_limit_rad_s, 523.5988, 1e-4);
  // 5.2 mNms at 5000 rpm (Table 4.3) -> Jw ~ 9.93e-6 kg m^2 (FLAG-2).
  EXPECT_NEAR(5.2e-3 / p.speed_limit_rad_s, p.rotor_inertia_kg_m2, 0.01e-6);
  const WheelMotorParams w3 = wheel_motor_params(3, ModelProfile::Lab);
  EXPECT_DOUBLE_EQ(w3.torque_constant_Nm_A, 0.0071);
  EXPECT_DOUBLE_EQ(w3.dead_zone_V, 1.20);
  const WheelMotorParams t = wheel_motor_params(2, ModelProfile::Thesis);
  EXPECT_DOUBLE_EQ(t.rotor_inertia_kg_m2, 1e-3);
  EXPECT_EQ(t.dead_zone_V, 0.0);
  EXPECT_TRUE(std::isinf(t.voltage_limit_V));
  EXPECT_TRUE(std::isinf(t.speed_limit_rad_s));
}

TEST(WheelMotor, FrictionOfEq4_25At1000RpmIsU7Value) {
  const WheelMotorParams p;
  const double w_1000rpm = 1000.0 * 2.0 * M_PI / 60.0;
  EXPECT_NEAR(friction_torque_Nm(p, w_1000rpm, 0.0), 1.916e-3, 1e-15);
  EXPECT_NEAR(friction_torque_Nm(p, -w_1000rpm, 0.0), -1.916e-3, 1e-15);
  EXPECT_NEAR(friction_torque_Nm(p, 5000.0 * 2.0 * M_PI / 60.0, 0.0), 6.756e-3, 1e-15);
  // At rest: stiction balances the drive up to Nc (FLAG-5 extended).
  EXPECT_EQ(friction_torque_Nm(p, 0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(friction_torque_Nm(p, 0.0, 3e-4), 3e-4);
  EXPECT_DOUBLE_EQ(friction_torque_Nm(p, 0.0, -5e-3), -7.06e-4);
}

TEST(WheelMotor, ReactionTorqueOfEq4_27InvertsEq4_28ForEveryWheelU6) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> speed(-520.0, 520.0);
  std::uniform_real_distribution<double> torque(-0.01, 0.01);
  for (int wheel = 1; wheel <= 4; ++wheel) {
    const WheelMotorParams p = wheel_motor_params(wheel, ModelProfile::Thesis);
    for (int k = 0; k < 200; ++k) {
      const double Omega = speed(rng);
      const double u_r = torque(rng);
      const double e_a = voltage_for_reaction_torque_eq4_28(p, u_r, Omega);
      const WheelMotorOutput out = wheel_motor(p, e_a, Omega, WheelFailure::Healthy);
      EXPECT_NEAR(out.reaction_torque_Nm, u_r, 1e-12);
      EXPECT_DOUBLE_EQ(out.net_torque_Nm, -out.reaction_torque_Nm);
    }
  }
}

TEST(WheelMotor, PlusPointOneVoltBiasChangesReactionTorqueByU8Values) {
  const double expected[4] = {-1.36667e-3, -1.33333e-3, -1.18333e-3, -1.25e-3};
  for (int wheel = 1; wheel <= 4; ++wheel) {
    const WheelMotorParams p = wheel_motor_params(wheel, ModelProfile::Thesis);
    const double Omega = 120.0;
    const double e_a = 2.0;
    const double d_tau =
        wheel_motor(p, e_a + 0.1, Omega, WheelFailure::Healthy).reaction_torque_Nm -
        wheel_motor(p, e_a, Omega, WheelFailure::Healthy).reaction_torque_Nm;
    EXPECT_NEAR(d_tau, expected[wheel - 1], 1e-8);
  }
}

TEST(WheelMotor, DeadZoneOfTable4_1GivesNoTorqueInsideBandAndAbout15MilliNmAtItsEdge) {
  const WheelMotorParams p;  // wheel 1: +-1.10 V
  const WheelMotorOutput inside = wheel_motor(p, 1.09, 0.0, WheelFailure::Healthy);
  EXPECT_FALSE(inside.windings_energised);
  EXPECT_EQ(inside.motor_torque_Nm, 0.0);
  EXPECT_EQ(inside.reaction_torque_Nm, 0.0);
  EXPECT_TRUE(wheel_sticks_at_rest(p, -1.09, WheelFailure::Healthy));
  // At the band edge the wheel at rest gets Kt * 1.1 / Ra = 15.03 mNm, more than the 8.68 mNm
  // rating.
  const WheelMotorOutput edge = wheel_motor(p, 1.10, 0.0, WheelFailure::Healthy);
  EXPECT_TRUE(edge.windings_energised);
  EXPECT_NEAR(edge.motor_torque_Nm, 0.0082 * 1.10 / 0.6, 1e-15);
  EXPECT_GT(edge.motor_torque_Nm, 8.68e-3);
  EXPECT_NEAR(edge.net_torque_Nm, edge.motor_torque_Nm - 7.06e-4, 1e-15);
  // Inside the band a spinning wheel coasts (open windings): friction only, no back-emf braking.
  const WheelMotorOutput spinning = wheel_motor(p, 0.5, 100.0, WheelFailure::Healthy);
  EXPECT_EQ(spinning, wheel_motor(p, 0.0, 100.0, WheelFailure::Coasting));
}

TEST(WheelMotor, VoltageCommandSaturatesAtTable4_3Limit) {
  const WheelMotorParams p;
  EXPECT_EQ(wheel_motor(p, 12.0, 50.0, WheelFailure::Healthy),
            wheel_motor(p, 5.0, 50.0, WheelFailure::Healthy));
  EXPECT_EQ(wheel_motor(p, -12.0, 50.0, WheelFailure::Healthy).applied_voltage_V, -5.0);
}

TEST(WheelMotor, SpeedLimiterCutsAcceleratingTorqueButStillBrakes) {
  const WheelMotorParams p;
  const double over = p.speed_limit_rad_s + 1.0;
  EXPECT_EQ(wheel_motor(p, 5.0, over, WheelFailure::Healthy).motor_torque_Nm, 0.0);
  EXPECT_LT(wheel_motor(p, -5.0, over, WheelFailure::Healthy).motor_torque_Nm, 0.0);
  EXPECT_EQ(wheel_motor(p, -5.0, -over, WheelFailure::Healthy).motor_torque_Nm, 0.0);
}

TEST(WheelMotor, ShortedWindingsBrakeWithBackEmfTorqueAndCoastingOnlyHasFriction) {
  const WheelMotorParams p;
  const double Omega = 300.0;
  const WheelMotorOutput shorted = wheel_motor(p, 4.0, Omega, WheelFailure::Shorted);
  EXPECT_NEAR(shorted.motor_torque_Nm, -0.0082 * 0.0082 * Omega / 0.6, 1e-15);
  EXPECT_NEAR(shorted.armature_current_A, -0.0082 * Omega / 0.6, 1e-15);
  const double tau_f = friction_torque_Nm(p, Omega, 0.0);
  EXPECT_NEAR(shorted.net_torque_Nm, shorted.motor_torque_Nm - tau_f, 1e-15);
  const WheelMotorOutput coasting = wheel_motor(p, 4.0, Omega, WheelFailure::Coasting);
  EXPECT_EQ(coasting.motor_torque_Nm, 0.0);
  EXPECT_EQ(coasting.armature_current_A, 0.0);
  EXPECT_NEAR(coasting.net_torque_Nm, -tau_f, 1e-15);
  // Shorted braking is an order of magnitude stronger than bearing friction here.
  EXPECT_GT(std::abs(shorted.net_torque_Nm), 5.0 * std::abs(coasting.net_torque_Nm));
}

TEST(WheelMotor, WheelAccelerationFollowsS1) {
  const WheelMotorParams p;
  EXPECT_DOUBLE_EQ(wheel_accel_rad_s2(p, 1e-3, 0.5), 1e-3 / p.rotor_inertia_kg_m2 - 0.5);
}

TEST(WheelBench, VoltageStepApproachesDcMotorSteadyStateWithAnalyticTimeConstant) {
  // Omega > 0: Jw dOmega/dt = Kt (e - Kb Omega)/Ra - Nc - f Omega, linear first order.
  for (const ModelProfile profile : {ModelProfile::Lab, ModelProfile::Thesis}) {
    const WheelMotorParams p = wheel_motor_params(1, profile);
    const double e_a = 3.0;
    const double damping =
        p.torque_constant_Nm_A * p.back_emf_constant_V_s_rad / p.armature_resistance_ohm +
        p.viscous_friction_Nm_s_rad;
    const double Omega_ss =
        (p.torque_constant_Nm_A * e_a / p.armature_resistance_ohm - p.coulomb_friction_Nm) /
        damping;
    const double T = p.rotor_inertia_kg_m2 / damping;
    ASSERT_LT(Omega_ss, p.speed_limit_rad_s);
    WheelBench bench(p);
    const int steps_per_T = 1000;
    const double dt = T / steps_per_T;
    for (int k = 1; k <= 5 * steps_per_T; ++k) {
      bench.step(e_a, dt);
      if (k % steps_per_T == 0) {
        const double t = k * dt;
        const double expected = Omega_ss * (1.0 - std::exp(-t / T));
        EXPECT_NEAR(bench.wheel_speed_rad_s(), expected, 1e-9 * Omega_ss) << "t/T = " << t / T;
      }
    }
  }
  // Lab wheel 1: T = 80 ms, Omega_ss = 326 rad/s at 3 V.
  const WheelMotorParams lab;
  EXPECT_NEAR(lab.rotor_inertia_kg_m2 / (0.0082 * 0.0082 / 0.6 + lab.viscous_friction_Nm_s_rad),
              0.0803, 1e-4);
}

TEST(WheelBench, FullVoltageHoldsWheelAtTheSpeedLimit) {
  WheelBench bench(WheelMotorParams{});
  for (int k = 0; k < 3000; ++k) {
    bench.step(5.0, 1e-3);
  }
  const double limit = WheelMotorParams{}.speed_limit_rad_s;
  EXPECT_LE(bench.wheel_speed_rad_s(), limit * 1.001);
  EXPECT_GE(bench.wheel_speed_rad_s(), limit * 0.99);
}

// The composition of the header's functions integrated by RK4 in steps of h, with the
// stiction rule after each: the model the exact step replaced, as h -> 0 its reference.
double fine_rk4_reference(const WheelMotorParams& p, WheelFailure failure, double speed,
                          double volts, double dt, int steps) {
  const auto f = [&](double, double Omega) {
    return wheel_accel_rad_s2(p, wheel_motor(p, volts, Omega, failure).net_torque_Nm, 0.0);
  };
  const double h = dt / steps;
  for (int k = 0; k < steps; ++k) {
    const double next = Rk4Integrator::step(f, 0.0, speed, h);
    speed = wheel_stops_within_step(p, volts, failure, speed, next, h) ? 0.0 : next;
  }
  return speed;
}

// Eq. 4.26 solved exactly: through the zero crossings (stick or break away), onto the speed
// limit and from above it, in every failure mode, it is what RK4 converges to with a fine step.
TEST(WheelBenchStep, IsTheLimitOfFineRk4OfEq4_26ThroughEveryEvent) {
  int stops = 0, crossings = 0;
  for (const ModelProfile profile : {ModelProfile::Lab, ModelProfile::Thesis}) {
    const WheelMotorParams p = wheel_motor_params(2, profile);
    for (const WheelFailure failure :
         {WheelFailure::Healthy, WheelFailure::Coasting, WheelFailure::Shorted}) {
      for (const double speed : {-600.0, -150.0, -0.02, 0.0, 1e-4, 0.3, 80.0, 523.0, 523.6, 600.0}) {
        for (const double volts : {-12.0, -1.2, -0.5, 0.0, 1.1, 1.16, 3.0, 4.6, 9.0, 20.0}) {
          const double dt = 0.02;
          const double got = WheelBenchStep(p, dt)(failure, speed, volts);
          const double reference = fine_rk4_reference(p, failure, speed, volts, dt, 20000);
          // RK4 hovers within one fine step's change (at most ~7e3 rad/s^2 x 1 us) of an
          // event; the exact step does not.
          ASSERT_NEAR(got, reference, 1e-2)
              << static_cast<int>(failure) << " " << speed << " rad/s " << volts << " V";
          stops += got == 0.0 && speed != 0.0 ? 1 : 0;
          crossings += got * speed < 0.0 ? 1 : 0;
        }
      }
    }
  }
  EXPECT_GT(stops, 10);     // the stiction rule was exercised
  EXPECT_GT(crossings, 5);  // and the break-away through 0
}

// Exact, so the result does not depend on how the time is cut into steps: one 20 ms step, 20
// of 1 ms and 1000 of 20 us agree to rounding, across a zero crossing and onto the limit.
TEST(WheelBenchStep, DoesNotDependOnHowTheTimeIsCutIntoSteps) {
  const WheelMotorParams p = wheel_motor_params(1, ModelProfile::Lab);
  for (const auto& [speed, volts] : {std::pair{300.0, -2.0}, {-40.0, 5.0}, {500.0, 5.0}, {30.0, 0.0}}) {
    const double whole = WheelBenchStep(p, 0.02)(WheelFailure::Healthy, speed, volts);
    for (const int pieces : {20, 1000}) {
      const WheelBenchStep step(p, 0.02 / pieces);
      double cut = speed;
      for (int k = 0; k < pieces; ++k) cut = step(WheelFailure::Healthy, cut, volts);
      EXPECT_NEAR(cut, whole, 1e-9 * std::max(1.0, std::abs(whole))) << speed << " rad/s " << volts << " V";
    }
  }
}

TEST(WheelBenchStep, HoldsTheWheelExactlyAtTheSpeedLimitWhileDrivenOutward) {
  const WheelMotorParams p;
  const WheelBenchStep step(p, 1e-3);
  double speed = 0.0;
  for (int k = 0; k < 3000; ++k) speed = step(WheelFailure::Healthy, speed, 5.0);
  EXPECT_EQ(speed, p.speed_limit_rad_s);
  // Released, it leaves the limit at once: 4 V holds 474 rad/s.
  EXPECT_LT(step(WheelFailure::Healthy, speed, 4.0), p.speed_limit_rad_s);
}

TEST(WheelBench, CoastingWheelStopsAndStaysExactlyAtRest) {
  WheelBench bench(WheelMotorParams{}, 50.0);
  bench.set_failure(WheelFailure::Coasting);
  for (int k = 0; k < 3000; ++k) {
    bench.step(3.0, 1e-3);
  }
  EXPECT_EQ(bench.wheel_speed_rad_s(), 0.0);
}

TEST(WheelBench, CommandInsideDeadZoneLeavesWheelAtRest) {
  WheelBench bench(WheelMotorParams{});
  for (int k = 0; k < 1000; ++k) {
    bench.step(-1.05, 1e-3);
  }
  EXPECT_EQ(bench.wheel_speed_rad_s(), 0.0);
}

TEST(WheelBench, ShortedWheelDecaysWithBackEmfTimeConstant) {
  // Shorted, Omega > 0: Jw dOmega/dt = -(Kt Kb/Ra + f) Omega - Nc.
  const WheelMotorParams p = wheel_motor_params(3, ModelProfile::Thesis);
  const double c =
      p.torque_constant_Nm_A * p.back_emf_constant_V_s_rad / p.armature_resistance_ohm +
      p.viscous_friction_Nm_s_rad;
  const double T = p.rotor_inertia_kg_m2 / c;
  const double b = p.coulomb_friction_Nm / c;
  const double Omega0 = 400.0;
  WheelBench bench(p, Omega0);
  bench.set_failure(WheelFailure::Shorted);
  const double dt = T / 2000.0;
  for (int k = 0; k < 2000; ++k) {
    bench.step(0.0, dt);
  }
  EXPECT_NEAR(bench.wheel_speed_rad_s(), (Omega0 + b) * std::exp(-1.0) - b, 1e-9 * Omega0);
  // Spec §8.3: Jw Ra / (Kt Kb) = 11.9 s for wheel 3 with Jw = 1e-3.
  EXPECT_NEAR(p.rotor_inertia_kg_m2 * p.armature_resistance_ohm /
                  (p.torque_constant_Nm_A * p.back_emf_constant_V_s_rad),
              11.9, 0.05);
}

}  // namespace
}  // namespace hilstation::sim
