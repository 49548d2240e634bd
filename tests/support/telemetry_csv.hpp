#pragma once
// A run directory's telemetry.csv with its columns found by name, for tests that check a band
// over time (the columns are documented in docs/operator-guide.md, "The run directory").

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hilstation::test {

struct TelemetryCsv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // complete rows only: a live session may cut the last

  [[nodiscard]] std::size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::out_of_range("telemetry.csv has no column " + name);
    return static_cast<std::size_t>(it - header.begin());
  }
};

inline TelemetryCsv read_telemetry_csv(const std::filesystem::path& dir) {
  std::ifstream in(dir / "telemetry.csv");
  TelemetryCsv csv;
  std::string line, field;
  std::getline(in, line);
  for (std::stringstream h(line); std::getline(h, field, ',');) csv.header.push_back(field);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (std::stringstream r(line); std::getline(r, field, ',');) row.push_back(std::stod(field));
    if (row.size() == csv.header.size()) csv.rows.push_back(std::move(row));
  }
  return csv;
}

}  // namespace hilstation::test
