// End-to-end SAFE sessions: the real `hilstation run --emulate` process, which starts the real
// `hilstation emulate safe` process (valve board on a pty, platform physics, camera on an MJPEG
// stream) and closes the loop through the real driver and capture paths. Each test reads the
// run directory: summary.json, telemetry.csv and the emulator's ground truth (truth.csv).

#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/daemon_process.hpp"
#include "support/safe_truth.hpp"
#include "support/scratch_dir.hpp"
#include "support/summary_checks.hpp"
#include "support/telemetry_csv.hpp"

namespace hilstation::test {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kPoseStale = 1u << 0;   // daemon/session/safe/safe_telemetry.hpp safe_status
constexpr std::uint32_t kSafetyHold = 1u << 7;
constexpr double kPeriod_s = 0.1;               // loop.rate_hz = 10

std::string config(const std::string& name) {
  return std::string(HILSTATION_SOURCE_DIR) + "/config/" + name + ".toml";
}

std::vector<std::string> session_args(const std::string& name, const fs::path& out, double duration_s,
                                      std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"run", config(name), "--emulate", "--quiet", "--out", out.string(),
                                "--duration", std::to_string(duration_s)};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

struct Row {
  double t_s = 0, pose_age_ms = 0;
  std::uint32_t commanded = 0, status = 0;
};

std::vector<Row> read_telemetry(const fs::path& dir) {
  const hilstation::test::TelemetryCsv csv = hilstation::test::read_telemetry_csv(dir);
  const std::size_t t = csv.column("t_s"), age = csv.column("pose_age_ms"),
                    cmd = csv.column("valves_commanded"), status = csv.column("status_flags");
  std::vector<Row> rows;
  for (const auto& f : csv.rows) {
    rows.push_back({f[t], f[age], static_cast<std::uint32_t>(f[cmd]),
                    static_cast<std::uint32_t>(f[status])});
  }
  return rows;
}

// The truth row at session time t_s (telemetry clock), by the two processes' monotonic clocks.
const TruthRow* truth_at(const std::vector<TruthRow>& truth, double session_start_s, double t_s) {
  const double at = session_start_s + t_s;
  for (const TruthRow& r : truth) {
    if (r.monotonic_s >= at) return &r;
  }
  return nullptr;
}

// The daemon never fires on a stale pose: every cycle whose pose was older than the timeout
// (camera.pose_timeout_s = 0.25 s), or that had none, commanded all valves closed and said so.
void expect_no_fire_on_stale_pose(const std::vector<Row>& rows) {
  for (const Row& r : rows) {
    if (!(r.pose_age_ms <= 250.0)) {
      EXPECT_EQ(r.commanded, 0U) << "fired on a stale pose at t = " << r.t_s;
      EXPECT_TRUE(r.status & kPoseStale) << "stale pose not flagged at t = " << r.t_s;
    }
  }
}

// Every valve closed, by the emulator's truth, within one control period (plus the radio and
// the valves' 10 ms closing delay) of each cycle that entered a safety hold.
void expect_valves_closed_within_a_period(const std::vector<Row>& rows, const std::vector<TruthRow>& truth,
                                          double session_start_s) {
  int holds = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (!(rows[i].status & kSafetyHold) || (rows[i - 1].status & kSafetyHold)) continue;
    ++holds;
    const TruthRow* after = truth_at(truth, session_start_s, rows[i].t_s + kPeriod_s);
    ASSERT_NE(after, nullptr) << "no truth after the hold at " << rows[i].t_s;
    EXPECT_EQ(after->mask, 0.0) << "valves still open one period after the hold at t = " << rows[i].t_s;
  }
  EXPECT_GT(holds, 0);
}

struct Acquisition {
  nlohmann::json summary;
  double truth_tail_max_m = 0.0;  // true distance from the target over the last 10 s
  double tracking_rms_m = 0.0;    // daemon's estimate against the truth at the same instant
};

Acquisition judge(const fs::path& dir) {
  Acquisition a;
  a.summary = read_summary(dir);
  const std::vector<TruthRow> truth = read_truth(dir / "truth.csv");
  const double start_s = a.summary["session_start_monotonic_s"].get<double>();
  const double end_s = a.summary["duration_s"].get<double>();
  std::ifstream in(dir / "telemetry.csv");
  std::string line;
  std::getline(in, line);
  double sum_sq = 0.0;
  int n = 0;
  while (std::getline(in, line)) {
    std::vector<double> f;
    for (std::stringstream s(line); std::getline(s, line, ',');) f.push_back(std::stod(line));
    const TruthRow* r = truth_at(truth, start_s, f[0]);
    if (r == nullptr || !std::isfinite(f[1])) continue;
    sum_sq += std::pow(f[1] - r->x_m, 2) + std::pow(f[2] - r->y_m, 2);
    ++n;
    if (f[0] >= end_s - 10.0) a.truth_tail_max_m = std::max(a.truth_tail_max_m, std::hypot(r->x_m, r->y_m));
  }
  a.tracking_rms_m = n > 0 ? std::sqrt(sum_sq / n) : INFINITY;
  return a;
}

TEST(SafeSession, FullyActuatedAndUnderactuatedAcquireTheTargetAndFullyActuatedSettlesFirst) {
  SKIP_CONTROL_PERFORMANCE_UNDER_ASAN();
  const ScratchDir dir("hilstation-e2e-safe");
  // The underactuated law closes in with the slowest mode of Eq. 3.72 (10.2 s in the lab
  // profile) and then rests inside its 2.57 mm dead-band disk (safe_gains.hpp); the fully
  // actuated one settles in 5 s. Both at once: each process pair needs well under a core (20
  // frames/s each way).
  DaemonProcess full(session_args("safe_full", dir / "full", 40.0));
  DaemonProcess under(session_args("safe_underactuated", dir / "under", 60.0));
  ASSERT_EQ(full.wait(90s), 0);
  ASSERT_EQ(under.wait(90s), 0);
  const Acquisition fa = judge(dir / "full");
  const Acquisition ua = judge(dir / "under");
  for (const Acquisition* a : {&fa, &ua}) {
    const nlohmann::json& s = a->summary;
    EXPECT_EQ(s["kind"], "safe");
    EXPECT_EQ(s["mode"], "hil");
    EXPECT_EQ(s["safe_stop"]["reason"], "completed");
    EXPECT_TRUE(s["safe_stop"]["acknowledged"].get<bool>());
    ASSERT_FALSE(s["position"]["settling_time_s"].is_null()) << s.dump(2);
    EXPECT_LT(s["position"]["settling_time_s"].get<double>(), 35.0);
    EXPECT_LT(s["position"]["max_error_m_tail"].get<double>(), 0.02);  // the thesis asks 0.1 m
    EXPECT_LT(a->truth_tail_max_m, 0.02);                                // and so says the truth
    EXPECT_LT(a->tracking_rms_m, 0.003);  // estimate vs truth, latency compensated
    EXPECT_GT(s["vision"]["frames"].get<double>(), 0.9 * 20 * s["duration_s"].get<double>());
    // The tracker follows the platform in its window; the whole frame only when that fails.
    EXPECT_LT(s["vision"]["tracker_fallbacks"].get<double>(),
              0.02 * s["vision"]["frames"].get<double>());
    EXPECT_GT(s["vision"]["latency_ms"]["p50"].get<double>(), 30.0);  // the camera's 30 ms, at least
    EXPECT_LT(s["vision"]["latency_ms"]["p99"].get<double>(), 250.0);
    EXPECT_GT(s["valves"]["open_time_total_s"].get<double>(), 0.0);
    for (const char* png : {"errors.png", "trajectory.png", "valves.png"}) {
      EXPECT_TRUE(fs::exists(dir / (a == &fa ? "full" : "under") / png)) << png;
    }
  }
  expect_no_fire_on_stale_pose(read_telemetry(dir / "full"));
  expect_no_fire_on_stale_pose(read_telemetry(dir / "under"));
  // Underactuated hold (issue 14), measured HIL on the loaded 2-core VM: settling 9.9-13.3 s,
  // truth tail max 0.9-2.4 mm (was 25.6 s, 4.4 mm). The tail bound is the dead-band disk,
  // 2.57 mm (safe_gains.hpp), plus 0.4 mm for a busy machine.
  EXPECT_LT(ua.summary["position"]["settling_time_s"].get<double>(), 16.0);
  EXPECT_LT(ua.summary["position"]["max_error_m_tail"].get<double>(), 0.003);
  EXPECT_LT(ua.truth_tail_max_m, 0.003);
  // Underactuated: no thrust along body x, so the L and R valves (1-4) never open.
  for (int v = 0; v < 4; ++v) EXPECT_EQ(ua.summary["valves"]["open_time_s"][v].get<double>(), 0.0);
  // §3.3.3: the fully actuated law settles first. Its hold is no longer the closer one: both
  // come to rest about 1 mm out (docs/thesis-deviations.md, "Lab profile").
  EXPECT_LT(fa.summary["position"]["settling_time_s"].get<double>(),
            ua.summary["position"]["settling_time_s"].get<double>());
  RecordProperty("fa_truth_tail_max_mm", std::to_string(1e3 * fa.truth_tail_max_m));
  RecordProperty("ua_truth_tail_max_mm", std::to_string(1e3 * ua.truth_tail_max_m));
  RecordProperty("fa_tracking_rms_mm", std::to_string(1e3 * fa.tracking_rms_m));
  RecordProperty("ua_tracking_rms_mm", std::to_string(1e3 * ua.tracking_rms_m));
}

// A camera that stalls and LEDs that go dark: valves closed within one period, control resumes.
TEST(SafeSession, CameraStallAndLostLedsCloseEveryValveWithinOnePeriodAndControlResumes) {
  const ScratchDir dir("hilstation-e2e-safe");
  const fs::path out = dir / "stall";
  // Start 0.3 m out so that the valves are busy when the faults strike.
  ASSERT_EQ(run_session(session_args("safe_full", out, 14.0,
                                     {"--start", "0.3,0.2", "--board-fault", "camera:drop@3-4",
                                      "--board-fault", "led2:fail@6-7"}),
                        60s),
            0);
  const nlohmann::json s = read_summary(out);
  EXPECT_EQ(s["safe_stop"]["reason"], "completed");
  EXPECT_GT(s["valves"]["safety_hold_s"].get<double>(), 1.0);  // two ~1 s windows, minus 0.25 s
  EXPECT_GT(s["vision"]["frames_without_pose"].get<double>(), 15.0);  // the LED window
  const std::vector<Row> rows = read_telemetry(out);
  expect_no_fire_on_stale_pose(rows);
  expect_valves_closed_within_a_period(rows, read_truth(out / "truth.csv"),
                                       s["session_start_monotonic_s"].get<double>());
  // Firing again after each window.
  bool fired_after = false;
  for (const Row& r : rows) fired_after = fired_after || (r.t_s > 7.5 && r.commanded != 0);
  EXPECT_TRUE(fired_after);
}

TEST(SafeSession, SilentBoardStopsTheSessionWithEveryValveClosed) {
  const ScratchDir dir("hilstation-e2e-safe");
  const fs::path out = dir / "silent";
  EXPECT_EQ(run_session(session_args("safe_full", out, 20.0,
                                     {"--start", "0.3,0.2", "--board-fault", "board:silent@3"}),
                        60s),
            2);
  const nlohmann::json s = read_summary(out);
  EXPECT_EQ(s["safe_stop"]["reason"], "link_lost");
  EXPECT_FALSE(s["safe_stop"]["acknowledged"].get<bool>());  // a silent board cannot say so
  EXPECT_LT(s["duration_s"].get<double>(), 5.0);  // 0.5 s report timeout after 3 s
  const std::vector<TruthRow> truth = read_truth(out / "truth.csv");
  ASSERT_FALSE(truth.empty());
  EXPECT_EQ(truth.back().mask, 0.0);  // closed by the daemon's last commands and the watchdog
}

TEST(SafeSession, SigintStopsTheSessionWithEveryValveClosedAndAcknowledged) {
  const ScratchDir dir("hilstation-e2e-safe");
  const fs::path out = dir / "sigint";
  DaemonProcess daemon(session_args("safe_full", out, 60.0, {"--start", "0.3,0.2"}));
  ASSERT_TRUE(wait_for_telemetry(out, 3.0, 30s));
  daemon.signal(SIGINT);
  EXPECT_EQ(daemon.wait(20s), 130);
  const nlohmann::json s = read_summary(out);
  EXPECT_EQ(s["safe_stop"]["reason"], "signal");
  EXPECT_TRUE(s["safe_stop"]["acknowledged"].get<bool>());
  hilstation::test::expect_phase_timing(s["loop"]);
  const std::vector<TruthRow> truth = read_truth(out / "truth.csv");
  ASSERT_FALSE(truth.empty());
  EXPECT_EQ(truth.back().mask, 0.0);
}

// `hilstation simulate`: the same cycle with the valve board, the platform and the camera in
// process on a manual clock; the fully actuated law reaches the band the HIL run must.
TEST(SafeSimulate, FullyActuatedAcquiresTheTargetOfflineThroughTheSameCycle) {
  const ScratchDir dir("hilstation-e2e-safe");
  const fs::path out = dir / "simulate";
  ASSERT_EQ(run_session({"simulate", config("safe_full"), "--quiet", "--out", out.string(),
                         "--duration", "20"},
                        120s),
            0);
  const nlohmann::json s = read_summary(out);
  EXPECT_EQ(s["mode"], "simulate");
  EXPECT_EQ(s["safe_stop"]["reason"], "completed");
  EXPECT_TRUE(s["safe_stop"]["acknowledged"].get<bool>());
  ASSERT_FALSE(s["position"]["settling_time_s"].is_null()) << s.dump(2);
  EXPECT_LT(s["position"]["max_error_m_tail"].get<double>(), 0.02);
  EXPECT_EQ(s["loop"]["cycles"].get<int>(), 200);  // 20 s at 10 Hz
  EXPECT_EQ(s["vision"]["tracker_fallbacks"].get<int>(), 0);  // lock-step: every window holds
  hilstation::test::expect_phase_timing(s["loop"]);
}

TEST(SafeSession, ACameraThatWillNotOpenStopsTheStartBeforeTheBoardIsArmed) {
  const ScratchDir dir("hilstation-e2e-safe");
  const fs::path file = write_session_file(dir.path(), "no_camera",
                                           "[session]\nkind = \"safe\"\n[camera]\nsource = \"" +
                                               (dir / "no_such_camera.avi").string() + "\"\n");
  EXPECT_EQ(run_session({"run", file.string(), "--quiet", "--out", (dir / "run").string()}, 30s), 1);
  std::ifstream log(dir / "run" / "emulator.log");
  const std::string text{std::istreambuf_iterator<char>(log), std::istreambuf_iterator<char>()};
  EXPECT_EQ(text.find("board armed"), std::string::npos) << text;
}

TEST(SafeSession, HostFaultsOutsideTheSafeSetAreRefusedBeforeAnythingStarts) {
  const ScratchDir dir("hilstation-e2e-safe");
  EXPECT_EQ(run_session(session_args("safe_full", dir / "bad", 5.0, {"--fault", "wheel1:fail@1"}), 30s), 1);
  EXPECT_FALSE(fs::exists(dir / "bad" / "summary.json"));
}

}  // namespace
}  // namespace hilstation::test
