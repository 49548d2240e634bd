#include "daemon/config/vision_config.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <iomanip>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "daemon/config/config_error.hpp"

namespace hilstation::daemon {

namespace {

// One parsed vision file and the problems found in it, each with its line.
class VisionFile {
 public:
  explicit VisionFile(const std::filesystem::path& path) : path_(path.string()) {
    try {
      root_ = toml::parse_file(path_);
    } catch (const toml::parse_error& e) {
      std::ostringstream msg;
      msg << path_ << ':' << e.source().begin.line << ": " << e.description();
      throw ConfigError(msg.str());
    }
  }

  const toml::table& root() const { return root_; }

  void error(const toml::node& where, const std::string& what) {
    errors_.push_back(path_ + ':' + std::to_string(where.source().begin.line) + ": " + what);
  }
  void error(const std::string& what) { errors_.push_back(path_ + ": " + what); }

  std::optional<double> number(const toml::table& table, const std::string& key,
                               const std::string& where) {
    const toml::node* node = table.get(key);
    if (node == nullptr) {
      error(table, where + " has no " + key);
      return std::nullopt;
    }
    const auto value = node->value<double>();
    if (!node->is_number() || !value || !std::isfinite(*value)) {
      error(*node, where + "." + key + " must be a finite number");
      return std::nullopt;
    }
    return value;
  }

  // A rows x cols array of arrays of finite numbers, or nothing (with the error recorded).
  std::optional<std::vector<double>> matrix(const toml::node& node, const std::string& key,
                                            std::size_t rows, std::size_t cols) {
    const std::string shape = key + " must be " + std::to_string(rows) + " rows of " +
                              std::to_string(cols) + " numbers";
    const toml::array* outer = node.as_array();
    if (outer == nullptr || outer->size() != rows) {
      error(node, shape);
      return std::nullopt;
    }
    std::vector<double> values;
    for (const toml::node& row : *outer) {
      const toml::array* inner = row.as_array();
      if (inner == nullptr || inner->size() != cols) {
        error(row, shape);
        return std::nullopt;
      }
      for (const toml::node& item : *inner) {
        const auto v = item.value<double>();
        if (!item.is_number() || !v || !std::isfinite(*v)) {
          error(item, key + " must hold finite numbers only");
          return std::nullopt;
        }
        values.push_back(*v);
      }
    }
    return values;
  }

  void reject_unknown(const toml::table& table, const std::set<std::string>& allowed,
                      const std::string& where) {
    for (const auto& [key, value] : table) {
      if (allowed.count(std::string(key.str())) == 0) {
        std::string list;
        for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
        error(value, "unknown key " + where + std::string(key.str()) + " (allowed: " + list + ")");
      }
    }
  }

  // The [[name]] tables of the file, each checked for unknown keys.
  std::vector<const toml::table*> array_of_tables(const std::string& name,
                                                  const std::set<std::string>& keys) {
    std::vector<const toml::table*> tables;
    const toml::array* items = root_[name].as_array();
    if (items == nullptr) {
      error("no [[" + name + "]] entries");
      return tables;
    }
    for (const toml::node& item : *items) {
      if (const toml::table* t = item.as_table()) {
        reject_unknown(*t, keys, name + ".");
        tables.push_back(t);
      } else {
        error(item, name + " must be [[" + name + "]] tables");
      }
    }
    return tables;
  }

  void throw_if_errors() const {
    if (errors_.empty()) return;
    std::string all;
    for (const auto& e : errors_) all += (all.empty() ? "" : "\n") + e;
    throw ConfigError(all);
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  toml::table root_;
  std::vector<std::string> errors_;
};

std::optional<vision::CameraIntrinsics> read_intrinsics(VisionFile& file) {
  const toml::node* k = file.root().get("camera_matrix");
  const toml::node* d = file.root().get("distortion");
  if (k == nullptr && d == nullptr) return std::nullopt;
  if (k == nullptr || d == nullptr) {
    file.error(k != nullptr ? *k : *d, "camera_matrix and distortion go together");
    return std::nullopt;
  }
  const auto matrix = file.matrix(*k, "camera_matrix", 3, 3);
  const toml::array* coefficients = d->as_array();
  std::vector<double> distortion;
  if (coefficients == nullptr || (coefficients->size() != 4 && coefficients->size() != 5)) {
    file.error(*d, "distortion must be [k1, k2, p1, p2] or [k1, k2, p1, p2, k3]");
  } else {
    for (const toml::node& c : *coefficients) {
      const auto v = c.value<double>();
      if (!c.is_number() || !v || !std::isfinite(*v)) {
        file.error(c, "distortion must hold finite numbers only");
        return std::nullopt;
      }
      distortion.push_back(*v);
    }
  }
  if (!matrix || distortion.empty()) return std::nullopt;
  return vision::CameraIntrinsics{cv::Matx33d(matrix->data()), distortion};
}

}  // namespace

vision::TableCalibration load_table_calibration(const std::filesystem::path& path) {
  VisionFile file(path);
  file.reject_unknown(file.root(), {"homography", "camera_matrix", "distortion"}, "");
  std::optional<std::vector<double>> h;
  if (const toml::node* node = file.root().get("homography")) {
    h = file.matrix(*node, "homography", 3, 3);
  } else {
    file.error("no homography = [[..], [..], [..]] (pixels [u, v, 1] to table [X, Y, 1])");
  }
  auto intrinsics = read_intrinsics(file);
  file.throw_if_errors();
  try {
    return vision::TableCalibration(cv::Matx33d(h->data()), std::move(intrinsics));
  } catch (const std::invalid_argument& e) {
    file.error(*file.root().get("homography"), e.what());
    file.throw_if_errors();
    throw;
  }
}

vision::LedMarker load_led_marker(const std::filesystem::path& path) {
  VisionFile file(path);
  file.reject_unknown(file.root(), {"led"}, "");
  std::vector<cv::Point2d> leds;
  for (const toml::table* led : file.array_of_tables("led", {"x_m", "y_m"})) {
    const std::string where = "led " + std::to_string(leds.size() + 1);
    const auto x = file.number(*led, "x_m", where), y = file.number(*led, "y_m", where);
    leds.emplace_back(x.value_or(NAN), y.value_or(NAN));
  }
  file.throw_if_errors();
  if (const auto problem = vision::marker_problem(leds)) {
    file.error(*file.root().get("led"), *problem);
    file.throw_if_errors();
  }
  return vision::LedMarker(leds);
}

std::vector<vision::SurveyPoint> load_survey(const std::filesystem::path& path) {
  VisionFile file(path);
  file.reject_unknown(file.root(), {"point"}, "");
  std::vector<vision::SurveyPoint> points;
  for (const toml::table* p : file.array_of_tables("point", {"u_px", "v_px", "x_m", "y_m"})) {
    const std::string where = "point " + std::to_string(points.size() + 1);
    const auto u = file.number(*p, "u_px", where), v = file.number(*p, "v_px", where);
    const auto x = file.number(*p, "x_m", where), y = file.number(*p, "y_m", where);
    points.push_back({{u.value_or(NAN), v.value_or(NAN)}, {x.value_or(NAN), y.value_or(NAN)}});
  }
  if (!points.empty() && points.size() < 4) {
    file.error(*file.root().get("point"),
               "a calibration needs at least 4 points, got " + std::to_string(points.size()));
  }
  file.throw_if_errors();
  return points;
}

std::string calibration_toml(const vision::CalibrationFit& fit) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# Table calibration written by `hilstation calibrate` (docs/vision.md).\n"
      << "# Fit residual: RMS " << std::setprecision(3) << fit.rms_residual_mm << " mm, worst "
      << fit.worst_residual_mm << " mm at point " << fit.worst_point + 1 << ".\n"
      << std::setprecision(17);
  const auto matrix = [&out](const char* key, const cv::Matx33d& m) {
    out << key << " = [\n";
    for (int r = 0; r < 3; ++r) {
      out << "  [" << m(r, 0) << ", " << m(r, 1) << ", " << m(r, 2) << "],\n";
    }
    out << "]\n";
  };
  matrix("homography", fit.calibration.homography());
  if (const auto& lens = fit.calibration.intrinsics()) {
    matrix("camera_matrix", lens->camera_matrix);
    out << "distortion = [";
    for (std::size_t i = 0; i < lens->distortion.size(); ++i) {
      out << (i ? ", " : "") << lens->distortion[i];
    }
    out << "]\n";
  }
  return out.str();
}

}  // namespace hilstation::daemon
