// LED tracker on synthetic 1280x960 frames of the nominal SAFE camera (config/safe_camera.toml)
// with random poses over the 3 m x 2 m table, sensor noise 3 DN, 3 px motion blur, gradient and
// vignetting: time per frame, and position / heading RMS error against the rendered poses as
// counters. Reports numbers; never passes or fails.
//   tracker_bench [--benchmark_min_time=2s] ...

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "vision/led_tracker.hpp"
#include "vision/synthetic_camera.hpp"

namespace {

using namespace hilstation::vision;

struct Scenes {
  std::vector<cv::Mat> frames;
  std::vector<PlanarPose> poses;
};

Scenes render_scenes(double noise_DN, double blur_px, std::size_t count) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> x(-1.35, 1.35), y(-0.85, 0.85), angle(-M_PI, M_PI);
  Scenes s;
  for (std::size_t i = 0; i < count; ++i) {
    SyntheticScene scene;
    scene.noise_sigma_DN = noise_DN;
    scene.blur_length_px = blur_px;
    scene.blur_angle_rad = angle(rng);
    scene.seed = i + 1;
    s.poses.push_back({x(rng), y(rng), angle(rng)});
    s.frames.emplace_back();
    render_leds(nominal_safe_calibration(), default_led_marker(), s.poses.back(), scene,
                s.frames.back());
  }
  return s;
}

void BM_TrackFrame(benchmark::State& state) {
  const double noise_DN = static_cast<double>(state.range(0));
  const double blur_px = static_cast<double>(state.range(1));
  const Scenes scenes = render_scenes(noise_DN, blur_px, 64);
  LedTracker tracker(nominal_safe_calibration(), default_led_marker());
  double position2 = 0.0, heading2 = 0.0, worst_ms = 0.0;
  std::size_t i = 0, tracked = 0, failed = 0;
  for (auto _ : state) {
    const TrackResult r = tracker.track(scenes.frames[i]);
    benchmark::DoNotOptimize(r);
    const PlanarPose& truth = scenes.poses[i];
    if (r.ok()) {
      position2 += std::pow(r.pose.x_m - truth.x_m, 2) + std::pow(r.pose.y_m - truth.y_m, 2);
      heading2 += std::pow(std::remainder(r.pose.theta_rad - truth.theta_rad, 2 * M_PI), 2);
      ++tracked;
    } else {
      ++failed;
    }
    worst_ms = std::max(worst_ms, r.elapsed_ms);
    i = (i + 1) % scenes.frames.size();
  }
  const double n = static_cast<double>(std::max<std::size_t>(tracked, 1));
  state.counters["position_rms_mm"] = 1e3 * std::sqrt(position2 / n);
  state.counters["heading_rms_deg"] = std::sqrt(heading2 / n) * 180.0 / M_PI;
  state.counters["worst_ms"] = worst_ms;
  state.counters["failed"] = static_cast<double>(failed);
}
BENCHMARK(BM_TrackFrame)->ArgNames({"noise_DN", "blur_px"})->Args({0, 0})->Args({3, 3})->Args({8, 6})
    ->Unit(benchmark::kMillisecond);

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
