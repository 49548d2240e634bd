// LED tracker on synthetic 1280x960 frames of the nominal SAFE camera (config/safe_camera.toml)
// with sensor noise, motion blur, gradient and vignetting, fed as a 20 Hz sequence with exposure
// times: BM_TrackSequence follows a platform gliding at up to 0.1 m/s and spinning at 0.1 to
// 0.94 rad/s (the window path); BM_TrackFrame jumps to a random pose over the 3 m x 2 m table
// every frame, so the prediction always misses: the whole frame, after a failed window where
// the prediction lands inside the frame (fallbacks, the slowest path), with the whole-frame search
// screened by cells (screen = 1, the default) or labelling every pixel (0). Time per frame (median
// and worst, wall and process CPU, which counts OpenCV's worker threads; worst of the window
// path alone), which search ran, and position / heading RMS error against the rendered poses
// as counters. Reports numbers; never passes or fails.
//   tracker_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true] ...

#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "vision/led_tracker.hpp"
#include "vision/synthetic_camera.hpp"

namespace {

using namespace hilstation::vision;
using hilstation::timing::from_s;
using hilstation::timing::TimePoint;

constexpr double kFramePeriod_s = 0.05;  // the SAFE camera's 20 Hz

struct Scenes {
  std::vector<cv::Mat> frames;
  std::vector<PlanarPose> poses;
};

Scenes render_scenes(double noise_DN, double blur_px, const std::vector<PlanarPose>& poses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  LedRenderer renderer;
  Scenes s{.frames = std::vector<cv::Mat>(poses.size()), .poses = poses};
  for (std::size_t i = 0; i < poses.size(); ++i) {
    SyntheticScene scene;
    scene.noise_sigma_DN = noise_DN;
    scene.blur_length_px = blur_px;
    scene.blur_angle_rad = angle(rng);
    scene.seed = i + 1;
    renderer.render(nominal_safe_calibration(), default_led_marker(), poses[i], scene, s.frames[i]);
  }
  return s;
}

constexpr std::size_t kRandomFrames = 64;
std::vector<PlanarPose> random_poses(std::size_t count) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> x(-1.35, 1.35), y(-0.85, 0.85), angle(-M_PI, M_PI);
  std::vector<PlanarPose> poses;
  for (std::size_t i = 0; i < count; ++i) poses.push_back({x(rng), y(rng), angle(rng)});
  return poses;
}

// A closed 12 s figure of eight at 20 Hz, so that the sequence repeats without a jump: speed up
// to 0.1 m/s (0.15 m and 0.06 m amplitudes), one turn per lap plus a wobble.
constexpr std::size_t kLapFrames = 240;
std::vector<PlanarPose> gliding_poses() {
  std::vector<PlanarPose> poses;
  for (std::size_t i = 0; i < kLapFrames; ++i) {
    const double phase = 2.0 * std::numbers::pi * static_cast<double>(i) / kLapFrames;
    poses.push_back({-0.3 + 0.15 * std::sin(phase), 0.2 + 0.06 * std::sin(2.0 * phase),
                     phase + 0.4 * std::sin(2.0 * phase)});
  }
  return poses;
}

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Tracks the scenes in order, over and over, as a sequence at the camera rate.
void track_sequence(benchmark::State& state, const Scenes& scenes, TrackerOptions options = {}) {
  LedTracker tracker(nominal_safe_calibration(), default_led_marker(), options);
  tracker.track(scenes.frames.back());  // the first frame of a size allocates the buffers
  std::vector<double> wall_ms, cpu_ms;
  double position2 = 0.0, heading2 = 0.0, window_worst_ms = 0.0;
  std::size_t i = 0, frame = 0, tracked = 0, failed = 0, windows = 0, fallbacks = 0;
  for (auto _ : state) {
    const double cpu_start_ms = process_cpu_ms();
    const TrackResult r = tracker.track(
        scenes.frames[i], TimePoint{from_s(kFramePeriod_s * static_cast<double>(frame))});
    cpu_ms.push_back(process_cpu_ms() - cpu_start_ms);
    wall_ms.push_back(r.elapsed_ms);
    benchmark::DoNotOptimize(r);
    const PlanarPose& truth = scenes.poses[i];
    if (r.ok()) {
      position2 += std::pow(r.pose.x_m - truth.x_m, 2) + std::pow(r.pose.y_m - truth.y_m, 2);
      heading2 += std::pow(std::remainder(r.pose.theta_rad - truth.theta_rad, 2 * M_PI), 2);
      ++tracked;
    } else {
      ++failed;
    }
    if (r.search == TrackSearch::window) {
      ++windows;
      window_worst_ms = std::max(window_worst_ms, r.elapsed_ms);
    }
    fallbacks += r.search == TrackSearch::fallback;
    i = (i + 1) % scenes.frames.size();
    ++frame;
  }
  const double n = static_cast<double>(std::max<std::size_t>(tracked, 1));
  state.counters["position_rms_mm"] = 1e3 * std::sqrt(position2 / n);
  state.counters["heading_rms_deg"] = std::sqrt(heading2 / n) * 180.0 / M_PI;
  state.counters["median_ms"] = median(wall_ms);
  state.counters["worst_ms"] = *std::max_element(wall_ms.begin(), wall_ms.end());
  state.counters["cpu_median_ms"] = median(cpu_ms);
  state.counters["cpu_worst_ms"] = *std::max_element(cpu_ms.begin(), cpu_ms.end());
  // The worst frame above is one of the sequence's first two, searched whole; this one is the
  // window path's own.
  state.counters["window_worst_ms"] = window_worst_ms;
  state.counters["frames"] = static_cast<double>(frame);
  state.counters["windows"] = static_cast<double>(windows);
  state.counters["fallbacks"] = static_cast<double>(fallbacks);
  state.counters["failed"] = static_cast<double>(failed);
}

void BM_TrackSequence(benchmark::State& state) {
  track_sequence(state, render_scenes(3.0, 3.0, gliding_poses()));
}
// Whole passes over the scenes, so that every run and repetition averages its errors over the
// same frames and the before/after accuracy compares like with like.
BENCHMARK(BM_TrackSequence)->Iterations(4 * kLapFrames)->Unit(benchmark::kMillisecond);

void BM_TrackFrame(benchmark::State& state) {
  const double noise_DN = static_cast<double>(state.range(0));
  const double blur_px = static_cast<double>(state.range(1));
  TrackerOptions options;
  options.screen_cells = state.range(2) != 0;
  track_sequence(state, render_scenes(noise_DN, blur_px, random_poses(kRandomFrames)), options);
}
BENCHMARK(BM_TrackFrame)->ArgNames({"noise_DN", "blur_px", "screen"})
    ->Args({0, 0, 1})->Args({3, 3, 1})->Args({8, 6, 1})->Args({0, 0, 0})->Args({3, 3, 0})
    ->Args({8, 6, 0})->Iterations(4 * kRandomFrames)->Unit(benchmark::kMillisecond);

void BM_RenderFrame(benchmark::State& state) {
  SyntheticScene scene;
  scene.noise_sigma_DN = 3.0;
  scene.blur_length_px = 3.0;
  const TableCalibration calibration = nominal_safe_calibration();
  LedRenderer renderer;  // as the emulator's camera: one renderer, fresh noise every frame
  cv::Mat frame;
  for (auto _ : state) {
    ++scene.seed;
    renderer.render(calibration, default_led_marker(), {0.3, 0.2, 1.0}, scene, frame);
    benchmark::DoNotOptimize(frame.data);
  }
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
