#pragma once
// Synthetic overhead-camera frames of the SAFE platform's LEDs at a known pose: the test
// pattern for the tracker, the emulator's camera and the tracker bench. Deterministic for a seed.

#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "vision/led_marker.hpp"
#include "vision/table_calibration.hpp"

namespace hilstation::vision {

struct SyntheticScene {
  cv::Size size{1280, 960};
  double led_diameter_px = 8.0;     // full width at the saturation level, 4 to 20 px
  double led_peak_DN = 600.0;       // Gaussian peak before the 8-bit clip (> 255: saturated core)
  double background_DN = 40.0;      // level at the image centre
  double gradient_DN = 30.0;        // added from the left edge (0) to the right edge
  double vignetting = 0.3;          // fraction lost at the corners, quadratic in radius
  double noise_sigma_DN = 0.0;      // Gaussian sensor noise
  double blur_length_px = 0.0;      // motion blur: a line of this length ...
  double blur_angle_rad = 0.0;      // ... at this angle from image +u
  double gain = 1.0;                // exposure x gain on the whole signal before the clip
  std::optional<cv::Point2d> reflection_table_m;  // a spurious blob at this table point
  double reflection_diameter_px = 8.0;
  std::optional<std::size_t> missing_led;         // index of an LED that is off
  std::uint64_t seed = 1;
};

// Renders frame after frame, keeping what does not change between them: the background
// (gradient and vignetting) for the last size and levels, and the float and noise buffers.
// The blur is applied to the blobs only (the background is smooth: a line kernel moves it by
// less than 0.01 DN), so a frame costs the noise and one pass over the image.
class LedRenderer {
 public:
  // Renders a CV_8UC1 frame of scene.size into `frame` (reallocated only when the size
  // changes). Throws std::invalid_argument for a diameter outside 4-20 px or a non-positive size.
  void render(const TableCalibration& calibration, const LedMarker& marker,
              const PlanarPose& pose, const SyntheticScene& scene, cv::Mat& frame);

 private:
  struct BackgroundKey {
    cv::Size size;
    double background_DN = 0.0, gradient_DN = 0.0, vignetting = 0.0;
    bool operator==(const BackgroundKey&) const = default;
  };
  void add_blob(cv::Point2d centre_px, double diameter_px, const SyntheticScene& scene);

  std::optional<BackgroundKey> background_key_;
  cv::Mat background_;  // CV_32F
  cv::Mat canvas_;      // CV_32F
  cv::Mat noise_;       // CV_32F
  cv::Mat patch_;       // CV_32F, one blob before its blur
  cv::Mat blur_kernel_;
};

// One frame with a fresh LedRenderer (tests and one-off frames; a stream reuses a renderer).
void render_leds(const TableCalibration& calibration, const LedMarker& marker,
                 const PlanarPose& pose, const SyntheticScene& scene, cv::Mat& frame);

}  // namespace hilstation::vision
