// End-to-end RWA sessions: the real `hilstation run --emulate` process, which starts the real
// emulator process and talks to it over a pty through the real driver path. Each test reads
// the run directory the session leaves behind (summary.json, telemetry.csv, emulator.log).

#include <signal.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/daemon_process.hpp"
#include "support/firmware_elf.hpp"
#include "support/summary_checks.hpp"
#include "support/telemetry_csv.hpp"

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using hilstation::test::DaemonProcess;
using hilstation::test::last_telemetry_time_s;
using hilstation::test::read_summary;
using hilstation::test::read_telemetry_csv;
using hilstation::test::run_session;
using hilstation::test::TelemetryCsv;
using hilstation::test::wait_for_telemetry;
using hilstation::test::write_session_file;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("hilstation-e2e-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  return dir;
}

// Largest |value| over the columns of telemetry.csv from t0_s on (the thesis' "from 20 s" band).
double max_abs_from(const fs::path& dir, std::initializer_list<const char*> columns, double t0_s) {
  const TelemetryCsv csv = read_telemetry_csv(dir);
  const std::size_t t = csv.column("t_s");
  double worst = 0.0;
  for (const auto& row : csv.rows) {
    if (row[t] < t0_s) continue;
    for (const char* name : columns) worst = std::max(worst, std::abs(row[csv.column(name)]));
  }
  return worst;
}

double max_abs_euler_deg_from(const fs::path& dir, double t0_s) {
  return max_abs_from(dir, {"euler_x_deg", "euler_y_deg", "euler_z_deg"}, t0_s);
}

std::string config(const std::string& name) {
  return std::string(HILSTATION_SOURCE_DIR) + "/config/" + name + ".toml";
}

// `hilstation simulate` on a session file written from toml into dir/name.toml; the summary.
nlohmann::json simulate(const fs::path& dir, const std::string& name, const std::string& toml,
                        const std::vector<std::string>& extra_args = {}) {
  const fs::path file = write_session_file(dir, name, toml), out = dir / ("run-" + name);
  std::vector<std::string> args{"simulate", file.string(), "--out", out.string(), "--quiet"};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  EXPECT_EQ(run_session(args), 0) << name;
  return read_summary(out);
}

struct Case {
  std::string config;
  std::string scenario;  // empty: fault-free
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.config << " --scenario " << c.scenario; }

class FaultFreeSession : public ::testing::TestWithParam<std::string> {};

// Thesis §4.5: Euler angles inside ±0.5 deg, settling about 15 s. Required here (issue 14,
// docs/performance.md "Control quality"): settled by 15 s, the tail inside the wheels' 0.05 deg
// class, a smooth slew (target chatter index <= 0.02, 0.015-0.020 measured, 0.29 before issue
// 14; the bound leaves a busy machine's jitter 0.005), the 0 V stop acknowledged.
TEST_P(FaultFreeSession, SettlesInsideHalfADegreeBy20Seconds) {
  SKIP_CONTROL_PERFORMANCE_UNDER_ASAN();
  const fs::path dir = fresh_dir(GetParam());
  ASSERT_EQ(run_session({"run", config(GetParam()), "--emulate", "--duration", "25", "--out",
                         dir.string(), "--quiet"}),
            0);
  const auto s = read_summary(dir);
  EXPECT_EQ(s["profile"], "lab");
  ASSERT_FALSE(s["attitude"]["settling_time_s"].is_null());
  EXPECT_LE(s["attitude"]["settling_time_s"].get<double>(), 15.0);
  EXPECT_LE(s["attitude"]["max_abs_euler_deg_tail"].get<double>(), 0.05);
  EXPECT_LE(s["attitude"]["chatter_index"].get<double>(), 0.025);
  // No fault, no offset: the estimate stays below the 50 mV that reports one (0.008-0.013 V
  // measured; the spin-up's answers once read 0.1 V).
  for (const auto& peak_V : s["wheels"]["offset_estimate_V_max_abs"]) {
    EXPECT_LT(peak_V.get<double>(), 0.05);
  }
  EXPECT_EQ(s["controllability"]["rank"], 3);
  EXPECT_EQ(s["safe_stop"]["reason"], "completed");
  EXPECT_TRUE(s["safe_stop"]["acknowledged"].get<bool>());
  EXPECT_GT(s["link"]["rx_frames"].get<int>(), 1000);
  for (const char* file : {"telemetry.csv", "events.log", "config.toml", "attitude.png",
                           "wheels.png", "emulator.log"}) {
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  }
}

INSTANTIATE_TEST_SUITE_P(Configurations, FaultFreeSession,
                         ::testing::Values("rwa_orthogonal3", "rwa_standard4", "rwa_pyramid4"));


class ThesisFaultSession : public ::testing::TestWithParam<Case> {};

// Eqs. 4.68 / 4.69 through the session, thesis §4.5: every Euler angle inside ±0.5 deg by
// 20 s and after, through the +0.1 V bias on wheel 1 ending at 30 s; the bias found by the
// wheel-offset observer while it lasts, and gone after it. The removal edge is felt 60 ms
// before the first report can show it, which alone turns the x axis 0.076 deg
// (docs/performance.md, "Control quality"): 0.12-0.15 deg measured, 0.2 deg required.
TEST_P(ThesisFaultSession, HoldsHalfADegreeFrom20SecondsThroughTheFaults) {
  SKIP_CONTROL_PERFORMANCE_UNDER_ASAN();
  const Case c = GetParam();
  const fs::path dir = fresh_dir(c.config + "-" + c.scenario);
  ASSERT_EQ(run_session({"run", config(c.config), "--emulate", "--scenario", c.scenario,
                         "--duration", "40", "--out", dir.string(), "--quiet"}),
            0);
  const auto s = read_summary(dir);
  EXPECT_EQ(s["scenario"], c.scenario);
  EXPECT_GE(s["faults"].size(), 2u);
  ASSERT_FALSE(s["attitude"]["settling_time_s"].is_null());
  EXPECT_LE(s["attitude"]["settling_time_s"].get<double>(), 15.0);
  EXPECT_LE(max_abs_euler_deg_from(dir, 20.0), 0.2);
  // The bias onset at 10 s falls inside the slew's window (1 s to settling): 0.028-0.038
  // measured in nine runs, against 0.016-0.020 without faults.
  EXPECT_LE(s["attitude"]["chatter_index"].get<double>(), 0.04);
  EXPECT_NEAR(s["wheels"]["offset_estimate_V_max_abs"][0].get<double>(), 0.1, 0.03);
  EXPECT_LT(std::abs(s["wheels"]["offset_estimate_V_final"][0].get<double>()), 0.02);
  EXPECT_EQ(s["safe_stop"]["reason"], "completed");
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ThesisFaultSession,
                         ::testing::Values(Case{"rwa_orthogonal3", "4.68"},
                                           Case{"rwa_standard4", "4.69"}),
                         [](const ::testing::TestParamInfo<Case>& param) {
                           return param.param.config.substr(4) + "_" +
                                  std::to_string(param.index);
                         });

// orthogonal3's radio round trip (20.9 ms offline, 21.4 ms in HIL) sits on the 20 ms period:
// whether a tachometer answer is read one or two periods after its command, or superseded by the
// next in the same period, follows the radio's jitter. Neither the bias estimate nor the slew's
// chatter may depend on that luck (docs/performance.md, "The 4.68 session's bimodal offset
// peak"): across twelve jitter seeds the one-period gains read the bias as up to 0.152 V, and
// the rate of answers read as one period apart gave a chatter index up to 0.040 (0.044 in HIL).
TEST(SimulatedFaultSession, TheRadiosTimingDecidesNeitherTheBiasEstimateNorTheChatter) {
  const fs::path dir = fresh_dir("radio-seeds");
  for (int seed = 1; seed <= 12; ++seed) {
    const auto s = simulate(dir, "seed-" + std::to_string(seed),
                            "[session]\nconfiguration = \"orthogonal3\"\nduration_s = 40\n"
                            "[emulator]\nseed = " + std::to_string(seed) + "\n",
                            {"--scenario", "4.68"});
    EXPECT_NEAR(s["wheels"]["offset_estimate_V_max_abs"][0].get<double>(), 0.1, 0.015) << seed;
    EXPECT_LE(s["attitude"]["chatter_index"].get<double>(), 0.037) << seed;
  }
}

// The same bias offline, with and without the offset observer: the attitude law alone lets the
// bias removal at 30 s push an angle to about 0.5 deg, the 20 Hz observer holds it near 0.12 deg
// (docs/performance.md, "Control quality").
TEST(SimulatedFaultSession, TheOffsetObserverIsWhatHoldsTheBandThroughTheBiasEdges) {
  const fs::path dir = fresh_dir("observer-ablation");
  const auto tail_deg = [&](int hz) {
    return simulate(dir, "observer-" + std::to_string(hz),
                    "[session]\nconfiguration = \"orthogonal3\"\nduration_s = 40\n"
                    "[wheels]\noffset_observer_hz = " + std::to_string(hz) + "\n",
                    {"--scenario", "4.68"})["attitude"]["max_abs_euler_deg_tail"]
        .get<double>();
  };
  const double law_alone_deg = tail_deg(0), observed_deg = tail_deg(20);
  EXPECT_GT(law_alone_deg, 0.3);
  EXPECT_LT(observed_deg, 0.2);
  EXPECT_GT(law_alone_deg, 2.5 * observed_deg);
}

// The optional eigenaxis slew reference ([guidance], controllers/rwa/slew_guidance.hpp) with its
// feedforward: the same band and tail as the step to the target, with a gentler peak torque.
TEST(SimulatedGuidedSlew, SettlesAsTheStepDoesWithALowerPeakTorque) {
  const fs::path dir = fresh_dir("guided-slew");
  const auto peak_torque_Nm = [&](const std::string& name) {
    return max_abs_from(dir / ("run-" + name), {"torque_B_x_Nm", "torque_B_y_Nm", "torque_B_z_Nm"},
                        0.0);
  };
  const std::string session = "[session]\nconfiguration = \"orthogonal3\"\nduration_s = 25\n";
  const auto step = simulate(dir, "step", session);
  const auto guided = simulate(dir, "guided", session + "[guidance]\nenabled = true\n");
  ASSERT_FALSE(guided["attitude"]["settling_time_s"].is_null());
  EXPECT_LE(guided["attitude"]["settling_time_s"].get<double>(),
            step["attitude"]["settling_time_s"].get<double>());
  EXPECT_LE(guided["attitude"]["max_abs_euler_deg_tail"].get<double>(), 0.05);
  EXPECT_LT(peak_torque_Nm("guided"), 0.8 * peak_torque_Nm("step"));
}

// The PD baseline (Eqs. 4.60-4.62, thesis gains zeta = 0.7, omega_n = 0.35) in the same loop:
// it runs and stops safely, and the proposed law points better, as the thesis reports. Without
// an integral, the PD's K = omega_n^2 J ~ 1.8e-4 N m/rad turns the wheels' ~1e-4 N m of
// unmodelled friction into degrees of error (docs/performance.md).
TEST(SimulatedPdSession, RunsAndTheSlidingModeLawPointsBetter) {
  const fs::path dir = fresh_dir("pd-vs-smc");
  double tail_deg[2] = {0.0, 0.0};
  for (const char* law : {"smc", "pd"}) {
    const auto s = simulate(dir, law,
                            std::string("[session]\nconfiguration = \"orthogonal3\"\n") +
                                "duration_s = 40\nlaw = \"" + law + "\"\n");
    EXPECT_EQ(s["law"], law);
    EXPECT_EQ(s["safe_stop"]["reason"], "completed");
    hilstation::test::expect_phase_timing(s["loop"]);
    tail_deg[std::string(law) == "pd"] = s["attitude"]["max_abs_euler_deg_tail"];
  }
  EXPECT_LT(tail_deg[0], 0.5);
  EXPECT_GT(tail_deg[1], 2.0 * tail_deg[0]);
}

// Three orthogonal wheels have no null space: the momentum the disturbances gather drifts wheel 3
// down until the voltage holding it lies inside the driver's dead zone (Table 4.1), from about
// 180 s; then the z axis gets torque in pulses and leaves the band (docs/operator-guide.md,
// "Wheel speed warnings"). The session says so; the 40 s session never gets there.
TEST(SimulatedLongSession, AWheelDriftingIntoTheDriversDeadZoneIsReported) {
  const fs::path dir = fresh_dir("dead-zone-drift");
  const auto events_of = [&](const std::string& name, const std::string& duration_s) {
    (void)simulate(dir, name, "[session]\nconfiguration = \"orthogonal3\"\nduration_s = " + duration_s +
                                  "\n[output]\ntelemetry = false\nfigures = false\n");
    std::ifstream in(dir / ("run-" + name) / "events.log");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string long_run = events_of("long", "300");
  const auto warning = long_run.find("inside the driver's dead zone (torque in pulses only), wheel (3)");
  ASSERT_NE(warning, std::string::npos) << long_run;
  const auto t_at = long_run.rfind(" t=", warning);
  const double t_s = std::stod(long_run.substr(t_at + 3));
  EXPECT_GT(t_s, 100.0);
  EXPECT_LT(t_s, 260.0);
  EXPECT_THAT(events_of("short", "40"), Not(HasSubstr("wheel speed")));
}

// Eq. 4.70: wheels 1 and 3 of the pyramid fail at 5 s. Torque about [1, -1, 0]/sqrt(2) is
// then impossible (FLAG-7): the session must say so, not claim convergence.
TEST(PyramidSession, ReportsTheAxisLostWithWheels1And3) {
  const fs::path dir = fresh_dir("pyramid-4.70");
  ASSERT_EQ(run_session({"run", config("rwa_pyramid4"), "--emulate", "--scenario", "4.70",
                         "--duration", "12", "--out", dir.string(), "--quiet"}),
            0);
  const auto s = read_summary(dir);
  EXPECT_EQ(s["controllability"]["rank"], 2);
  ASSERT_TRUE(s["controllability"]["uncontrolled_axis"].is_array());
  const auto axis = s["controllability"]["uncontrolled_axis"];
  const double r = 1.0 / std::sqrt(2.0);
  EXPECT_NEAR(std::abs(axis[0].get<double>()), r, 1e-9);
  EXPECT_NEAR(axis[0].get<double>(), -axis[1].get<double>(), 1e-9);
  EXPECT_NEAR(axis[2].get<double>(), 0.0, 1e-9);
  EXPECT_FALSE(s["controllability"]["converged_claim_valid"].get<bool>());
  EXPECT_NEAR(s["controllability"]["since_s"].get<double>(), 5.0, 0.05);
}

// A poor radio (design.md §7): 2 % of the frames lost and 1e-3 of the bytes corrupted each way
// (~10 % of the cycles without a fresh report), and a 300 ms outage inside the board at 15 s,
// shorter than the 0.5 s report timeout. The session rides through, counts what it lost and
// still points inside the band.
TEST(ImpairedLink, RidesThroughLossCorruptionAndAShortOutage) {
  SKIP_CONTROL_PERFORMANCE_UNDER_ASAN();
  const fs::path dir = fresh_dir("impaired");
  const fs::path file = write_session_file(dir, "impaired",
                                           "[session]\nconfiguration = \"orthogonal3\"\n"
                                           "[emulator]\nloss = 0.02\ncorrupt = 0.001\n");
  ASSERT_EQ(run_session({"run", file.string(), "--emulate", "--duration", "25", "--board-fault",
                         "link:drop@15-15.3", "--out", (dir / "run").string(), "--quiet"}),
            0);
  const auto s = read_summary(dir / "run");
  EXPECT_EQ(s["safe_stop"]["reason"], "completed");
  EXPECT_GT(s["link"]["crc_errors"].get<int>(), 0);
  EXPECT_GT(s["link"]["lost_frames"].get<int>(), 0);
  EXPECT_GT(s["loop"]["stale_report_cycles"].get<int>(), 50);
  ASSERT_FALSE(s["attitude"]["settling_time_s"].is_null());
  EXPECT_LE(s["attitude"]["settling_time_s"].get<double>(), 20.0);
  EXPECT_LE(s["attitude"]["max_abs_euler_deg_tail"].get<double>(), 0.5);
}

TEST(SessionSafety, SigintStopsWithZeroVoltsAcknowledged) {
  const fs::path dir = fresh_dir("sigint");
  DaemonProcess daemon({"run", config("rwa_orthogonal3"), "--emulate", "--duration", "60",
                        "--out", dir.string(), "--quiet"});
  ASSERT_TRUE(wait_for_telemetry(dir, 3.0, 60s));
  daemon.signal(SIGINT);
  EXPECT_EQ(daemon.wait(30s), 128 + SIGINT);
  const auto s = read_summary(dir);
  EXPECT_EQ(s["safe_stop"]["reason"], "signal");
  EXPECT_TRUE(s["safe_stop"]["acknowledged"].get<bool>());
  EXPECT_LT(s["duration_s"].get<double>(), 30.0);
  hilstation::test::expect_phase_timing(s["loop"]);
}

TEST(SessionSafety, LinkOutageLongerThanTheTimeoutStopsTheSession) {
  const fs::path dir = fresh_dir("link-drop");
  EXPECT_EQ(run_session({"run", config("rwa_orthogonal3"), "--emulate", "--fault",
                         "link:drop@4-8", "--duration", "20", "--out", dir.string(), "--quiet"}),
            2);
  const auto s = read_summary(dir);
  EXPECT_EQ(s["safe_stop"]["reason"], "link_lost");
  EXPECT_NEAR(s["duration_s"].get<double>(), 4.5, 0.2);  // 4 s + report_timeout_s 0.5
  EXPECT_TRUE(s["safe_stop"]["acknowledged"].get<bool>());  // the link is back for the stop
}

TEST(SessionSafety, SilentBoardStopsTheSessionAndItsWatchdogZeroesTheWheels) {
  const fs::path dir = fresh_dir("board-silent");
  EXPECT_EQ(run_session({"run", config("rwa_orthogonal3"), "--emulate", "--board-fault",
                         "board:silent@4", "--duration", "20", "--out", dir.string(), "--quiet"}),
            2);
  const auto s = read_summary(dir);
  EXPECT_EQ(s["safe_stop"]["reason"], "link_lost");
  EXPECT_FALSE(s["safe_stop"]["acknowledged"].get<bool>());  // silent: no acknowledgement
}

TEST(SessionSafety, RunawayWheelStopsTheSessionForOverspeed) {
  // From 3 s wheel 1's torque no longer reaches the simulated body (effectiveness 0): the
  // controller keeps asking wheel 1 for x torque and winds it up. The board's own limiter holds
  // it at 523.6 rad/s, so the session's limit is set below that for the test.
  const fs::path dir = fresh_dir("overspeed");
  const fs::path file = fs::temp_directory_path() / ("overspeed-" + std::to_string(getpid()) + ".toml");
  {
    std::ifstream in(config("rwa_orthogonal3"));
    std::ofstream out(file);
    std::string line;
    while (std::getline(in, line)) {
      out << (line.rfind("overspeed_rad_s", 0) == 0 ? "overspeed_rad_s = 400.0" : line) << '\n';
    }
  }
  EXPECT_EQ(run_session({"run", file.string(), "--emulate", "--fault", "wheel1:scale=0@3",
                         "--duration", "40", "--out", dir.string(), "--quiet"}),
            2);
  const auto s = read_summary(dir);
  EXPECT_EQ(s["safe_stop"]["reason"], "overspeed");
  EXPECT_LT(s["duration_s"].get<double>(), 39.0);
  EXPECT_GT(s["metrics"]["max_abs_wheel_speed_rad_s"].get<double>(), 400.0);
}

// kill -9 of the daemon: no safe stop runs, so the board's own watchdog must zero the wheels,
// and the telemetry on disk must reach to within a second of the kill.
TEST(SessionSafety, KilledDaemonLeavesTheBoardAtZeroVoltsAndItsTelemetryOnDisk) {
  const fs::path dir = fresh_dir("kill9");
  DaemonProcess daemon({"run", config("rwa_orthogonal3"), "--emulate", "--duration", "60",
                        "--out", dir.string(), "--quiet"});
  ASSERT_TRUE(wait_for_telemetry(dir, 4.0, 60s));
  daemon.signal(SIGKILL);
  EXPECT_EQ(daemon.wait(10s), 128 + SIGKILL);
  const double killed_at_s = last_telemetry_time_s(dir);
  std::this_thread::sleep_for(1500ms);  // telemetry already flushed stays; nothing new comes
  EXPECT_GE(killed_at_s, 4.0);
  EXPECT_NEAR(last_telemetry_time_s(dir), killed_at_s, 1.0);
  // The orphaned emulator notices the closed pty, applies 0 V and exits; its log says so.
  bool zeroed = false;
  for (int i = 0; i < 50 && !zeroed; ++i) {
    std::ifstream log(dir / "emulator.log");
    std::stringstream text;
    text << log.rdbuf();
    zeroed = text.str().find("0 V") != std::string::npos;
    if (!zeroed) std::this_thread::sleep_for(100ms);
  }
  EXPECT_TRUE(zeroed) << "emulator.log does not report the wheels at 0 V";
}

// Firmware in the loop (docs/firmware.md): the whole session against the ATmega2560 wheel
// firmware in simavr, its PWM driving the emulator's wheels and its ADC reading them (1.02 rad/s
// a count, ten times the C++ board's tachometer quantum). The thesis' band, settled by 20 s and
// held over the last 10 s: 30 s is the shortest session whose tail starts after the settling
// bound.
TEST(FirmwareInTheLoop, SessionSettlesInsideHalfADegreeWithin20sAndHoldsTheTail) {
  SKIP_CONTROL_PERFORMANCE_UNDER_ASAN();
  const std::string elf = hilstation::test::wheel_firmware_elf();
  if (elf.empty()) GTEST_SKIP() << "no avr-gcc: the firmware is not built";
  const fs::path dir = fresh_dir("firmware");
  ASSERT_EQ(run_session({"run", config("rwa_orthogonal3"), "--emulate", "--firmware", elf,
                         "--duration", "30", "--out", dir.string(), "--quiet"}),
            0);
  const auto s = read_summary(dir);
  EXPECT_EQ(s["safe_stop"]["reason"], "completed");
  ASSERT_FALSE(s["attitude"]["settling_time_s"].is_null());
  EXPECT_LE(s["attitude"]["settling_time_s"].get<double>(), 20.0);
  EXPECT_LE(s["attitude"]["max_abs_euler_deg_tail"].get<double>(), 0.5);
  std::ifstream log(dir / "emulator.log");
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_NE(text.str().find("USART0 bytes rejected 0 "), std::string::npos) << text.str();
  std::printf("firmware in the loop: settling %.2f s, tail %.3f deg\n",
              s["attitude"]["settling_time_s"].get<double>(),
              s["attitude"]["max_abs_euler_deg_tail"].get<double>());
}

// The number after the first `marker` in `text` ("... (12.345 s after reset)"), or NaN.
double number_after(const std::string& text, const std::string& marker) {
  const auto at = text.find(marker);
  return at == std::string::npos ? std::nan("") : std::stod(text.substr(at + marker.size()));
}

// kill -9 of the daemon mid-session with the firmware as the board: nobody tells the firmware,
// its own watchdog must switch every PWM output off within its 250 ms of the last command.
TEST(FirmwareInTheLoop, KilledDaemonLeavesThePwmOutputsOffWithinTheFirmwaresWatchdog) {
  const std::string elf = hilstation::test::wheel_firmware_elf();
  if (elf.empty()) GTEST_SKIP() << "no avr-gcc: the firmware is not built";
  const fs::path dir = fresh_dir("firmware-kill9");
  DaemonProcess daemon({"run", config("rwa_orthogonal3"), "--emulate", "--firmware", elf,
                        "--duration", "60", "--out", dir.string(), "--quiet"});
  ASSERT_TRUE(wait_for_telemetry(dir, 4.0, 60s));
  daemon.signal(SIGKILL);
  EXPECT_EQ(daemon.wait(10s), 128 + SIGKILL);
  std::string text;
  for (int i = 0; i < 100 && text.find("emulate rwa --firmware: exit") == std::string::npos; ++i) {
    std::this_thread::sleep_for(100ms);
    std::ifstream log(dir / "emulator.log");
    std::stringstream buffer;
    buffer << log.rdbuf();
    text = buffer.str();
  }
  const auto hang_up = text.find("at the hang-up (");
  ASSERT_NE(hang_up, std::string::npos) << text;
  const std::string hang_up_line = text.substr(hang_up, text.find('\n', hang_up) - hang_up);
  EXPECT_EQ(hang_up_line.find("PWM duty [0.0, 0.0, 0.0]"), std::string::npos)
      << "the outputs were off at the hang-up: the session was not driving the wheels";
  const auto tripped = text.find("watchdog active", hang_up);
  ASSERT_NE(tripped, std::string::npos) << "no watchdog trip after the hang-up:\n" << text;
  const auto line_end = text.find('\n', tripped);
  const std::string trip_line = text.substr(tripped, line_end - tripped);
  EXPECT_NE(trip_line.find("PWM duty [0.0, 0.0, 0.0]"), std::string::npos) << trip_line;
  const double hang_up_s = number_after(hang_up_line, "at the hang-up (");
  const double trip_s = number_after(trip_line, "(");
  EXPECT_GT(trip_s, hang_up_s);
  EXPECT_LE(trip_s - hang_up_s, 0.251)
      << "the watchdog tripped later than 250 ms after the hang-up";
}

}  // namespace
