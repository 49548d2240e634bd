#include "vision/led_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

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

// A component's box padded so that the blob's faint rim counts too, clipped to the frame; frame
// coordinates (the component's stats are the region's).
cv::Rect centroid_box(const int* stats, cv::Point region_origin, cv::Size frame) noexcept {
  const cv::Rect box(stats[cv::CC_STAT_LEFT] + region_origin.x - kCentroidPad_px,
                     stats[cv::CC_STAT_TOP] + region_origin.y - kCentroidPad_px,
                     stats[cv::CC_STAT_WIDTH] + 2 * kCentroidPad_px,
                     stats[cv::CC_STAT_HEIGHT] + 2 * kCentroidPad_px);
  return box & cv::Rect(cv::Point(0, 0), frame);
}

// Intensity-weighted centroid of the background-subtracted image (of the region at
// region_origin) over a box in frame coordinates. Summed in frame coordinates, so that every
// region holding the box gives the same bits.
cv::Point2d weighted_centroid(const cv::Mat& foreground, cv::Point region_origin,
                              cv::Rect box) noexcept {
  double sum = 0.0, sum_u = 0.0, sum_v = 0.0;
  for (int v = box.y; v < box.y + box.height; ++v) {
    const auto* row = foreground.ptr<std::uint8_t>(v - region_origin.y);
    for (int u = box.x; u < box.x + box.width; ++u) {
      const std::uint8_t value = row[u - region_origin.x];
      sum += value;
      sum_u += static_cast<double>(value) * u;
      sum_v += static_cast<double>(value) * v;
    }
  }
  return {sum_u / sum, sum_v / sum};  // sum > 0: the component's pixels are above threshold
}

bool usable(const cv::Mat& frame, int cell_px) noexcept {
  return frame.type() == CV_8UC1 && frame.cols >= cell_px && frame.rows >= cell_px;
}

template <class Search>
TrackResult timed(const cv::Mat& frame, int cell_px, Search&& search) noexcept {
  const auto start = std::chrono::steady_clock::now();
  TrackResult result;
  if (usable(frame, cell_px)) result = search();
  result.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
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
  options_.background_cell_px = std::max(1, options_.background_cell_px);
  options_.max_blobs = std::min<std::size_t>(options_.max_blobs, 64);  // assignment bitmask
  blobs_.reserve(options_.max_blobs + 1);
  candidate_table_m_.reserve(options_.max_blobs + 1);
}

// Background over `region`: mean over cells, a 5x5 median over cells (LED spots are a cell or
// two, so they drop out), bilinear from the cell centres to the pixels. Only the cells the region
// needs are computed: the bilinear reads one cell beyond the region's (the grid's edge cells
// repeated outward, as clamping would), the median two beyond those (its own border repeats the
// grid's edge, so the grid's edge gives the same median in every region). With the bit-exact
// bilinear, a pixel gets the same background in every region that holds it.
void LedTracker::estimate_background(const cv::Mat& frame, cv::Rect region) {
  const int cell = options_.background_cell_px;
  const cv::Rect grid(0, 0, frame.cols / cell, frame.rows / cell);  // whole cells
  const cv::Rect taps(cv::Point(region.x / cell - 1, region.y / cell - 1),
                      cv::Point((region.br().x - 1) / cell + 2, (region.br().y - 1) / cell + 2));
  const cv::Rect inside = taps & grid;
  const cv::Rect medianed = cv::Rect(inside.x - 2, inside.y - 2, inside.width + 4,
                                     inside.height + 4) & grid;
  cv::resize(frame(cv::Rect(medianed.tl() * cell, medianed.size() * cell)), means_,
             medianed.size(), 0, 0, cv::INTER_AREA);
  cv::medianBlur(means_, medians_, 5);
  cv::copyMakeBorder(medians_(inside - medianed.tl()), cells_, inside.y - taps.y,
                     taps.br().y - inside.br().y, inside.x - taps.x, taps.br().x - inside.br().x,
                     cv::BORDER_REPLICATE);
  cv::resize(cells_, background_, cells_.size() * cell, 0, 0, cv::INTER_LINEAR_EXACT);
  cv::subtract(frame(region), background_(region - taps.tl() * cell), foreground_);  // saturating
}

// The blobs of `region` appended to blobs_ (stopping once there is one more than max_blobs).
void LedTracker::add_blobs(const cv::Mat& frame, cv::Rect region) {
  estimate_background(frame, region);
  cv::threshold(foreground_, mask_, options_.threshold_DN, 255, cv::THRESH_BINARY);
  const int count = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
  for (int label = 1; label < count; ++label) {
    const auto* s = stats_.ptr<int>(label);
    const double area = s[cv::CC_STAT_AREA];
    if (area < options_.min_area_px || area > options_.max_area_px) continue;
    // A component the region's edge cuts is not the whole frame's: not a candidate (a cut LED
    // sends the frame to the whole-frame search).
    const cv::Rect box = centroid_box(s, region.tl(), frame.size());
    if ((box & region) != box) continue;
    const cv::Point2d centroid = weighted_centroid(foreground_, region.tl(), box);
    blobs_.push_back({centroid, calibration_.to_table_m(centroid), area});
    if (blobs_.size() > options_.max_blobs) return;  // one over the limit is enough to refuse
  }
}

// The regions of the whole frame that can hold a pixel above the threshold, into regions_; false
// when they would cover or read so much of the frame that labelling all of it is cheaper.
//
// A pixel's background is a bilinear of the cell medians around it (estimate_background), so it
// is at least the smallest median of its cell's 3x3 neighbourhood: a cell whose brightest pixel
// does not exceed that floor by the threshold holds no blob pixel. The cells that can are grouped
// 8-connected on the cell grid and each group's box is padded by the centroid pad; boxes that
// overlap are merged. A component's pixels are all in one group's cells, so it lies whole, with
// its centroid box, in exactly one region, whose background and centroids are the whole frame's.
bool LedTracker::screen_regions(const cv::Mat& frame) {
  const int cell = options_.background_cell_px;
  const cv::Size grid(frame.cols / cell, frame.rows / cell);
  // The whole frame's medians, as estimate_background computes them over the whole grid.
  cv::resize(frame(cv::Rect(cv::Point(0, 0), grid * cell)), means_, grid, 0, 0, cv::INTER_AREA);
  cv::medianBlur(means_, medians_, 5);
  cv::erode(medians_, floor_, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  // The brightest pixel per cell; the frame's last partial row and column of cells belong to the
  // last whole cells, as their background does.
  row_maxima_.create(grid.height, frame.cols, CV_8UC1);
  for (int r = 0; r < grid.height; ++r) {
    const int end = r == grid.height - 1 ? frame.rows : (r + 1) * cell;
    cv::Mat into = row_maxima_.row(r);
    frame.row(r * cell).copyTo(into);
    for (int v = r * cell + 1; v < end; ++v) cv::max(into, frame.row(v), into);
  }
  candidates_.create(grid, CV_8UC1);
  std::size_t candidate_cells = 0;
  for (int r = 0; r < grid.height; ++r) {
    const std::uint8_t* maxima = row_maxima_.ptr<std::uint8_t>(r);
    const std::uint8_t* floor = floor_.ptr<std::uint8_t>(r);
    std::uint8_t* candidate = candidates_.ptr<std::uint8_t>(r);
    for (int c = 0; c < grid.width; ++c) {
      const int end = c == grid.width - 1 ? frame.cols : (c + 1) * cell;
      const std::uint8_t brightest = *std::max_element(maxima + c * cell, maxima + end);
      candidate[c] = brightest - floor[c] > options_.threshold_DN ? 255 : 0;
      candidate_cells += candidate[c] != 0;
    }
  }
  if (8 * candidate_cells > static_cast<std::size_t>(grid.area())) return false;
  const int groups = cv::connectedComponentsWithStats(candidates_, labels_, stats_, centroids_, 8,
                                                      CV_32S);
  regions_.clear();
  const cv::Rect whole(cv::Point(0, 0), frame.size());
  for (int label = 1; label < groups; ++label) {
    const auto* s = stats_.ptr<int>(label);
    const int x1 = s[cv::CC_STAT_LEFT] + s[cv::CC_STAT_WIDTH];
    const int y1 = s[cv::CC_STAT_TOP] + s[cv::CC_STAT_HEIGHT];
    const cv::Point tl(s[cv::CC_STAT_LEFT] * cell - kCentroidPad_px,
                       s[cv::CC_STAT_TOP] * cell - kCentroidPad_px);
    const cv::Point br(x1 == grid.width ? frame.cols : x1 * cell + kCentroidPad_px,
                       y1 == grid.height ? frame.rows : y1 * cell + kCentroidPad_px);
    cv::Rect region = cv::Rect(tl, br) & whole;
    // Merge with every region it overlaps, until it overlaps none.
    for (auto it = regions_.begin(); it != regions_.end();) {
      if ((*it & region).empty()) {
        ++it;
      } else {
        region |= *it;
        regions_.erase(it);
        it = regions_.begin();
      }
    }
    regions_.push_back(region);
  }
  // Each region's background reads the cells around it too (three more on each side, for the
  // median and the bilinear) and costs its own few OpenCV calls: scattered noise pixels make
  // many small regions that together cost more than the frame (8 DN noise against the 30 DN
  // threshold: docs/performance.md).
  if (regions_.size() > 2 * options_.max_blobs) return false;
  std::int64_t read_px = 0;
  for (const cv::Rect& r : regions_) {
    read_px += static_cast<std::int64_t>(r.width + 6 * cell) * (r.height + 6 * cell);
  }
  return 2 * read_px <= static_cast<std::int64_t>(frame.cols) * frame.rows;
}

void LedTracker::find_blobs(const cv::Mat& frame, cv::Rect region) {
  blobs_.clear();
  if (options_.screen_cells && region.size() == frame.size() && screen_regions(frame)) {
    for (const cv::Rect& r : regions_) {
      add_blobs(frame, r);
      if (blobs_.size() > options_.max_blobs) return;
    }
    return;
  }
  add_blobs(frame, region);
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

TrackResult LedTracker::search(const cv::Mat& frame, cv::Rect region) {
  TrackResult result;
  find_blobs(frame, region);
  result.blobs = blobs_.size();
  if (blobs_.size() < marker_.size()) {
    result.status = TrackStatus::too_few_leds;
  } else if (blobs_.size() > options_.max_blobs) {
    result.status = TrackStatus::too_many_blobs;
  } else {
    match(result);
  }
  return result;
}

// Every LED of the pose predicted at `exposure` (constant velocity and spin from the last two
// poses), each within the prediction bound of TrackerOptions and with room for the largest blob
// the area limit accepts and its centroid pad. Nothing without a prediction or when the window
// would be the whole frame.
std::optional<cv::Rect> LedTracker::search_window(cv::Size frame, timing::TimePoint exposure) const {
  if (!previous_ || !latest_) return std::nullopt;
  const double dt_s = timing::to_s(latest_->exposure - previous_->exposure);
  const double h_s = timing::to_s(exposure - latest_->exposure);
  if (!(dt_s > 0.0 && h_s > 0.0)) return std::nullopt;
  const PlanarPose& p0 = previous_->pose;
  const PlanarPose& p1 = latest_->pose;
  const double ahead = h_s / dt_s;
  const PlanarPose predicted{
      p1.x_m + ahead * (p1.x_m - p0.x_m), p1.y_m + ahead * (p1.y_m - p0.y_m),
      p1.theta_rad + ahead * std::remainder(p1.theta_rad - p0.theta_rad, 2.0 * std::numbers::pi)};
  const double bound_m =
      options_.window_margin_m + options_.window_accel_m_s2 * h_s * (dt_s + 0.5 * h_s);
  cv::Point2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const cv::Point2d& led : marker_.leds_body_m()) {
    const cv::Point2d at = predicted.apply(led);
    for (const cv::Point2d corner : {cv::Point2d(-1, -1), cv::Point2d(1, -1), cv::Point2d(1, 1),
                                     cv::Point2d(-1, 1)}) {
      const cv::Point2d px = calibration_.to_pixel(at + bound_m * corner);
      lo = {std::min(lo.x, px.x), std::min(lo.y, px.y)};
      hi = {std::max(hi.x, px.x), std::max(hi.y, px.y)};
    }
  }
  if (!(lo.x <= hi.x && lo.y <= hi.y)) return std::nullopt;  // not finite
  const double blob_px = std::sqrt(options_.max_area_px / std::numbers::pi) + kCentroidPad_px;
  const auto clamped = [](double px, int limit) {
    return static_cast<int>(std::clamp(px, 0.0, static_cast<double>(limit)));
  };
  const cv::Rect window(
      cv::Point(clamped(std::floor(lo.x - blob_px), frame.width),
                clamped(std::floor(lo.y - blob_px), frame.height)),
      cv::Point(clamped(std::ceil(hi.x + blob_px) + 1, frame.width),
                clamped(std::ceil(hi.y + blob_px) + 1, frame.height)));
  if (window.empty() || window.size() == frame) return std::nullopt;
  return window;
}

TrackResult LedTracker::track(const cv::Mat& frame) noexcept {
  return timed(frame, options_.background_cell_px,
               [&] { return search(frame, cv::Rect(cv::Point(0, 0), frame.size())); });
}

TrackResult LedTracker::track(const cv::Mat& frame, timing::TimePoint exposure) noexcept {
  TrackResult result = timed(frame, options_.background_cell_px, [&] {
    const std::optional<cv::Rect> window = search_window(frame.size(), exposure);
    TrackResult r;
    if (window) {
      r = search(frame, *window);
      r.search = TrackSearch::window;
    }
    if (!r.ok()) {
      r = search(frame, cv::Rect(cv::Point(0, 0), frame.size()));
      r.search = window ? TrackSearch::fallback : TrackSearch::full_frame;
    }
    return r;
  });
  if (result.ok()) {
    previous_ = latest_;
    latest_ = Sighting{result.pose, exposure};
  } else {
    reset();
  }
  return result;
}

void LedTracker::reset() noexcept {
  previous_.reset();
  latest_.reset();
}

}  // namespace hilstation::vision
