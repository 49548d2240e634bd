#pragma once
// The vision files (docs/vision.md): table calibration, LED marker and calibration survey,
// parsed here so that vision/ sees plain values only. Every problem of a file is reported at
// once as "FILE:LINE: what is wrong", through ConfigError.

#include <filesystem>
#include <string>
#include <vector>

#include "vision/led_marker.hpp"
#include "vision/table_calibration.hpp"

namespace hilstation::daemon {

// homography = [[...],[...],[...]]; optional camera_matrix = [[...],[...],[...]] and
// distortion = [k1, k2, p1, p2, (k3)], both or neither.
[[nodiscard]] vision::TableCalibration load_table_calibration(const std::filesystem::path& path);

// [[led]] x_m = .. y_m = .. (at least 3, validated by vision::marker_problem).
[[nodiscard]] vision::LedMarker load_led_marker(const std::filesystem::path& path);

// [[point]] u_px = .. v_px = .. x_m = .. y_m = .. (at least 4).
[[nodiscard]] std::vector<vision::SurveyPoint> load_survey(const std::filesystem::path& path);

// The calibration file for a fit, with the fit's residuals in a comment.
[[nodiscard]] std::string calibration_toml(const vision::CalibrationFit& fit);

}  // namespace hilstation::daemon
