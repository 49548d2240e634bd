#include "daemon/results/csv_columns.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <stdexcept>
#include <string_view>

namespace hilstation::daemon {
namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t from = 0;;) {
    const std::size_t comma = line.find(',', from);
    fields.push_back(line.substr(from, comma - from));
    if (comma == std::string_view::npos) return fields;
    from = comma + 1;
  }
}

}  // namespace

std::vector<std::vector<double>> read_csv_columns(const std::filesystem::path& file,
                                                  const std::vector<std::string>& names) {
  std::ifstream in(file);
  std::string line;
  if (!in || !std::getline(in, line)) throw std::runtime_error("cannot read " + file.string());
  const std::vector<std::string_view> header = split(line);
  std::vector<std::size_t> index;
  for (const std::string& name : names) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error(file.string() + " has no column " + name);
    index.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  std::vector<std::vector<double>> columns(names.size());
  std::vector<double> row(names.size());
  while (std::getline(in, line)) {
    const std::vector<std::string_view> fields = split(line);
    if (fields.size() != header.size()) continue;
    bool numbers = true;
    for (std::size_t k = 0; k < index.size() && numbers; ++k) {
      const std::string_view field = fields[index[k]];
      const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), row[k]);
      numbers = error == std::errc{} && end == field.data() + field.size();
    }
    if (!numbers) continue;
    for (std::size_t k = 0; k < index.size(); ++k) columns[k].push_back(row[k]);
  }
  return columns;
}

}  // namespace hilstation::daemon
