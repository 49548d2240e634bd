#include "vision/led_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vision/rigid_fit.hpp"

namespace hilstation::vision {

namespace {

constexpr int kCentroidPad_px = 2;  // the centroid window reaches past the thresholded blob

// Depth-first search over injective LED -> blob assignments, pruned by the inter-LED distances
// (a rigid motion keeps every distance, so one pair off by more than prune_m ends a branch),
// keeping the best and the runner-up by rigid-fit misfit.
class AssignmentSearch {
 public:
  AssignmentSearch(const std::vector<cv::Point2d>& leds, const std::vector<cv::Point2d>& blobs,
                   double prune_m)
      : leds_(leds), blobs_(blobs), prune_m_(prune_m) {}

  void run() noexcept { extend(0, 0); }

  RigidFit best{{}, INFINITY};
  RigidFit runner_up{{}, INFINITY};
  std::array<std::size_t, kMaxLeds> best_assignment{};

 private:
  void extend(std::size_t led, std::uint64_t used) noexcept {
    if (led == leds_.size()) {
      score();
      return;
    }
    for (std::size_t b = 0; b < blobs_.size(); ++b) {
      if ((used >> b & 1U) != 0 || !distances_agree(led, b)) continue;
      assignment_[led] = b;
      extend(led + 1, used | std::uint64_t{1} << b);
    }
  }

  [[nodiscard]] bool distances_agree(std::size_t led, std::size_t blob) const noexcept {
    for (std::size_t j = 0; j < led; ++j) {
      const double expected = cv::norm(leds_[led] - leds_[j]);
      const double seen = cv::norm(blobs_[blob] - blobs_[assignment_[j]]);
      if (std::abs(seen - expected) > prune_m_) return false;
    }
    return true;
  }

  void score() noexcept {
    const RigidFit fit =
        fit_rigid(leds_, blobs_, std::span<const std::size_t>(assignment_.data(), leds_.size()));
    if (fit.rms_residual_m < best.rms_residual_m) {
      runner_up = best;
      best = fit;
      best_assignment = assignment_;
    } else if (fit.rms_residual_m < runner_up.rms_residual_m) {
      runner_up = fit;
    }
  }

  const std::vector<cv::Point2d>& leds_;
  const std::vector<cv::Point2d>& blobs_;
  double prune_m_;
  std::array<std::size_t, kMaxLeds> assignment_{};
};

// Intensity-weighted centroid of the background-subtracted image over a component's box,
// padded so that the blob's faint rim counts too.
cv::Point2d weighted_centroid(const cv::Mat& foreground, const int* box) noexcept {
  const int u0 = std::max(0, box[cv::CC_STAT_LEFT] - kCentroidPad_px);
  const int v0 = std::max(0, box[cv::CC_STAT_TOP] - kCentroidPad_px);
  const int u1 = std::min(foreground.cols, box[cv::CC_STAT_LEFT] + box[cv::CC_STAT_WIDTH] + kCentroidPad_px);
  const int v1 = std::min(foreground.rows, box[cv::CC_STAT_TOP] + box[cv::CC_STAT_HEIGHT] + kCentroidPad_px);
  double sum = 0.0, sum_u = 0.0, sum_v = 0.0;
  for (int v = v0; v < v1; ++v) {
    const auto* row = foreground.ptr<std::uint8_t>(v);
    for (int u = u0; u < u1; ++u) {
      sum += row[u];
      sum_u += static_cast<double>(row[u]) * u;
      sum_v += static_cast<double>(row[u]) * v;
    }
  }
  return {sum_u / sum, sum_v / sum};  // sum > 0: the component's pixels are above threshold
}

}  // namespace

std::string_view track_status_text(TrackStatus status) noexcept {
  switch (status) {
    case TrackStatus::ok: return "ok";
    case TrackStatus::bad_frame: return "bad_frame";
    case TrackStatus::too_few_leds: return "too_few_leds";
    case TrackStatus::too_many_blobs: return "too_many_blobs";
    case TrackStatus::no_geometric_match: return "no_geometric_match";
    case TrackStatus::ambiguous: return "ambiguous";
  }
  return "unknown";
}

LedTracker::LedTracker(TableCalibration calibration, LedMarker marker, TrackerOptions options)
    : calibration_(std::move(calibration)), marker_(std::move(marker)), options_(options) {
  options_.max_blobs = std::min<std::size_t>(options_.max_blobs, 64);  // assignment bitmask
  blobs_.reserve(options_.max_blobs + 1);
  candidate_table_m_.reserve(options_.max_blobs + 1);
}

// Mean over cells, a 5x5 median over cells (LED spots are a cell or two, so they drop out),
// bilinear back to full size.
void LedTracker::estimate_background(const cv::Mat& frame) {
  const int cell = std::max(1, options_.background_cell_px);
  const cv::Size small_size(std::max(1, frame.cols / cell), std::max(1, frame.rows / cell));
  cv::resize(frame, small_, small_size, 0, 0, cv::INTER_AREA);
  cv::medianBlur(small_, small_median_, 5);
  cv::resize(small_median_, background_, frame.size(), 0, 0, cv::INTER_LINEAR);
  cv::subtract(frame, background_, foreground_);  // saturating: below background is 0
}

void LedTracker::find_blobs(const cv::Mat& frame) {
  estimate_background(frame);
  cv::threshold(foreground_, mask_, options_.threshold_DN, 255, cv::THRESH_BINARY);
  const int count = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
  blobs_.clear();
  for (int label = 1; label < count; ++label) {
    const auto* s = stats_.ptr<int>(label);
    const double area = s[cv::CC_STAT_AREA];
    if (area < options_.min_area_px || area > options_.max_area_px) continue;
    const cv::Point2d centroid = weighted_centroid(foreground_, s);
    blobs_.push_back({centroid, calibration_.to_table_m(centroid), area});
    if (blobs_.size() > options_.max_blobs) return;  // one over the limit is enough to refuse
  }
}

void LedTracker::match(TrackResult& result) {
  candidate_table_m_.clear();
  for (const Blob& b : blobs_) candidate_table_m_.push_back(b.table_m);
  AssignmentSearch search(marker_.leds_body_m(), candidate_table_m_,
                          4.0 * options_.match_tolerance_m);
  search.run();
  if (!(search.best.rms_residual_m <= options_.match_tolerance_m)) {
    result.status = TrackStatus::no_geometric_match;
    return;
  }
  result.residual_m = search.best.rms_residual_m;
  if (search.runner_up.rms_residual_m <= options_.match_tolerance_m &&
      search.runner_up.rms_residual_m - search.best.rms_residual_m < options_.ambiguity_margin_m) {
    result.status = TrackStatus::ambiguous;
    return;
  }
  result.status = TrackStatus::ok;
  result.pose = search.best.pose;
  result.leds = marker_.size();
  result.blob_of_led = search.best_assignment;
}

TrackResult LedTracker::track(const cv::Mat& frame) noexcept {
  const auto start = std::chrono::steady_clock::now();
  TrackResult result;
  if (frame.empty() || frame.type() != CV_8UC1) {
    result.status = TrackStatus::bad_frame;
  } else {
    find_blobs(frame);
    result.blobs = blobs_.size();
    if (blobs_.size() < marker_.size()) {
      result.status = TrackStatus::too_few_leds;
    } else if (blobs_.size() > options_.max_blobs) {
      result.status = TrackStatus::too_many_blobs;
    } else {
      match(result);
    }
  }
  result.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace hilstation::vision
