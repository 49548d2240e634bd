// Thesis §3.3.3 offline (AC-28): the formation-acquisition test on the SAFE model. The platform
// of sim/safe/safe_platform.hpp behind the valve bank, its pose sampled by a camera at 20 Hz with the
// thesis' 25 mm resolution, the alpha-beta pose tracker, and the fully actuated (3.65-3.67) or
// underactuated (3.70, 3.73) law at 10 Hz, from (0.06, -0.08) m to (0, 0).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "controllers/safe/safe_gains.hpp"
#include "controllers/safe/safe_thruster_firing.hpp"
#include "sim/safe/safe_platform.hpp"

namespace hilstation::controllers {
namespace {

constexpr double kPhysicsStep_s = 0.002;
constexpr double kThesisResolution_m = 0.025;  // "a resolution of 25mm" (§3.3.1), per axis
constexpr double kLedBaseline_m = 0.5;         // two LEDs: theta from their 25 mm errors
constexpr double kSettleBand_m = 0.02;

struct AcquisitionResult {
  double settling_time_s = NAN;   // last entry into the kSettleBand_m circle
  double hold_max_error_m = 0.0;  // over the second half of the run
  double hold_rms_error_m = 0.0;
  double hold_max_axis_error_m = 0.0;  // max |X|, |Y| over the second half (AC-28's +-0.1 m)
  double gas_used_kg = 0.0;
  bool opposing_valves_opened = false;
};

// Tether from a boom above the table centre, with hose noise; a levelled table (spec G12, G13).
sim::SafePlatformParams lab_table() {
  sim::SafePlatformParams p;
  p.tether.stiffness_N_m = 0.01;
  p.tether.noise_std_N = 2e-4;
  p.table_tilt_rad = 2e-6;
  p.tilt_azimuth_rad = 0.8;
  return p;
}

// A camera sample: the true pose quantised to +-resolution/2 (uniform), theta from two LEDs.
SafePose camera(const sim::SafeState& x, double resolution_m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> half_pixel(-0.5 * resolution_m, 0.5 * resolution_m);
  const double e1 = half_pixel(rng);
  const double e2 = half_pixel(rng);
  return {x.position_I_m.x() + half_pixel(rng), x.position_I_m.y() + half_pixel(rng),
          x.theta_rad + (e1 - e2) / kLedBaseline_m};
}

bool opposing(const sim::ValveMask& open) {
  const auto side = [&](sim::SafeThruster a, sim::SafeThruster b) {
    return open[sim::index(a)] || open[sim::index(b)];
  };
  using T = sim::SafeThruster;
  return (side(T::Lt, T::Lb) && side(T::Rt, T::Rb)) || (side(T::Bl, T::Br) && side(T::Tl, T::Tr));
}

// Settling time and the hold-window (second half of the run) error statistics.
class ErrorStats {
 public:
  explicit ErrorStats(double duration_s) : hold_from_s_(0.5 * duration_s) {}

  void record(double t_s, const Eigen::Vector2d& error_I_m) {
    const double error_m = error_I_m.norm();
    if (error_m > kSettleBand_m) {
      r_.settling_time_s = NAN;
    } else if (std::isnan(r_.settling_time_s)) {
      r_.settling_time_s = t_s;
    }
    if (t_s <= hold_from_s_) return;
    r_.hold_max_error_m = std::max(r_.hold_max_error_m, error_m);
    r_.hold_max_axis_error_m = std::max(r_.hold_max_axis_error_m, error_I_m.cwiseAbs().maxCoeff());
    hold_sum_sq_ += error_m * error_m;
    ++hold_count_;
  }

  [[nodiscard]] AcquisitionResult result() const {
    AcquisitionResult r = r_;
    r.hold_rms_error_m = std::sqrt(hold_sum_sq_ / hold_count_);
    return r;
  }

 private:
  double hold_from_s_;
  AcquisitionResult r_;
  double hold_sum_sq_ = 0.0;
  int hold_count_ = 0;
};

struct Scenario {
  SafeConfiguration configuration = SafeConfiguration::fully_actuated;
  double duration_s = 120.0;
  sim::SafePlatformParams platform = lab_table();
  SafeControlProfile profile = safe_profile();
  double camera_resolution_m = kThesisResolution_m;
  unsigned seed = 1;
};

AcquisitionResult run_acquisition(const Scenario& scenario) {
  const SafeControlProfile& profile = scenario.profile;
  const sim::SafePlatformParams& platform = scenario.platform;
  const double duration_s = scenario.duration_s;
  const sim::SafePlatformModel model(platform);
  sim::ValveBank valves{sim::ValveTiming{}};
  std::mt19937_64 rng(scenario.seed);
  SafePoseEstimator estimator =
      SafePoseEstimator::make(profile.estimator_bandwidth_Hz, 1.0 / profile.camera_rate_Hz).value();
  sim::SafeState x = model.initial_state(profile.start_I_m, 0.0);
  x.theta_rate_rad_s = profile.design_spin_rate_rad_s;
  const double gas0_kg = x.gas_mass_kg;
  const int steps_per_frame =
      static_cast<int>(std::lround(1.0 / (profile.camera_rate_Hz * kPhysicsStep_s)));
  const int steps_per_control =
      static_cast<int>(std::lround(1.0 / (profile.control_rate_Hz * kPhysicsStep_s)));
  const int steps = static_cast<int>(std::lround(duration_s / kPhysicsStep_s));
  sim::ValveMask commanded;
  sim::SafePlatformInput u;
  ErrorStats stats(duration_s);
  bool opposing_opened = false;
  for (int k = 0; k < steps; ++k) {
    if (k % steps_per_frame == 0) estimator.update(camera(x, scenario.camera_resolution_m, rng));
    if (k % steps_per_control == 0) {
      const SafeBodyError e =
          body_frame_error(estimator.pose(), estimator.rate(), profile.target_I_m);
      const SafeSpin spin{estimator.rate().theta_rate_rad_s, 0.0};
      commanded = valve_command(safe_control_law(scenario.configuration, e, spin, profile.gains));
      u.extra_force_I_N = sim::sample_tether_noise_I_N(platform.tether, rng);
    }
    u.valve_open = valves.step(commanded, kPhysicsStep_s);
    opposing_opened = opposing_opened || opposing(u.valve_open);
    x = model.step(k * kPhysicsStep_s, x, u, kPhysicsStep_s);
    stats.record((k + 1) * kPhysicsStep_s, x.position_I_m - profile.target_I_m);
  }
  AcquisitionResult r = stats.result();
  r.gas_used_kg = gas0_kg - x.gas_mass_kg;
  r.opposing_valves_opened = opposing_opened;
  return r;
}

void report(const char* name, const AcquisitionResult& r) {
  std::printf(
      "%s: settling %.1f s (%.0f mm band), hold max %.1f mm rms %.1f mm, max |x|,|y| "
      "%.1f mm, gas %.2f g\n",
      name, r.settling_time_s, 1e3 * kSettleBand_m, 1e3 * r.hold_max_error_m,
      1e3 * r.hold_rms_error_m, 1e3 * r.hold_max_axis_error_m, 1e3 * r.gas_used_kg);
}

Scenario underactuated_with_perfect_camera(double deadband_m_s) {
  Scenario s;
  s.configuration = SafeConfiguration::underactuated;
  s.platform = sim::SafePlatformParams{};  // no tether, no tilt
  s.camera_resolution_m = 0.0;
  s.profile.gains.deadband_m_s = deadband_m_s;
  return s;
}

TEST(SafeAcquisition, FullyActuatedReachesAndHoldsTheTargetWithTheThesisCameraAC28) {
  Scenario s;
  s.duration_s = 180.0;
  const AcquisitionResult r = run_acquisition(s);
  report("fully actuated, 25 mm camera, tether + tilt", r);
  EXPECT_LT(r.settling_time_s, 60.0);
  EXPECT_LT(r.hold_max_axis_error_m, 0.1);  // AC-28: +-0.1 m
  EXPECT_LT(r.hold_max_error_m, 0.025);
  EXPECT_FALSE(r.opposing_valves_opened);
}

TEST(SafeAcquisition, UnderactuatedPrintedLawNeverFiresFromTheThesisStartAC28) {
  // At rest on the table at (0.06, -0.08), theta = 0, spinning at w: x~' = w y~, y~' = -w x~,
  // so S_xy = -w x~ + P1 x~ + P2 y~ + P3 w y~ = -0.17 mm/s (Eq. 3.70), far inside delta.
  const SafeControlProfile profile = safe_profile();
  const Eigen::RowVector3d P = profile.gains.P;
  const double w = profile.design_spin_rate_rad_s;
  const double S0 = -w * 0.06 + P(0) * 0.06 + P(1) * -0.08 + P(2) * w * -0.08;
  const SafeBodyError e0 =
      body_frame_error(SafePose{0.06, -0.08, 0.0}, SafePoseRate{0, 0, w}, profile.target_I_m);
  EXPECT_NEAR(safe_underactuated_law(e0, SafeSpin{w, 0.0}, profile.gains).surface_x_m_s, S0, 1e-15);
  ASSERT_LT(std::abs(S0), 0.05 * profile.gains.deadband_m_s);
  Scenario s = underactuated_with_perfect_camera(profile.gains.deadband_m_s);
  s.duration_s = 600.0;
  const AcquisitionResult r = run_acquisition(s);
  report("underactuated, printed P, delta 6 mm/s, perfect camera", r);
  EXPECT_EQ(r.gas_used_kg, 0.0);               // inside the dead band all the time: no valve opens
  EXPECT_NEAR(r.hold_max_error_m, 0.1, 1e-9);  // "holds +-0.1 m" because it never moves
}

TEST(SafeAcquisition, UnderactuatedLawConvergesOnlyWithATinyDeadBandAndLosesToFullyActuatedAC28) {
  Scenario s = underactuated_with_perfect_camera(1e-5);
  s.duration_s = 3000.0;  // slowest sliding mode of Eq. 3.72: 1 / 0.000976 = 1025 s
  const AcquisitionResult ua = run_acquisition(s);
  report("underactuated, delta 0.01 mm/s, perfect camera", ua);
  Scenario fa;
  fa.duration_s = 180.0;
  const AcquisitionResult full = run_acquisition(fa);
  EXPECT_LT(ua.hold_max_axis_error_m, 0.1);  // AC-28
  EXPECT_LT(ua.hold_rms_error_m, 0.05);
  EXPECT_LT(full.hold_rms_error_m, ua.hold_rms_error_m);  // fully actuated settles closer
  EXPECT_FALSE(ua.opposing_valves_opened);
}

TEST(SafeAcquisition, FullyActuatedSettlesCloserThanUnderactuatedWithTheThesisCameraAC28) {
  // The printed P makes S_xy = 0.5 mm/s per 0.1 m of error, under the camera's rate noise
  // (~3 mm/s in S_xy at 0.3 Hz): the valves fire on noise and the platform wanders (per-axis
  // hold maximum 46-157 mm over seeds 1-4, docs/performance.md).
  Scenario ua;
  ua.configuration = SafeConfiguration::underactuated;
  ua.duration_s = 600.0;
  const AcquisitionResult r = run_acquisition(ua);
  report("underactuated, delta 6 mm/s, 25 mm camera, tether + tilt", r);
  Scenario fa;
  fa.duration_s = 180.0;
  const AcquisitionResult full = run_acquisition(fa);
  EXPECT_FALSE(r.opposing_valves_opened);
  EXPECT_TRUE(std::isnan(r.settling_time_s));  // never stays inside 20 mm
  EXPECT_LT(full.hold_rms_error_m, 0.5 * r.hold_rms_error_m);
}

}  // namespace
}  // namespace hilstation::controllers

namespace hilstation::controllers {
namespace {

Scenario lab_acquisition(SafeConfiguration configuration) {
  Scenario s;
  s.configuration = configuration;
  s.profile = safe_profile(GainProfile::lab, configuration);
  s.camera_resolution_m = 0.0005;  // the vision tracker's 0.03 mm rms, rounded up generously
  s.duration_s = 120.0;
  return s;
}

TEST(SafeAcquisition, LabProfileUnderactuatedAcquiresWithinAMinuteAndFullyActuatedHoldsCloser) {
  const AcquisitionResult ua = run_acquisition(lab_acquisition(SafeConfiguration::underactuated));
  const AcquisitionResult fa = run_acquisition(lab_acquisition(SafeConfiguration::fully_actuated));
  report("lab underactuated, 0.5 mm camera", ua);
  report("lab fully actuated, 0.5 mm camera", fa);
  // Measured: underactuated 25.5 s, hold 3.0 mm max; fully actuated 4.7 s, 0.7 mm max.
  EXPECT_LT(ua.settling_time_s, 40.0);
  EXPECT_LT(ua.hold_max_error_m, 0.01);
  EXPECT_LT(fa.settling_time_s, 20.0);
  EXPECT_LT(fa.hold_max_error_m, ua.hold_max_error_m);  // fully actuated holds closer (§3.3.3)
  EXPECT_FALSE(ua.opposing_valves_opened);
}

}  // namespace
}  // namespace hilstation::controllers
