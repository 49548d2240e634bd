#pragma once
// The ground truth `hilstation emulate safe --truth-csv` writes at 50 Hz, as the e2e tests read it.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hilstation::test {

struct TruthRow {
  double t_s, x_m, y_m, theta_rad, vx_m_s, vy_m_s, theta_rate_rad_s, mask, gas_kg, monotonic_s;
};

inline std::vector<TruthRow> read_truth(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,X_m,Y_m,theta_rad,vx_m_s,vy_m_s,theta_rate_rad_s,valves_open,gas_kg,monotonic_s");
  std::vector<TruthRow> rows;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    TruthRow r{};
    fields >> r.t_s >> r.x_m >> r.y_m >> r.theta_rad >> r.vx_m_s >> r.vy_m_s >> r.theta_rate_rad_s >>
        r.mask >> r.gas_kg >> r.monotonic_s;
    if (fields) rows.push_back(r);
  }
  return rows;
}

}  // namespace hilstation::test
