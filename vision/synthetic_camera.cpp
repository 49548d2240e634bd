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

// A Gaussian spot whose profile crosses 255 DN at diameter/2 from the centre when the peak is
// led_peak_DN (for a peak below 255 the diameter is the width at peak/e), drawn in its own
// window (4 sigma, plus the blur kernel's reach), blurred there, and added to the canvas.
void LedRenderer::add_blob(cv::Point2d centre_px, double diameter_px, const SyntheticScene& scene) {
  const double peak_DN = scene.led_peak_DN;
  const double level = peak_DN > 255.0 ? peak_DN / 255.0 : std::exp(1.0);
  const double sigma = 0.5 * diameter_px / std::sqrt(2.0 * std::log(level));
  const int blur_reach = blur_kernel_.empty() ? 0 : blur_kernel_.rows / 2;
  const int reach = static_cast<int>(std::ceil(4.0 * sigma)) + blur_reach;
  const cv::Rect window = cv::Rect(static_cast<int>(centre_px.x) - reach,
                                   static_cast<int>(centre_px.y) - reach, 2 * reach + 2,
                                   2 * reach + 2) &
                          cv::Rect(cv::Point(0, 0), canvas_.size());
  if (window.empty()) return;
  patch_.create(window.size(), CV_32F);
  for (int v = 0; v < window.height; ++v) {
    auto* row = patch_.ptr<float>(v);
    const double dv = window.y + v - centre_px.y;
    for (int u = 0; u < window.width; ++u) {
      const double du = window.x + u - centre_px.x;
      row[u] = static_cast<float>(peak_DN * std::exp(-(du * du + dv * dv) / (2.0 * sigma * sigma)));
    }
  }
  if (!blur_kernel_.empty()) {
    cv::filter2D(patch_, patch_, -1, blur_kernel_, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
  }
  cv::Mat target = canvas_(window);
  target += patch_;
}

void LedRenderer::render(const TableCalibration& calibration, const LedMarker& marker,
                         const PlanarPose& pose, const SyntheticScene& scene, cv::Mat& frame) {
  check_scene(scene);
  const BackgroundKey key{scene.size, scene.background_DN, scene.gradient_DN, scene.vignetting};
  if (background_key_ != key) {
    background_.create(scene.size, CV_32F);
    paint_background(scene, background_);
    background_key_ = key;
  }
  if (scene.noise_sigma_DN > 0.0) {
    noise_.create(scene.size, CV_32F);
    cv::RNG rng(scene.seed);
    rng.fill(noise_, cv::RNG::NORMAL, 0.0, scene.noise_sigma_DN);
    cv::add(background_, noise_, canvas_);
  } else {
    background_.copyTo(canvas_);
  }
  blur_kernel_ = scene.blur_length_px > 0.0
                     ? motion_kernel(scene.blur_length_px, scene.blur_angle_rad)
                     : cv::Mat();
  const auto& leds = marker.leds_body_m();
  for (std::size_t i = 0; i < leds.size(); ++i) {
    if (scene.missing_led == i) continue;
    add_blob(calibration.to_pixel(pose.apply(leds[i])), scene.led_diameter_px, scene);
  }
  if (scene.reflection_table_m) {
    add_blob(calibration.to_pixel(*scene.reflection_table_m), scene.reflection_diameter_px, scene);
  }
  canvas_.convertTo(frame, CV_8U, scene.gain);  // saturating: the 8-bit clip
}

void render_leds(const TableCalibration& calibration, const LedMarker& marker,
                 const PlanarPose& pose, const SyntheticScene& scene, cv::Mat& frame) {
  LedRenderer renderer;
  renderer.render(calibration, marker, pose, scene, frame);
}

}  // namespace hilstation::vision
