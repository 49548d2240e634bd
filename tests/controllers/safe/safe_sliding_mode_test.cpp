// Tests for controllers/safe/safe_sliding_mode.hpp: Eq. 3.72 eigenvalues (AC-25), the reconstructed
// equivalent controls checked against the sim/ platform (Eqs. 3.62-3.63) by finite
// differences, and the dead band / sign logic of Eqs. 3.66, 3.67, 3.73.
#include "controllers/safe/safe_sliding_mode.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "controllers/safe/safe_gains.hpp"
#include "sim/safe/safe_platform.hpp"

namespace hilstation::controllers {
namespace {

Eigen::Vector3cd sorted_eigenvalues(const Eigen::Matrix3d& A) {
  Eigen::Vector3cd ev = Eigen::EigenSolver<Eigen::Matrix3d>(A).eigenvalues();
  std::sort(ev.begin(), ev.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return ev;
}

TEST(SafeSlidingMode, SlidingEigenvaluesMatchEq3_72AC25) {
  const Eigen::Vector3cd ev =
      sorted_eigenvalues(safe_sliding_matrix(0.0033, Eigen::RowVector3d(0.0051, -0.0014, 1.4702)));
  // -0.0037 +- 0.0015i and -0.0010 to 2 s.f. (spec [V]: -0.003664 +- 0.001482i, -0.000976)
  EXPECT_NEAR(ev[0].real(), -0.003664, 5e-7);
  EXPECT_NEAR(ev[0].imag(), -0.001482, 5e-7);
  EXPECT_NEAR(ev[1].imag(), 0.001482, 5e-7);
  EXPECT_NEAR(ev[2].real(), -0.000976, 5e-7);
  EXPECT_NEAR(ev[2].imag(), 0.0, 1e-12);
}

TEST(SafeSlidingMode, LabProfileIsThePrintedDesignOnAFasterTimeScale) {
  // Time scaling t -> t / k maps the spin w to k w and P = [P1, P2, P3] to [k P1, k P2, P3]:
  // every eigenvalue of Eq. 3.72 is then exactly k times the printed one.
  const auto underactuated = SafeConfiguration::underactuated;
  const SafeControlProfile thesis = safe_profile(GainProfile::thesis, underactuated);
  const SafeControlProfile lab = safe_profile(GainProfile::lab, underactuated);
  const double k = kSafeLabTimeScale;
  EXPECT_DOUBLE_EQ(lab.design_spin_rate_rad_s, k * thesis.design_spin_rate_rad_s);
  const Eigen::Vector3cd printed =
      sorted_eigenvalues(safe_sliding_matrix(thesis.design_spin_rate_rad_s, thesis.gains.P));
  const Eigen::Vector3cd scaled =
      sorted_eigenvalues(safe_sliding_matrix(lab.design_spin_rate_rad_s, lab.gains.P));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(scaled[i].real(), k * printed[i].real(), 1e-12);
    EXPECT_NEAR(scaled[i].imag(), k * printed[i].imag(), 1e-12);
  }
  EXPECT_EQ(lab.gains.eta_xy_N, thesis.gains.eta_xy_N);
  EXPECT_EQ(safe_profile(GainProfile::lab, SafeConfiguration::fully_actuated).design_spin_rate_rad_s,
            thesis.design_spin_rate_rad_s);
}

// The largest |S_xy| (Eq. 3.70) over a full turn of the body, for a platform at rest at distance
// r from the target in direction phi, seen through Eq. 3.64 from the lab profile's spin.
double peak_surface_at_rest_m_s(const SafeControlProfile& lab, double r_m, double phi_rad) {
  double peak = 0.0;
  for (int i = 0; i < 720; ++i) {
    const double theta = 2.0 * std::numbers::pi * i / 720.0;
    const SafePose pose{r_m * std::cos(phi_rad), r_m * std::sin(phi_rad), theta};
    const SafePoseRate rate{0.0, 0.0, lab.design_spin_rate_rad_s};
    const SafeBodyError e = body_frame_error(pose, rate, Eigen::Vector2d::Zero());
    const SafeForceCommand cmd =
        safe_underactuated_law(e, SafeSpin{rate.theta_rate_rad_s, 0.0}, lab.gains);
    peak = std::max(peak, std::abs(cmd.surface_x_m_s));
  }
  return peak;
}

TEST(SafeSlidingMode, LabUnderactuatedProfileAtRestFiresNothingWithin2_5mmAndFiresBeyond2_6mm) {
  // The hold band of the time scale (safe_gains.hpp): at rest S_xy sweeps a sinusoid of
  // amplitude k * 0.003893 r as the body turns, below delta = 1 mm/s up to r = 2.57 mm.
  const SafeControlProfile lab = safe_profile(GainProfile::lab, SafeConfiguration::underactuated);
  const double delta = lab.gains.deadband_m_s;
  for (const double phi : {0.0, 1.0, 2.5, 4.0}) {
    EXPECT_LT(peak_surface_at_rest_m_s(lab, 0.0025, phi), delta) << phi;
    EXPECT_GT(peak_surface_at_rest_m_s(lab, 0.0026, phi), delta) << phi;
    EXPECT_NEAR(peak_surface_at_rest_m_s(lab, 0.002, phi), kSafeLabTimeScale * 0.003893 * 0.002,
                1e-3 * delta);
  }
}

TEST(SafeSlidingMode, RoundedPOfEq3_72GivesOtherEigenvaluesErratum14) {
  const Eigen::Vector3cd ev =
      sorted_eigenvalues(safe_sliding_matrix(0.0033, Eigen::RowVector3d(0.005, -0.001, 1.470)));
  EXPECT_NEAR(ev[0].real(), -0.00403, 5e-6);
  EXPECT_NEAR(ev[2].real(), -0.00064, 5e-6);
}

// The platform state, its body-frame error about the table origin, and the force that the
// platform must receive to see `force_B_N` in total, given the open valves.
struct Case {
  sim::SafePlatformModel model{sim::SafePlatformParams{}};
  sim::SafeState x;
  sim::SafePlatformInput u;
};

SafeBodyError error_of(const sim::SafeState& x) {
  const SafePose pose{x.position_I_m.x(), x.position_I_m.y(), x.theta_rad};
  const SafePoseRate rate{x.velocity_I_m_s.x(), x.velocity_I_m_s.y(), x.theta_rate_rad_s};
  return body_frame_error(pose, rate, Eigen::Vector2d::Zero());
}

// dS/dt along the platform's motion by a central difference of one RK4 step each way.
template <class Surface>
double surface_rate(const Case& c, const Surface& surface) {
  const double h = 1e-4;
  const sim::SafeState ahead = c.model.step(0.0, c.x, c.u, h);
  const sim::SafeState behind = c.model.step(0.0, c.x, c.u, -h);
  return (surface(error_of(ahead)) - surface(error_of(behind))) / (2.0 * h);
}

// The body force of the open valves plus an extra force makes the total equal force_B_N.
void apply_total_body_force(Case& c, const Eigen::Vector2d& force_B_N) {
  const sim::SafeWrench valves = c.model.thruster_wrench(c.u.valve_open, c.x.gas_mass_kg);
  c.u.extra_force_I_N = sim::body_to_table(c.x.theta_rad) * (force_B_N - valves.force_B_N);
}

Case spinning_case() {
  Case c;
  c.x = c.model.initial_state({0.06, -0.08}, 0.7);
  c.x.velocity_I_m_s = {0.01, 0.015};
  c.x.theta_rate_rad_s = 0.2;
  return c;
}

TEST(SafeSlidingMode, FullyActuatedEquivalentControlHoldsBothSurfacesEq3_65) {
  Case c = spinning_case();
  c.u.valve_open.set(sim::index(sim::SafeThruster::Lt));  // a torque: theta'' != 0
  SafeSmcGains g;
  g.mass_kg = c.model.mass_kg(c.x);
  const double w_dot = c.model.thruster_wrench(c.u.valve_open, c.x.gas_mass_kg).torque_Nm /
                       c.model.params().yaw_inertia_kg_m2;
  const SafeSpin spin{c.x.theta_rate_rad_s, w_dot};
  const auto S_x = [&](const SafeBodyError& e) { return e.x_dot_m_s + g.c1_1_s * e.x_m; };
  const auto S_y = [&](const SafeBodyError& e) { return e.y_dot_m_s + g.c2_1_s * e.y_m; };
  const SafeForceCommand cmd = safe_fully_actuated_law(error_of(c.x), spin, g);
  EXPECT_DOUBLE_EQ(cmd.surface_x_m_s, S_x(error_of(c.x)));
  EXPECT_DOUBLE_EQ(cmd.surface_y_m_s, S_y(error_of(c.x)));
  apply_total_body_force(c, Eigen::Vector2d::Zero());
  const double free_rate = std::abs(surface_rate(c, S_x)) + std::abs(surface_rate(c, S_y));
  EXPECT_GT(free_rate, 1e-3);  // without U_eq the surfaces do move
  apply_total_body_force(c, cmd.equivalent_force_B_N);
  EXPECT_NEAR(surface_rate(c, S_x), 0.0, 1e-8);
  EXPECT_NEAR(surface_rate(c, S_y), 0.0, 1e-8);
}

TEST(SafeSlidingMode, UnderactuatedEquivalentControlHoldsTheSurfaceEq3_70WithoutXThrust) {
  Case c = spinning_case();
  SafeSmcGains g;
  g.mass_kg = c.model.mass_kg(c.x);
  const SafeSpin spin{c.x.theta_rate_rad_s, 0.0};
  const auto S_xy = [&](const SafeBodyError& e) {
    return e.y_dot_m_s + g.P.dot(Eigen::Vector3d(e.x_m, e.y_m, e.x_dot_m_s));
  };
  const SafeForceCommand cmd = safe_underactuated_law(error_of(c.x), spin, g);
  EXPECT_DOUBLE_EQ(cmd.surface_x_m_s, S_xy(error_of(c.x)));
  EXPECT_EQ(cmd.equivalent_force_B_N.x(), 0.0);
  EXPECT_EQ(cmd.force_B_N.x(), 0.0);
  EXPECT_EQ(cmd.x, ThrustDirection::off);
  apply_total_body_force(c, Eigen::Vector2d::Zero());
  EXPECT_GT(std::abs(surface_rate(c, S_xy)), 1e-4);  // 4 orders above the tolerance
  apply_total_body_force(c, cmd.equivalent_force_B_N);
  EXPECT_NEAR(surface_rate(c, S_xy), 0.0, 1e-8);
}

TEST(SafeSlidingMode, InsideTheDeadBandNothingFiresAndOutsideItPushesAgainstS) {
  SafeSmcGains g;
  const SafeSpin spin{0.0033, 0.0};
  // S_x = c1 x~ alone: just inside and just outside delta, both signs.
  const double x_in = 0.99 * g.deadband_m_s / g.c1_1_s;
  const double x_out = 1.01 * g.deadband_m_s / g.c1_1_s;
  SafeForceCommand in = safe_fully_actuated_law(SafeBodyError{x_in, 0, 0, 0}, spin, g);
  EXPECT_TRUE(in.valid);
  EXPECT_EQ(in.force_B_N, Eigen::Vector2d::Zero());
  EXPECT_EQ(in.x, ThrustDirection::off);
  EXPECT_EQ(in.y, ThrustDirection::off);
  SafeForceCommand out = safe_fully_actuated_law(SafeBodyError{x_out, 0, 0, 0}, spin, g);
  EXPECT_EQ(out.x, ThrustDirection::negative);
  EXPECT_NEAR(out.force_B_N.x(), out.equivalent_force_B_N.x() - g.eta_x_N, 1e-15);  // Eq. 3.66
  out = safe_fully_actuated_law(SafeBodyError{0, -x_out, 0, 0}, spin, g);
  EXPECT_EQ(out.y, ThrustDirection::positive);
  EXPECT_NEAR(out.force_B_N.y(), out.equivalent_force_B_N.y() + g.eta_y_N, 1e-15);  // Eq. 3.67
  const SafeForceCommand ua = safe_underactuated_law(SafeBodyError{0, 0, 0, -0.01}, spin, g);
  EXPECT_EQ(ua.y, ThrustDirection::positive);
  EXPECT_NEAR(ua.force_B_N.y(), ua.equivalent_force_B_N.y() + g.eta_xy_N, 1e-15);  // Eq. 3.73
  EXPECT_EQ(safe_underactuated_law(SafeBodyError{0, 0, 0, 0.003}, spin, g).y, ThrustDirection::off);
}

TEST(SafeSlidingMode, NonFiniteInputGivesAnInvalidCommandWithBothAxesOff) {
  const SafeSmcGains g;
  for (const SafeForceCommand& cmd :
       {safe_fully_actuated_law(SafeBodyError{NAN, 0, 0, 0}, SafeSpin{}, g),
        safe_underactuated_law(SafeBodyError{0, 0, 0, 0.1}, SafeSpin{INFINITY, 0}, g)}) {
    EXPECT_FALSE(cmd.valid);
    EXPECT_EQ(cmd.x, ThrustDirection::off);
    EXPECT_EQ(cmd.y, ThrustDirection::off);
  }
}

TEST(SafeSlidingMode, CheckGainsRejectsNonPositiveAndNonFiniteGains) {
  SafeSmcGains g;
  EXPECT_FALSE(check_gains(g).has_value());
  g.deadband_m_s = 0.0;
  EXPECT_EQ(check_gains(g), ConfigError::gain_not_positive);
  g = SafeSmcGains{};
  g.P(1) = NAN;
  EXPECT_EQ(check_gains(g), ConfigError::not_finite);
  g = SafeSmcGains{};
  g.eta_xy_N = INFINITY;
  EXPECT_EQ(check_gains(g), ConfigError::not_finite);
}

}  // namespace
}  // namespace hilstation::controllers
