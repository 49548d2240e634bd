#include "vision/synthetic_camera.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace hilstation::vision {

namespace {

void check_scene(const SyntheticScene& scene) {
  if (scene.size.width <= 0 || scene.size.height <= 0) {
    throw std::invalid_argument("the frame size must be positive");
  }
  for (const double d : {scene.led_diameter_px, scene.reflection_diameter_px}) {
    if (!(d >= 4.0 && d <= 20.0)) {
      throw std::invalid_argument("blob diameters must be 4 to 20 px");
    }
  }
}

// Gradient plus vignetting, as floats.
void paint_background(const SyntheticScene& scene, cv::Mat& canvas) {
  const double cx = 0.5 * (scene.size.width - 1), cy = 0.5 * (scene.size.height - 1);
  const double corner2 = cx * cx + cy * cy;
  for (int v = 0; v < canvas.rows; ++v) {
    auto* row = canvas.ptr<float>(v);
    for (int u = 0; u < canvas.cols; ++u) {
      const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / corner2;
      const double level = scene.background_DN + scene.gradient_DN * (u / (2.0 * cx) - 0.5);
      row[u] = static_cast<float>(level * (1.0 - scene.vignetting * r2));
    }
  }
}

// A Gaussian spot whose profile crosses 255 DN at diameter/2 from the centre when the peak is
// led_peak_DN (for a peak below 255 the diameter is the width at peak/e).
void add_blob(cv::Point2d centre_px, double diameter_px, double peak_DN, cv::Mat& canvas) {
  const double level = peak_DN > 255.0 ? peak_DN / 255.0 : std::exp(1.0);
  const double sigma = 0.5 * diameter_px / std::sqrt(2.0 * std::log(level));
  const int reach = static_cast<int>(std::ceil(4.0 * sigma));
  const int u0 = std::max(0, static_cast<int>(centre_px.x) - reach);
  const int u1 = std::min(canvas.cols - 1, static_cast<int>(centre_px.x) + reach + 1);
  const int v0 = std::max(0, static_cast<int>(centre_px.y) - reach);
  const int v1 = std::min(canvas.rows - 1, static_cast<int>(centre_px.y) + reach + 1);
  for (int v = v0; v <= v1; ++v) {
    auto* row = canvas.ptr<float>(v);
    for (int u = u0; u <= u1; ++u) {
      const double r2 = (u - centre_px.x) * (u - centre_px.x) + (v - centre_px.y) * (v - centre_px.y);
      row[u] += static_cast<float>(peak_DN * std::exp(-r2 / (2.0 * sigma * sigma)));
    }
  }
}

// A normalised line kernel centred on its middle, so that blur moves no centroid.
cv::Mat motion_kernel(double length_px, double angle_rad) {
  const int half = static_cast<int>(std::ceil(0.5 * length_px));
  cv::Mat kernel = cv::Mat::zeros(2 * half + 1, 2 * half + 1, CV_32F);
  const cv::Point2d c(half, half), d(std::cos(angle_rad), std::sin(angle_rad));
  const int steps = 8 * (2 * half + 1);
  for (int i = 0; i <= steps; ++i) {
    const cv::Point2d p = c + d * (length_px * (static_cast<double>(i) / steps - 0.5));
    kernel.at<float>(static_cast<int>(std::lround(p.y)), static_cast<int>(std::lround(p.x))) += 1.0f;
  }
  return kernel / cv::sum(kernel)[0];
}

}  // namespace

void render_leds(const TableCalibration& calibration, const LedMarker& marker,
                 const PlanarPose& pose, const SyntheticScene& scene, cv::Mat& frame) {
  check_scene(scene);
  cv::Mat canvas(scene.size, CV_32F);
  paint_background(scene, canvas);
  const auto& leds = marker.leds_body_m();
  for (std::size_t i = 0; i < leds.size(); ++i) {
    if (scene.missing_led == i) continue;
    add_blob(calibration.to_pixel(pose.apply(leds[i])), scene.led_diameter_px, scene.led_peak_DN,
             canvas);
  }
  if (scene.reflection_table_m) {
    add_blob(calibration.to_pixel(*scene.reflection_table_m), scene.reflection_diameter_px,
             scene.led_peak_DN, canvas);
  }
  if (scene.blur_length_px > 0.0) {
    cv::filter2D(canvas, canvas, -1, motion_kernel(scene.blur_length_px, scene.blur_angle_rad),
                 cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  }
  if (scene.noise_sigma_DN > 0.0) {
    cv::Mat noise(scene.size, CV_32F);
    cv::RNG rng(scene.seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, scene.noise_sigma_DN);
    canvas += noise;
  }
  canvas.convertTo(frame, CV_8U, scene.gain);  // saturating: the 8-bit clip
}

}  // namespace hilstation::vision
