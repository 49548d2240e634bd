#pragma once
// Text on the figures (daemon/results/plot.hpp): UTF-8 through OpenCV's FreeType module with
// DejaVu Sans (Debian's fonts-dejavu-core), so that units and symbols read as a GNC engineer
// writes them: m²/s³, °, ±, ω, ρ, τ, Ω.

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/freetype.hpp>

namespace hilstation::daemon {

// $HILSTATION_PLOT_FONT when set, else DejaVu Sans from fonts-dejavu-core.
[[nodiscard]] std::filesystem::path plot_font_path();

class PlotText {
 public:
  enum class Align { Left, Center, Right };

  // Loads the font of plot_font_path(); throws std::runtime_error naming the file and the
  // package that provides it.
  PlotText();

  // Width and height of `s` at a font height of `height_px` pixels.
  [[nodiscard]] cv::Size size(const std::string& s, int height_px) const;
  // Draws `s` with its vertical centre at anchor.y, aligned on anchor.x.
  void put(cv::Mat& img, const std::string& s, cv::Point anchor, int height_px, Align align,
           const cv::Scalar& color) const;
  // Text turned 90 degrees counter-clockwise, centred on `centre` (a y-axis label).
  void put_vertical(cv::Mat& img, const std::string& s, cv::Point centre, int height_px,
                    const cv::Scalar& color) const;

 private:
  cv::Ptr<cv::freetype::FreeType2> font_;
};

}  // namespace hilstation::daemon
