#include "daemon/results/plot_text.hpp"

#include <cstdlib>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace hilstation::daemon {

std::filesystem::path plot_font_path() {
  if (const char* path = std::getenv("HILSTATION_PLOT_FONT"); path != nullptr && *path != '\0') {
    return path;
  }
  return "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
}

PlotText::PlotText() : font_(cv::freetype::createFreeType2()) {
  const std::filesystem::path path = plot_font_path();
  try {
    font_->loadFontData(path.string(), 0);
  } catch (const cv::Exception&) {
    throw std::runtime_error("plot font " + path.string() +
                             " cannot be loaded (Debian package fonts-dejavu-core, or set "
                             "HILSTATION_PLOT_FONT to a TrueType font)");
  }
}

cv::Size PlotText::size(const std::string& s, int height_px) const {
  int baseline = 0;
  return font_->getTextSize(s, height_px, -1, &baseline);
}

void PlotText::put(cv::Mat& img, const std::string& s, cv::Point anchor, int height_px,
                   Align align, const cv::Scalar& color) const {
  if (s.empty()) return;
  const cv::Size sz = size(s, height_px);
  int x = anchor.x;
  if (align == Align::Center) x -= sz.width / 2;
  if (align == Align::Right) x -= sz.width;
  // Thickness -1 fills the glyph outlines.
  font_->putText(img, s, {x, anchor.y + sz.height / 2}, height_px, color, -1, cv::LINE_AA, true);
}

void PlotText::put_vertical(cv::Mat& img, const std::string& s, cv::Point centre, int height_px,
                            const cv::Scalar& color) const {
  if (s.empty()) return;
  const cv::Size sz = size(s, height_px);
  cv::Mat patch(sz.height + height_px / 2 + 4, sz.width + 4, img.type(), cv::Scalar::all(255));
  font_->putText(patch, s, {2, sz.height + 2}, height_px, color, -1, cv::LINE_AA, true);
  cv::Mat rotated;
  cv::rotate(patch, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect dst(centre.x - rotated.cols / 2, centre.y - rotated.rows / 2, rotated.cols,
                     rotated.rows);
  const cv::Rect clipped = dst & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.area() > 0) {
    rotated(cv::Rect(clipped.x - dst.x, clipped.y - dst.y, clipped.width, clipped.height))
        .copyTo(img(clipped));
  }
}

}  // namespace hilstation::daemon
