#pragma once
// SAFE platform pose from one overhead frame (thesis §3.3.1 "vision-based position
// determination"; the algorithm is not in the thesis, spec G15): background estimate, threshold,
// connected components, sub-pixel centroids, pixels -> table metres, match to the LED pattern by
// geometry, least-squares rigid fit. No exceptions and, after the first frame of a size, no
// allocation in the whole-frame search (a window's buffers follow the window's size).
//
// In a sequence of frames the steps run in a window around the LEDs predicted from the last two
// poses, and on the whole frame only without a prediction or when the window fails. A pixel's
// background and a blob's centroid do not depend on the window they were computed in, so a
// window that holds every LED whole gives the whole frame's pose.

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "timing/clock.hpp"
#include "vision/led_marker.hpp"
#include "vision/table_calibration.hpp"

namespace hilstation::vision {

enum class TrackStatus {
  ok,
  bad_frame,           // empty, not 8-bit single-channel, or smaller than a background cell
  too_few_leds,        // fewer blobs than the marker has LEDs (an LED is hidden or off)
  too_many_blobs,      // more than max_blobs candidates (glare, a lamp in view)
  no_geometric_match,  // no assignment of blobs fits the pattern within match_tolerance_m
  ambiguous,           // two assignments with different poses fit equally well
};

[[nodiscard]] std::string_view track_status_text(TrackStatus status) noexcept;

enum class TrackSearch {
  full_frame,  // no prediction: a frame on its own, the first of a sequence, or after a loss
  window,      // the window around the predicted LEDs
  fallback,    // the window failed (an LED outside it, cut by its edge, or refused): whole frame
};

struct TrackerOptions {
  int background_cell_px = 16;     // background = median of cell means (5x5 cells), upsampled
  double threshold_DN = 30.0;      // above the background estimate
  double min_area_px = 4.0;        // smaller components are noise or hot pixels
  double max_area_px = 800.0;      // larger ones are glare, not an LED
  std::size_t max_blobs = 10;      // more candidates than this -> too_many_blobs
  double match_tolerance_m = 0.01;     // largest RMS misfit of an accepted assignment
  double ambiguity_margin_m = 0.003;   // runner-up closer than this to the best -> ambiguous
  // The window holds each predicted LED with a prediction error up to window_margin_m plus what
  // an acceleration of window_accel_m_s2 adds: a velocity taken over dt and carried h ahead is
  // off by a·h·(dt + h/2). The SAFE thrusters give ~0.01 m/s² (0.1 N on 12 kg), so the margin,
  // 4 px of the nominal camera, carries the unmodelled (a push, a tether snag, timestamp
  // jitter); 1 m/s² widens the window over frames the capture dropped.
  double window_margin_m = 0.01;
  double window_accel_m_s2 = 1.0;
  // A whole-frame search labels only the cells that can hold a pixel above the threshold (the
  // same blobs and pose as labelling every pixel, in a fraction of the time); false labels the
  // whole frame, the reference the tests hold it to.
  bool screen_cells = true;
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
  TrackSearch search = TrackSearch::full_frame;    // where the blobs were searched
  double elapsed_ms = 0.0;

  [[nodiscard]] bool ok() const noexcept { return status == TrackStatus::ok; }
};

class LedTracker {
 public:
  LedTracker(TableCalibration calibration, LedMarker marker, TrackerOptions options = {});

  // A frame on its own (a still image): the whole frame, no history used or kept.
  TrackResult track(const cv::Mat& frame) noexcept;
  // The next frame of a sequence, exposed at `exposure` (the time its pose is dated to): searched
  // in the window around the LEDs predicted from the last two poses to that time, and whole
  // when there is no prediction or the window fails. A frame without a pose forgets the history.
  TrackResult track(const cv::Mat& frame, timing::TimePoint exposure) noexcept;
  // Forgets the history: the next frame of the sequence is searched whole.
  void reset() noexcept;
  // The candidates of the last track() call, in the order blob_of_led refers to.
  [[nodiscard]] const std::vector<Blob>& blobs() const noexcept { return blobs_; }

 private:
  struct Sighting {
    PlanarPose pose;
    timing::TimePoint exposure;
  };

  [[nodiscard]] std::optional<cv::Rect> search_window(cv::Size frame,
                                                      timing::TimePoint exposure) const;
  void estimate_background(const cv::Mat& frame, cv::Rect region);
  void add_blobs(const cv::Mat& frame, cv::Rect region);
  [[nodiscard]] bool screen_regions(const cv::Mat& frame);
  void find_blobs(const cv::Mat& frame, cv::Rect region);
  void match(TrackResult& result);
  TrackResult search(const cv::Mat& frame, cv::Rect region);

  TableCalibration calibration_;
  LedMarker marker_;
  TrackerOptions options_;
  cv::Mat means_, medians_, cells_, background_, foreground_, mask_, labels_, stats_, centroids_;
  cv::Mat row_maxima_, cell_maxima_, floor_, candidates_;
  std::vector<cv::Rect> regions_;
  std::vector<Blob> blobs_;
  std::vector<cv::Point2d> candidate_table_m_;
  std::optional<Sighting> previous_, latest_;
};

}  // namespace hilstation::vision
