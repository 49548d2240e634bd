#pragma once
// The LED pattern on top of the SAFE platform (thesis §3.3: "LEDs on top of the platform for
// vision tracking"; count and geometry are not given, spec G15). Positions are in the platform
// body frame, metres, origin at the point whose table position the tracker reports.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace hilstation::vision {

// A planar pose of the platform in the table frame: body origin at (x_m, y_m), body +x at
// theta_rad from table +X (counter-clockwise).
struct PlanarPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;

  [[nodiscard]] cv::Point2d apply(cv::Point2d body_m) const;  // body point -> table point
};

inline constexpr std::size_t kMinLeds = 3;
inline constexpr std::size_t kMaxLeds = 6;
// Any two LEDs at least this far apart (two blobs must not merge in the image).
inline constexpr double kMinLedSpacing_m = 0.02;
// A relabelling of the LEDs that a rotation maps onto the pattern with less RMS misfit than
// this would make the heading ambiguous at the tracker's tolerance.
inline constexpr double kMinSymmetryMisfit_m = 0.01;

class LedMarker {
 public:
  // Throws std::invalid_argument with the reason when marker_problem() finds one.
  explicit LedMarker(std::vector<cv::Point2d> leds_body_m);

  [[nodiscard]] const std::vector<cv::Point2d>& leds_body_m() const noexcept { return leds_; }
  [[nodiscard]] std::size_t size() const noexcept { return leds_.size(); }

 private:
  std::vector<cv::Point2d> leds_;
};

// Three LEDs, apex on +x: (0.10, 0), (-0.06, 0.05), (-0.06, -0.05) m. Isosceles, so the apex is
// unique and the heading unambiguous over the full turn.
[[nodiscard]] LedMarker default_led_marker();

// Why a set of LED positions cannot be tracked unambiguously, or nothing: fewer than 3 or more
// than 6 LEDs, two closer than 2 cm, all on one line, or a rotation symmetry.
[[nodiscard]] std::optional<std::string> marker_problem(const std::vector<cv::Point2d>& leds_body_m);

}  // namespace hilstation::vision
