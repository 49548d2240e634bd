#pragma once
// SAFE platform pose from one overhead frame (thesis §3.3.1 "vision-based position
// determination"; the algorithm is not in the thesis, spec G15): background estimate, threshold,
// connected components, sub-pixel centroids, pixels -> table metres, match to the LED pattern by
// geometry, least-squares rigid fit. No exceptions and, after the first frame of a size, no
// allocation on the hot path.

#include <array>
#include <cstddef>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/led_marker.hpp"
#include "vision/table_calibration.hpp"

namespace hilstation::vision {

enum class TrackStatus {
  ok,
  bad_frame,           // empty or not 8-bit single-channel
  too_few_leds,        // fewer blobs than the marker has LEDs (an LED is hidden or off)
  too_many_blobs,      // more than max_blobs candidates (glare, a lamp in view)
  no_geometric_match,  // no assignment of blobs fits the pattern within match_tolerance_m
  ambiguous,           // two assignments with different poses fit equally well
};

[[nodiscard]] std::string_view track_status_text(TrackStatus status) noexcept;

struct TrackerOptions {
  int background_cell_px = 16;     // background = median of cell means (5x5 cells), upsampled
  double threshold_DN = 30.0;      // above the background estimate
  double min_area_px = 4.0;        // smaller components are noise or hot pixels
  double max_area_px = 800.0;      // larger ones are glare, not an LED
  std::size_t max_blobs = 10;      // more candidates than this -> too_many_blobs
  double match_tolerance_m = 0.01;     // largest RMS misfit of an accepted assignment
  double ambiguity_margin_m = 0.003;   // runner-up closer than this to the best -> ambiguous
};

struct Blob {
  cv::Point2d centroid_px;
  cv::Point2d table_m;
  double area_px = 0.0;
};

struct TrackResult {
  TrackStatus status = TrackStatus::bad_frame;
  PlanarPose pose;                 // valid only when status == ok
  double residual_m = 0.0;         // RMS misfit of the accepted assignment
  std::size_t blobs = 0;           // candidates after the area limits
  std::size_t leds = 0;            // blobs matched to LEDs (the marker size when ok)
  std::array<std::size_t, kMaxLeds> blob_of_led{};  // blob index per LED when ok
  double elapsed_ms = 0.0;

  [[nodiscard]] bool ok() const noexcept { return status == TrackStatus::ok; }
};

class LedTracker {
 public:
  LedTracker(TableCalibration calibration, LedMarker marker, TrackerOptions options = {});

  TrackResult track(const cv::Mat& frame) noexcept;
  // The candidates of the last track() call, in the order blob_of_led refers to.
  [[nodiscard]] const std::vector<Blob>& blobs() const noexcept { return blobs_; }

 private:
  void estimate_background(const cv::Mat& frame);
  void find_blobs(const cv::Mat& frame);
  void match(TrackResult& result);

  TableCalibration calibration_;
  LedMarker marker_;
  TrackerOptions options_;
  cv::Mat small_, small_median_, background_, foreground_, mask_, labels_, stats_, centroids_;
  std::vector<Blob> blobs_;
  std::vector<cv::Point2d> candidate_table_m_;
};

}  // namespace hilstation::vision
