// `hilstation track`: the SAFE LED tracker on recorded images or videos, one JSON line per frame
// (docs/vision.md).

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "daemon/cli/commands.hpp"
#include "daemon/config/vision_config.hpp"
#include "vision/frame_capture.hpp"
#include "vision/led_tracker.hpp"

namespace hilstation::daemon {

namespace {

struct TrackOptions {
  std::string calibration;
  std::string marker;
  std::vector<std::string> inputs;
};

void print_result(std::uint64_t frame, const std::string& source, const vision::TrackResult& r) {
  nlohmann::ordered_json line{{"frame", frame}, {"source", source}, {"ok", r.ok()}};
  if (r.ok()) {
    line["x_m"] = r.pose.x_m;
    line["y_m"] = r.pose.y_m;
    line["theta_rad"] = r.pose.theta_rad;
    line["residual_mm"] = 1e3 * r.residual_m;
  } else {
    line["reason"] = std::string(vision::track_status_text(r.status));
  }
  line["leds"] = r.leds;
  line["blobs"] = r.blobs;
  line["ms"] = r.elapsed_ms;
  std::printf("%s\n", line.dump().c_str());
}

// Colour frames are tracked on their grey level.
const cv::Mat& grey(const cv::Mat& frame, cv::Mat& buffer) {
  if (frame.channels() == 1) return frame;
  cv::cvtColor(frame, buffer, frame.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return buffer;
}

// Tracks every frame of one input; throws when it is neither an image nor a video.
void track_input(vision::LedTracker& tracker, const std::string& input, std::uint64_t& frame) {
  cv::Mat image, buffer;
  if (cv::haveImageReader(input)) image = cv::imread(input, cv::IMREAD_UNCHANGED);
  if (!image.empty()) {
    print_result(++frame, input, tracker.track(grey(image, buffer)));
    return;
  }
  cv::VideoCapture video;
  if (!vision::open_video_source(video, input) || !video.read(image)) {
    throw std::runtime_error(input + ": cannot read it as an image or a video");
  }
  do {
    print_result(++frame, input, tracker.track(grey(image, buffer)));
  } while (video.read(image));
}

int run_track(const TrackOptions& options) {
  vision::LedTracker tracker(load_table_calibration(options.calibration),
                             options.marker.empty() ? vision::default_led_marker()
                                                    : load_led_marker(options.marker));
  std::uint64_t frame = 0;
  for (const auto& input : options.inputs) {
    track_input(tracker, input, frame);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

void add_track_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<TrackOptions>();
  auto* track = app.add_subcommand(
      "track",
      "Track the SAFE platform's LEDs in images or videos; one JSON line per frame:\n"
      "  {\"frame\":1,\"ok\":true,\"x_m\":..,\"y_m\":..,\"theta_rad\":..,\"leds\":3,\"ms\":..}\n"
      "or \"ok\":false with a \"reason\" (docs/vision.md)");
  track->add_option("--calib", options->calibration, "Table calibration TOML (config/safe_camera.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  track->add_option("--marker", options->marker, "LED marker TOML ([[led]] x_m y_m); default: 3-LED triangle")
      ->check(CLI::ExistingFile);
  track->add_option("inputs", options->inputs, "Image or video files")->required();
  track->callback([&exit_code, options] { exit_code = run_track(*options); });
}

}  // namespace hilstation::daemon
