// Tests for daemon/session/formation/formation_session.hpp: one short formation study writes its run directory
// (telemetry, events, summary, plots) and its metrics agree with the records.
#include "daemon/session/formation/formation_session.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/scratch_dir.hpp"
#include "support/summary_checks.hpp"

namespace hilstation::daemon {
namespace {

using ::testing::HasSubstr;

// Circular leader, ANTSMC lab, 100 m offset, float on the x thruster for 200-400 s: 0.1 orbit.
FormationConfig short_study(const test::ScratchDir& dir) {
  const auto file = dir.write("formation_short.toml",
                              "[session]\nkind = \"formation\"\nlaw = \"antsmc\"\n"
                              "duration_orbits = 0.1\nstep_s = 0.1\nrecord_interval_s = 5.0\n"
                              "[initial]\noffset_m = [100.0, 100.0, 100.0]\n"
                              "[metrics]\nsteady_state_from_orbits = 0.05\n"
                              "[faults]\nthrusters = [\"thruster1:float@200-400\"]\n");
  FormationConfig c = load_formation_config(file);
  c.out_dir = dir / "run";
  return c;
}

TEST(FormationSession, WritesTelemetryEventsSummaryAndPlots) {
  test::ScratchDir dir;
  const FormationConfig c = short_study(dir);
  const FormationSessionResult r = run_formation(c, {});
  ASSERT_TRUE(r.run.finite);
  for (const char* file : {"config.toml", "telemetry.csv", "events.log", "summary.json",
                           "errors.png", "thrust.png", "trajectory.png"}) {
    EXPECT_TRUE(std::filesystem::exists(r.dir / file)) << file;
  }
  // One row per 5 s over 0.1 orbit (567.68 s), plus the header.
  const std::string csv = test::read_text(r.dir / "telemetry.csv");
  const auto rows = std::count(csv.begin(), csv.end(), '\n');
  EXPECT_EQ(rows, 1 + static_cast<long>(std::ceil(0.1 * r.run.orbit_period_s / 5.0)));
  EXPECT_THAT(csv, HasSubstr("t_s,x_m,y_m,z_m"));

  const std::string events = test::read_text(r.dir / "events.log");
  EXPECT_THAT(events, HasSubstr("t=200.000000 WARN fault: thruster1:float@200-400 active"));
  EXPECT_THAT(events, HasSubstr("t=400.000000 WARN fault: thruster1:float@200-400 cleared"));
  EXPECT_THAT(events, HasSubstr("saturation: u_x at the thrust limit"));

  const auto summary = nlohmann::json::parse(test::read_text(r.dir / "summary.json"));
  EXPECT_EQ(summary["kind"], "formation");
  EXPECT_EQ(summary["law"], "antsmc");
  EXPECT_TRUE(summary["finite"].get<bool>());
  EXPECT_DOUBLE_EQ(summary["delta_v_per_orbit_m_s"]["total"].get<double>(),
                   r.total_delta_v_per_orbit_m_s());
  EXPECT_GT(summary["control_effort_m2_s3"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(summary["control_effort_m2_s3"].get<double>(), r.run.control_effort_m2_s3);
  for (const char* axis : {"x", "y", "z"}) {
    EXPECT_TRUE(std::isfinite(summary["steady_state_error_m"][axis].get<double>()));
    EXPECT_GT(summary["delta_v_per_orbit_m_s"][axis].get<double>(), 0.0);
  }
  EXPECT_GT(summary["real_time_factor"].get<double>(), 1.0);
  EXPECT_EQ(summary["loop"]["cycles"].get<long>(), static_cast<long>(r.loop.cycles));
  test::expect_phase_timing(summary["loop"]);
}

// The saturation time is the time the commanded thrust sits at N_i; 100 m needs at least
// 2 sqrt(d / a) = 632 s at 1e-3 m/s^2 (spec ch2 check 11), so in 0.1 orbit (568 s) every axis
// saturates for a large part of the run and the error does not get under 1 m.
TEST(FormationSession, SaturationAndConvergenceFollowThePhysicalBound) {
  test::ScratchDir dir;
  FormationConfig c = short_study(dir);
  c.faults.clear();
  const FormationSessionResult r = run_formation(c, {.write_outputs = false});
  EXPECT_TRUE(r.dir.empty());
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(r.saturation_time_s[a], 100.0) << a;
    EXPECT_LE(r.saturation_time_s[a], 0.1 * r.run.orbit_period_s + 1e-6) << a;
  }
  EXPECT_FALSE(r.convergence_time_s.has_value());
  c.converged_band_m = 1e4;  // never outside: converged from the start
  EXPECT_EQ(run_formation(c, {.write_outputs = false}).convergence_time_s, 0.0);
}

}  // namespace
}  // namespace hilstation::daemon
