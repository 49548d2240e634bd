// `hilstation calibrate`: the table homography from surveyed marks (docs/vision.md).

#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "daemon/cli/commands.hpp"
#include "daemon/config/vision_config.hpp"

namespace hilstation::daemon {

namespace {

struct CalibrateOptions {
  std::string survey;
  std::string out;
};

int run_calibrate(const CalibrateOptions& options) {
  const auto points = load_survey(options.survey);
  vision::CalibrationFit fit = [&] {
    try {
      return vision::fit_calibration(points);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(options.survey + ": " + e.what());
    }
  }();
  std::printf("%zu points: RMS residual %.3f mm, worst %.3f mm at point %zu (u %.1f, v %.1f px)\n",
              points.size(), fit.rms_residual_mm, fit.worst_residual_mm, fit.worst_point + 1,
              points[fit.worst_point].pixel.x, points[fit.worst_point].pixel.y);
  const std::string text = calibration_toml(fit);
  if (options.out.empty()) {
    std::printf("%s", text.c_str());
    return 0;
  }
  std::ofstream out(options.out);
  if (!(out << text)) throw std::runtime_error("cannot write " + options.out);
  std::printf("wrote %s\n", options.out.c_str());
  return 0;
}

}  // namespace

void add_calibrate_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<CalibrateOptions>();
  auto* calibrate = app.add_subcommand(
      "calibrate",
      "Fit the pixel -> table homography to surveyed marks ([[point]] u_px v_px x_m y_m);\n"
      "print the residual and write the calibration TOML");
  calibrate->add_option("points", options->survey, "Survey TOML")->required()->check(CLI::ExistingFile);
  calibrate->add_option("--out", options->out, "Write the calibration here (default: stdout)");
  calibrate->callback([&exit_code, options] { exit_code = run_calibrate(*options); });
}

}  // namespace hilstation::daemon
