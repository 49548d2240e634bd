// End-to-end: the real `hilstation emulate safe` process, started by the daemon's
// EmulatorProcess, driven over its pty with the drivers' TtyTransport, FramedLink and
// ValveBoardClient, watched through its camera with vision::FrameCapture and LedTracker, and
// judged on its --truth-csv.
// Each test is a few seconds of wall time (real radio and camera timing).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "daemon/session/emulator_process.hpp"
#include "drivers/valve_board_client.hpp"
#include "support/pty_host.hpp"
#include "support/safe_truth.hpp"
#include "support/scratch_dir.hpp"
#include "vision/frame_capture.hpp"
#include "vision/led_tracker.hpp"

namespace hilstation {
namespace {

using namespace std::chrono_literals;
using test::read_truth;
using test::TruthRow;

constexpr double kThrust_N = 0.05;
constexpr double kDryMass_kg = 12.0;  // sim::SafePlatformParams

// The daemon side of the valve board: ValveBoardClient on the pty link, as a session holds it.
class ValveHost {
 public:
  explicit ValveHost(const std::string& pty_path)
      : pty_(pty_path), client_(pty_.link(), clock_, 2, pty_.logger()) {
    pty_.start();
  }
  ValveHost(const ValveHost&) = delete;
  ValveHost& operator=(const ValveHost&) = delete;
  ~ValveHost() { close(); }  // the I/O thread calls into client_: it stops first

  drivers::ValveBoardClient& client() { return client_; }
  void close() { pty_.close(); }

 private:
  test::PtyLink pty_;
  timing::SteadyClock clock_;
  drivers::ValveBoardClient client_;
};

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The number after `pattern`'s group in the emulator's exit summary, or NaN.
double summary_number(const std::string& log, const std::string& pattern) {
  std::smatch m;
  return std::regex_search(log, m, std::regex(pattern)) ? std::stod(m[1].str()) : std::nan("");
}

cv::Mat grey_frame(vision::FrameCapture& capture) {
  vision::CapturedFrame frame;
  for (int i = 0; i < 500 && !capture.latest(frame); ++i) std::this_thread::sleep_for(10ms);
  cv::Mat grey;
  if (!frame.image.empty()) cv::cvtColor(frame.image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

daemon::EmulatorProcess start_safe(const test::ScratchDir& dir, std::vector<std::string> args) {
  args.insert(args.begin(), {"emulate", "safe"});
  return daemon::EmulatorProcess(HILSTATION_BINARY, args, dir.path() / "emulator.log", 10s);
}

TEST(SafeEmulator, CameraShowsTheStartPoseAValvePairGivesFtOverMAndTheWatchdogClosesIt) {
  const test::ScratchDir dir;
  const auto truth_csv = dir.path() / "truth.csv";
  // A quiet table (no tether, tilt or spin), so that only the valves move the platform.
  daemon::EmulatorProcess emulator = start_safe(
      dir, {"--truth-csv", truth_csv.string(), "--tether-stiffness-n-m", "0", "--tether-noise-n",
            "0", "--tilt-rad", "0", "--spin-rad-s", "0", "--watchdog-ms", "250"});
  ASSERT_FALSE(emulator.camera_url().empty());

  vision::FrameCapture capture(emulator.camera_url());
  const cv::Mat grey = grey_frame(capture);
  ASSERT_FALSE(grey.empty()) << capture.stats().reason;
  vision::LedTracker tracker(vision::nominal_safe_calibration(), vision::default_led_marker());
  const vision::TrackResult seen = tracker.track(grey);
  ASSERT_TRUE(seen.ok()) << vision::track_status_text(seen.status);
  EXPECT_NEAR(seen.pose.x_m, 0.06, 0.002);
  EXPECT_NEAR(seen.pose.y_m, -0.08, 0.002);
  EXPECT_NEAR(seen.pose.theta_rad, 0.0, 0.01);

  ValveHost host(emulator.pty_path());
  EXPECT_EQ(host.client().configure(5s).channel_count, 8);
  host.client().activate(5s);
  const auto first_command = std::chrono::steady_clock::now();
  auto last_command = first_command;
  for (int i = 0; i <= 10; ++i) {  // Lt + Lb (push +x) for 1 s, refreshed every 100 ms
    last_command = std::chrono::steady_clock::now();
    EXPECT_EQ(host.client().command(0b11), drivers::SendStatus::Ok);
    std::this_thread::sleep_for(100ms);
  }
  const auto report = host.client().latest_report();
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->value.applied_mask, 0b11);
  // No more commands: the watchdog closes the valves, and the board's 1 Hz status says so.
  bool watchdog_seen = false;
  for (int i = 0; i < 300 && !watchdog_seen; ++i) {
    std::this_thread::sleep_for(10ms);
    const auto status = host.client().latest_board_status();
    watchdog_seen = status && (status->flags & protocol::board_flag::kWatchdogActive) != 0;
  }
  EXPECT_TRUE(watchdog_seen);
  host.close();
  EXPECT_EQ(emulator.wait_for_exit(5000ms), 0);  // the host hung up
  const double commanded_s = std::chrono::duration<double>(last_command - first_command).count();

  const std::string log = read_text(dir.path() / "emulator.log");
  EXPECT_EQ(summary_number(log, R"(watchdog trips (\d+))"), 1.0) << log;
  const double open_total_s = summary_number(log, R"(\(total ([0-9.]+) s\))");
  // Each valve open from the first command to the last, plus the 250 ms watchdog.
  EXPECT_NEAR(0.5 * open_total_s, commanded_s + 0.25, 0.03) << log;

  const std::vector<TruthRow> rows = read_truth(truth_csv);
  ASSERT_GT(rows.size(), 50u);
  std::size_t first_open = rows.size();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].mask == 0) continue;
    EXPECT_EQ(rows[i].mask, 3.0) << "only Lt and Lb may open, row " << i;
    first_open = std::min(first_open, i);
  }
  ASSERT_TRUE(first_open > 0 && first_open < rows.size());
  EXPECT_EQ(rows.back().mask, 0.0);  // closed by the watchdog before the host left
  const TruthRow& before = rows[first_open - 1];
  const TruthRow& after = rows.back();
  const double mass_kg = kDryMass_kg + before.gas_kg;
  const double expected_dv = kThrust_N * open_total_s / mass_kg;  // m dv = sum F t_i
  EXPECT_NEAR(after.vx_m_s - before.vx_m_s, expected_dv, 0.02 * expected_dv);
  EXPECT_NEAR(after.vy_m_s - before.vy_m_s, 0.0, 0.01 * expected_dv);
  EXPECT_GT(after.x_m, before.x_m);
  EXPECT_LT(after.gas_kg, before.gas_kg);  // the valves used air
  RecordProperty("tracked_start_error_mm",
                 std::to_string(1e3 * std::hypot(seen.pose.x_m - 0.06, seen.pose.y_m + 0.08)));
  RecordProperty("valve_open_total_s", std::to_string(open_total_s));
  RecordProperty("dv_measured_mm_s", std::to_string(1e3 * (after.vx_m_s - before.vx_m_s)));
  RecordProperty("dv_expected_mm_s", std::to_string(1e3 * expected_dv));
}

TEST(SafeEmulator, CameraDropStallsTheCaptureAndTheStreamRecovers) {
  const test::ScratchDir dir;
  daemon::EmulatorProcess emulator = start_safe(
      dir, {"--fault", "camera:drop@1-2", "--fault-clock", "start", "--duration-s", "3.5"});
  vision::FrameCapture capture(emulator.camera_url(), 300ms);
  ASSERT_FALSE(grey_frame(capture).empty()) << capture.stats().reason;
  vision::CaptureStats s = capture.stats();
  for (int i = 0; i < 300 && s.state != vision::CaptureState::stalled; ++i) {
    std::this_thread::sleep_for(10ms);
    s = capture.stats();
  }
  EXPECT_EQ(s.state, vision::CaptureState::stalled);
  EXPECT_NE(s.reason.find("no frame for"), std::string::npos) << s.reason;
  for (int i = 0; i < 300 && s.state != vision::CaptureState::running; ++i) {
    std::this_thread::sleep_for(10ms);
    s = capture.stats();
  }
  EXPECT_EQ(s.state, vision::CaptureState::running);  // frames again after 2 s
  EXPECT_EQ(emulator.wait_for_exit(5000ms), 0);
  const std::string log = read_text(dir.path() / "emulator.log");
  EXPECT_NEAR(summary_number(log, R"(sent \d+ dropped (\d+))"), 20.0, 2.0) << log;  // 20 Hz x 1 s
}

TEST(SafeEmulator, RefusesAWheelFaultNamingIt) {
  const test::ScratchDir dir;
  EXPECT_THROW(start_safe(dir, {"--fault", "wheel1:fail@1"}), std::runtime_error);
  const std::string log = read_text(dir.path() / "emulator.log");
  EXPECT_NE(log.find("wheel and thruster faults do not apply to the valve board"), std::string::npos) << log;
}

TEST(SafeEmulator, RefusesABadCalibrationFileWithItsLine) {
  const test::ScratchDir dir;
  const auto calib = dir.path() / "calib.toml";
  std::ofstream(calib) << "# camera\nhomography = [[1, 0], [0, 1]]\n";
  EXPECT_THROW(start_safe(dir, {"--calib", calib.string()}), std::runtime_error);
  const std::string log = read_text(dir.path() / "emulator.log");
  EXPECT_NE(log.find(calib.string() + ":2: homography"), std::string::npos) << log;
}

}  // namespace
}  // namespace hilstation
