// Thesis §4.4 numerical study (spec §13.2 S1-S10) through daemon/session/rwa/rwa_numerical.hpp, in process.
// The pure-sgn law runs at the 1e-5 s step it needs (spec §14.6; StepOf1e4DivergesThePureSgnLaw
// shows why), so the tests that run it cost 1e5 RK4 steps per simulated second: each is cut to
// the shortest window its criterion needs (20-31 s) and takes a few seconds. PD is smooth and
// runs at 1e-3 s.

#include "daemon/session/rwa/rwa_numerical.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "support/scratch_dir.hpp"
#include "support/summary_checks.hpp"

namespace hilstation::daemon {
namespace {

using test::ScratchDir;

// Under AddressSanitizer the 1e-5 s runs of S1, S4, S5-S7 and S8-S9 take 60-100 s each (20x);
// the sanitizer still covers the same loop through the short runs (S10, S2, S3, the step test).
#if defined(__SANITIZE_ADDRESS__)
#define SKIP_LONG_RUN_UNDER_ASAN() GTEST_SKIP() << "1e-5 s physics run, ~20x slower under ASan"
#else
#define SKIP_LONG_RUN_UNDER_ASAN() (void)0
#endif

constexpr double kQv0Norm = 0.69282032302755092;  // |[0.4, 0.4, 0.4]|, Eq. 4.59
constexpr double kSettleBand = 0.02 * kQv0Norm;   // 2% of |q_v0| (spec §14)

RwaConfig numerical_case(int number) {
  return load_rwa_config(std::filesystem::path(HILSTATION_SOURCE_DIR) / "config" /
                         ("rwa_numerical_case" + std::to_string(number) + ".toml"));
}

// One run of a case into dir; scenario "" is fault-free.
NumericalRunResult run_case(const RwaConfig& config, const ScratchDir& dir,
                            const std::string& scenario = "", bool write_plots = false) {
  NumericalRunRequest request;
  request.config = config;
  request.config.out_dir = dir.path();
  request.scenario = scenario;
  request.write_plots = write_plots;
  if (!scenario.empty())
    request.faults = parse_fault_specs(thesis_fault_scenario(scenario)->faults);
  return run_rwa_numerical(request);
}

std::optional<double> divergence_time_s(const RwaConfig& config) {
  ScratchDir dir;
  return run_case(config, dir).diverged_at_s;
}

RwaConfig pd_case(int number, double duration_s) {
  RwaConfig c = numerical_case(number);
  c.law = AttitudeLaw::Pd;
  c.numerical.step_s = 1e-3;
  c.disturbance_scale =
      0.0;  // PD diverges under any tested k_d (PdEscapesUnderTheLiteralDisturbance)
  c.duration_s = duration_s;
  return c;
}

using Column = std::function<double(const RwaTelemetry&)>;

std::vector<double> window(const std::vector<RwaTelemetry>& records, double from_s, double to_s,
                           const Column& column) {
  std::vector<double> out;
  for (const auto& r : records) {
    if (r.t_s >= from_s && r.t_s <= to_s) out.push_back(column(r));
  }
  return out;
}

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }
double mean_of(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

double qe_norm(const RwaTelemetry& r) {
  return Eigen::Vector3d(r.q_BL[0], r.q_BL[1], r.q_BL[2]).norm();
}
Column q_component(std::size_t k) {
  return [k](const RwaTelemetry& r) { return r.q_BL[k]; };
}

// ---- Analysis helpers -------------------------------------------------------------------

std::vector<RwaTelemetry> damped_records(double rate_1_s, double omega_d_rad_s) {
  std::vector<RwaTelemetry> records;
  for (int k = 0; k <= 4000; ++k) {
    RwaTelemetry r;
    r.t_s = 0.01 * k;
    const double envelope = std::exp(-rate_1_s * r.t_s);
    r.q_BL = {0.3 * envelope * std::cos(omega_d_rad_s * r.t_s),
              -0.2 * envelope * std::sin(omega_d_rad_s * r.t_s + 0.4), 0.0, 1.0};
    records.push_back(r);
  }
  return records;
}

TEST(RwaNumericalAnalysis, EnvelopeDecayRateIsExactForAnyPolePair) {
  EXPECT_NEAR(envelope_decay_rate_1_s(damped_records(0.245, 0.035), 5.0, 40.0, 0.5), 0.245, 1e-9);
  EXPECT_NEAR(envelope_decay_rate_1_s(damped_records(0.1, 1.3), 0.0, 30.0, 0.5), 0.1, 1e-9);
  EXPECT_TRUE(std::isnan(envelope_decay_rate_1_s(damped_records(0.1, 1.3), 0.0, 1.0, 0.5)));
}

TEST(RwaNumericalAnalysis, QeSettlingIsTheFirstRecordAfterTheLastExcursion) {
  const auto records = damped_records(0.5, 0.0);  // |q_e| = 0.3 e^{-t/2} (+ 0.2 sin 0.4 term)
  const auto settled = qe_settling_time_s(records, 0.01);
  ASSERT_TRUE(settled.has_value());
  EXPECT_GT(qe_norm(records[static_cast<std::size_t>(std::lround(*settled / 0.01)) - 1]), 0.01);
  EXPECT_LE(qe_norm(records[static_cast<std::size_t>(std::lround(*settled / 0.01))]), 0.01);
  EXPECT_FALSE(qe_settling_time_s(records, 1e-12).has_value());
}

// ---- Configuration and refusals ---------------------------------------------------------

TEST(RwaNumericalConfig, CaseFilesSelectTheNumericalPlantAndTheirFlag2Inertia) {
  for (int number : {1, 2, 3}) {
    const RwaConfig c = numerical_case(number);
    EXPECT_EQ(c.plant, SessionPlant::Numerical);
    EXPECT_EQ(c.profile, controllers::GainProfile::thesis);
    EXPECT_DOUBLE_EQ(c.numerical.step_s, 1e-5);
    EXPECT_EQ(c.numerical.wheel_inertia_kg_m2.has_value(), number != 1);
  }
}

// The message of the E that f throws ("no error" if it throws none).
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "no error";
}

TEST(RwaNumericalConfig, BadNumericalKeysAreRefusedWithFileAndLine) {
  ScratchDir dir;
  const auto file = dir.write("bad.toml",
                              "[session]\nplant = \"numerical\"\n[numerical]\nstep_s = 0.0\n"
                              "step = 1e-5\n");
  const std::string what = message_of<ConfigError>([&] { (void)load_rwa_config(file); });
  EXPECT_NE(what.find("bad.toml:4: numerical.step_s = 0 is out of range"), std::string::npos)
      << what;
  EXPECT_NE(what.find("bad.toml:5: unknown key numerical.step"), std::string::npos) << what;
}

TEST(RwaNumericalConfig, TableJwWithA1IsRefusedNamingTheFix) {
  ScratchDir dir;
  RwaConfig c = numerical_case(2);
  c.numerical.wheel_inertia_kg_m2.reset();  // Table 4.2: 1e-3 -> J indefinite (FLAG-2)
  const std::string what = message_of<std::invalid_argument>([&] { (void)run_case(c, dir); });
  EXPECT_NE(what.find("wheel_inertia_kg_m2 = 1e-5"), std::string::npos) << what;
}

TEST(RwaNumericalConfig, ScenarioPresetsMatchEquations4_63To4_67) {
  using Faults = std::vector<std::string>;
  EXPECT_EQ(thesis_fault_scenario("4.63")->faults,
            (Faults{"wheel1:bias=0.1@10-30", "wheel2:scale=0.5@10"}));  // Eq. 4.63
  EXPECT_EQ(thesis_fault_scenario("4.65")->faults,
            (Faults{"wheel1:bias=0.1@10-30", "wheel3:fail@10", "wheel2:scale=0.5@10"}));  // 4.65
  EXPECT_EQ(thesis_fault_scenario("4.67")->faults,
            (Faults{"wheel2:bias=0.1@10-20", "wheel1:fail@5", "wheel3:fail@5"}));  // Eq. 4.67
  EXPECT_EQ(thesis_fault_scenario("4.65")->name, "4.65");
  EXPECT_EQ(thesis_fault_scenario("4.67")->configuration,
            controllers::WheelConfiguration::pyramid4);
}

TEST(RwaNumericalConfig, UnknownPlantIsRefusedWithTheChoices) {
  ScratchDir dir;
  const auto file = dir.write("plant.toml", "[session]\nplant = \"analytic\"\n");
  const std::string what = message_of<ConfigError>([&] { (void)load_rwa_config(file); });
  EXPECT_NE(what.find("plant.toml:2: session.plant = \"analytic\" is not allowed (allowed: hil, "
                      "numerical)"),
            std::string::npos)
      << what;
}

TEST(RwaNumericalConfig, BoardAndLinkFaultsAreRefused) {
  ScratchDir dir;
  NumericalRunRequest request;
  request.config = numerical_case(1);
  request.config.out_dir = dir.path();
  request.faults = parse_fault_specs({"link:drop@1"});
  EXPECT_THROW((void)run_rwa_numerical(request), std::invalid_argument);
  request.faults = parse_fault_specs({"wheel4:fail@1"});  // Case I has three wheels
  EXPECT_THROW((void)run_rwa_numerical(request), std::invalid_argument);
}

// ---- Step size and the literal disturbance ----------------------------------------------

TEST(RwaNumerical, StepOf1e4DivergesThePureSgnLaw) {
  // Spec §14.6: (rho + 1) eta >= 1 N m on J = 5e-4 kg m^2 moves omega by >= 0.2 rad/s per
  // 1e-4 s step, as large as the sliding variable itself.
  RwaConfig c = numerical_case(1);
  c.numerical.step_s = 1e-4;
  c.duration_s = 2.0;
  const auto diverged_at_s = divergence_time_s(c);
  ASSERT_TRUE(diverged_at_s.has_value());
  EXPECT_LT(*diverged_at_s, 1.0);
}

TEST(RwaNumerical, PdEscapesUnderTheLiteralDisturbance) {
  // FLAG-4: J domega/dt ~ (1/2 + |omega|^2) has a finite escape time of about
  // (pi/2) J / sqrt(1/2) ~ 1-2 ms; PD's restoring torque (~1e-4 N m) cannot stop it.
  RwaConfig c = pd_case(1, 1.0);
  c.disturbance_scale = 1.0;
  c.numerical.step_s = 1e-5;
  EXPECT_LT(divergence_time_s(c).value_or(1e9), 0.01);
}

// ---- S1-S10 -----------------------------------------------------------------------------

TEST(RwaNumericalS1, ProposedLawCaseISettlesIn16PlusMinus4s) {
  SKIP_LONG_RUN_UNDER_ASAN();
  ScratchDir dir;
  RwaConfig c = numerical_case(1);  // literal: Jw = 1e-3, k_d = 1, pure sgn, no clamp
  c.duration_s = 20.0;
  const auto r = run_case(c, dir);
  ASSERT_FALSE(r.diverged_at_s.has_value());
  const auto settled = qe_settling_time_s(r.records, kSettleBand);
  ASSERT_TRUE(settled.has_value());
  EXPECT_GE(*settled, 12.0);
  EXPECT_LE(*settled, 20.0);
  EXPECT_GT(r.records.back().q_BL[3], 0.9999);  // q4e -> +1
}

TEST(RwaNumericalS2, PdCaseIEnvelopeDecaysAtZetaOmegaN) {
  ScratchDir dir;
  const auto r = run_case(pd_case(1, 40.0), dir);
  ASSERT_FALSE(r.diverged_at_s.has_value());
  // Eq. 4.62: zeta omega_n = 0.7 * 0.35 = 0.245 1/s. Linearised, theta'' + 2 zeta wn theta' +
  // (wn^2 / 2) theta = 0 (K q_e with q_e ~ theta / 2): the real part of the poles stays 0.245.
  EXPECT_NEAR(envelope_decay_rate_1_s(r.records, 10.0, 40.0, 0.5), 0.245, 0.245 * 0.03);
  // The 2% time exceeds the designed ts = 4 / (zeta wn) = 16.33 s (spec §14.3: 24.3 s).
  const auto settled = qe_settling_time_s(r.records, kSettleBand);
  ASSERT_TRUE(settled.has_value());
  EXPECT_GT(*settled, 16.33);
}

TEST(RwaNumericalS3, PdCaseIBiasFaultTumblesTheBodyAtTheDampingLimitedRate) {
  ScratchDir dir;
  const auto r = run_case(pd_case(1, 30.0), dir, "4.63");
  ASSERT_FALSE(r.diverged_at_s.has_value());
  // The +0.1 V bias adds -Kt 0.1 / Ra = -1.3667e-3 N m about x, 22x the largest PD restoring
  // torque K_x = 0.1225 J_x = 6.1e-5 N m: q1e sweeps through -1 (thesis: -0.6), and the body
  // spins at the rate where damping balances the bias, -1.3667e-3 / (0.49 J_x).
  EXPECT_LT(min_of(window(r.records, 10.0, 30.0, q_component(0))), -0.9);
  const double J_x = 0.0015 - 1e-3;  // Eq. 4.2, A = I3, Jw = 1e-3
  const double terminal_rate = -(0.0082 * 0.1 / 0.6) / (0.49 * J_x);
  const auto omega_x =
      window(r.records, 25.0, 30.0, [](const RwaTelemetry& x) { return x.omega_e_B_rad_s[0]; });
  EXPECT_NEAR(mean_of(omega_x), terminal_rate, 0.01 * std::abs(terminal_rate));
}

TEST(RwaNumericalS4, ProposedLawCaseIFaultyHoldsQ1WithinPoint1AndReturns) {
  SKIP_LONG_RUN_UNDER_ASAN();
  ScratchDir dir;
  RwaConfig c = numerical_case(1);
  c.duration_s = 31.0;  // the bias window 10-30 s and one second after it
  const auto r = run_case(c, dir, "4.63");
  ASSERT_FALSE(r.diverged_at_s.has_value());
  const auto q1 = window(r.records, 10.0, 30.0, q_component(0));
  EXPECT_LE(std::max(-min_of(q1), max_of(q1)), 0.1);
  EXPECT_LT(qe_norm(r.records.back()), kSettleBand);
}

TEST(RwaNumericalS5S6S7, CaseIIFaultyProposedConvergesWhilePdKeepsAnError) {
  SKIP_LONG_RUN_UNDER_ASAN();
  // One proposed run serves S5 (convergence, wheel 3 reported 0), S6 (comparison with PD) and
  // S7 (Fig. 4.9-4.12 windows): it is the expensive part (3e6 RK4 steps).
  ScratchDir dir;
  RwaConfig c = numerical_case(2);  // Jw = 1e-5 (FLAG-2), k_d = 1e-3
  c.duration_s = 30.0;
  const auto smc = run_case(c, dir, "4.65");
  ASSERT_FALSE(smc.diverged_at_s.has_value());
  EXPECT_LT(qe_norm(smc.records.back()), kSettleBand);  // S5
  for (const auto& rec : smc.records) {
    if (rec.t_s < 10.0) continue;
    ASSERT_EQ(rec.voltage_cmd_V[2], 0.0) << rec.t_s;      // v3 = 0 (Eq. 4.65)
    ASSERT_EQ(rec.wheel_speed_rad_s[2], 0.0) << rec.t_s;  // Omega3 reported 0 (FLAG-9)
  }
  // S7 (weak): q_e and Omega inside the Fig. 4.9 / 4.12 windows; the voltages are not: the
  // literal switching term asks for ~1 N m, about 73 V per wheel (FLAG-13), against -2...4 V.
  for (std::size_t k = 0; k < 4; ++k) {
    const auto q = window(smc.records, 0.0, 30.0, q_component(k));
    EXPECT_GE(min_of(q), -0.2);
    EXPECT_LE(max_of(q), 1.2);
  }
  EXPECT_LE(smc.metrics.max_abs_wheel_speed_rad_s, 500.0);
  EXPECT_GT(smc.metrics.max_abs_voltage_V, 50.0);

  ScratchDir pd_dir;
  const auto pd = run_case(pd_case(2, 100.0), pd_dir, "4.65");
  ASSERT_FALSE(pd.diverged_at_s.has_value());
  const double pd_tail = mean_of(window(pd.records, 90.0, 100.0, qe_norm));
  const double smc_tail = mean_of(window(smc.records, 20.0, 30.0, qe_norm));
  EXPECT_GT(pd_tail, 3.0 * smc_tail);  // S6
}

TEST(RwaNumericalS8S9, CaseIIIIsNominalUntil5sThenStuckOnTheUnactuatedAxis) {
  SKIP_LONG_RUN_UNDER_ASAN();
  ScratchDir dir;
  RwaConfig c = numerical_case(3);
  c.disturbance_scale = 0.0;  // isolates the fault response (k_d = 1e-3 tumbles it about the axis)
  c.duration_s = 25.0;        // 5 s after the bias ends the transverse error is < 7% of |q_e|
  const auto faulty = run_case(c, dir, "4.67");
  ScratchDir free_dir;
  c.duration_s = 5.0;
  const auto nominal = run_case(c, free_dir);
  // S8: until the wheels fail at 5 s the faulty run is the fault-free one, record for record.
  ASSERT_GE(faulty.records.size(), nominal.records.size());
  for (std::size_t k = 0; k < nominal.records.size(); ++k) {
    ASSERT_EQ(faulty.records[k].q_BL, nominal.records[k].q_BL) << k;
  }
  EXPECT_LT(qe_norm(nominal.records.back()), 0.5 * kQv0Norm);
  // S9: no NaN or crash; rho rises once the bias starts at 10 s. (At 5 s it does not: the error
  // then lies along [1, 1, 1], inside the span of wheels 2 and 4, so |sigma| keeps falling.)
  ASSERT_FALSE(faulty.diverged_at_s.has_value());
  const Column rho = [](const RwaTelemetry& r) { return r.rho; };
  const double rho_at_10 = window(faulty.records, 9.985, 9.995, rho).back();  // t = 9.99 s
  EXPECT_GT(mean_of(window(faulty.records, 10.5, 12.0, rho)), rho_at_10);
  EXPECT_LT(mean_of(window(faulty.records, 5.5, 6.0, rho)),
            window(faulty.records, 4.985, 4.995, rho).back());
  // The remaining error lies along, and drifts about, the axis no healthy wheel can torque
  // (FLAG-7): nothing can remove it, so it is not required to converge (spec §13.3).
  const auto& last = faulty.records.back();
  const Eigen::Vector3d qe(last.q_BL[0], last.q_BL[1], last.q_BL[2]);
  EXPECT_GT(qe.norm(), kSettleBand);
  EXPECT_GT(std::abs(qe.dot(Eigen::Vector3d(1.0, -1.0, 0.0).normalized())), 0.99 * qe.norm());
}

TEST(RwaNumericalS10, RatingsAreMonitoredFlaggedAndWrittenWithTheSetup) {
  ScratchDir dir;
  RwaConfig c = numerical_case(1);
  c.duration_s = 2.0;
  const auto r = run_case(c, dir, "", true);
  // Table 4.3: 8.68 mNm and 5000 rpm; the literal law demands N m from the first step and
  // spins a wheel past 523.6 rad/s within a second.
  ASSERT_TRUE(r.ratings.first_over_torque_s.has_value());
  EXPECT_EQ(*r.ratings.first_over_torque_s, 0.0);
  ASSERT_TRUE(r.ratings.first_over_speed_s.has_value());
  EXPECT_LT(*r.ratings.first_over_speed_s, 2.0);
  EXPECT_GE(r.ratings.max_abs_wheel_speed_rad_s, r.metrics.max_abs_wheel_speed_rad_s);
  EXPECT_GT(r.ratings.max_abs_wheel_speed_rad_s, r.ratings.speed_rating_rad_s);
  const auto& last = r.records.back();
  EXPECT_NE(last.status_flags & rwa_status::kSpeedLimited, 0u);

  nlohmann::json summary;
  std::ifstream(dir / "summary.json") >> summary;
  EXPECT_EQ(summary["setup"]["profile"], "thesis");
  EXPECT_EQ(summary["setup"]["step_s"], 1e-5);
  EXPECT_TRUE(summary["setup"]["voltage_limit_V"].is_null());
  EXPECT_EQ(summary["ratings"]["exceeded"], true);
  EXPECT_GT(summary["speed"]["real_time_factor"].get<double>(), 0.0);
  EXPECT_EQ(summary["loop"]["cycles"].get<long>(), 200000);  // 2 s of 1e-5 s steps
  test::expect_phase_timing(summary["loop"]);
  EXPECT_TRUE(std::filesystem::exists(dir / "numerical.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "telemetry.csv"));
}

}  // namespace
}  // namespace hilstation::daemon
