#include "daemon/results/summary_comparison.hpp"

#include <algorithm>
#include <cstdio>

#include "daemon/results/text_table.hpp"

namespace hilstation::daemon {
namespace {

using nlohmann::ordered_json;

std::string value_text(const ordered_json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_number()) return v.dump();  // true, false, null
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v.get<double>());
  return text;
}

std::string difference_text(const ordered_json& a, const ordered_json& b) {
  if (a.is_number() && b.is_number()) {
    char text[32];
    std::snprintf(text, sizeof text, "%+.6g", b.get<double>() - a.get<double>());
    return text;
  }
  return "differs";
}

}  // namespace

std::vector<SharedLeaf> shared_leaves(const ordered_json& a, const ordered_json& b) {
  const ordered_json flat_a = a.flatten(), flat_b = b.flatten();
  std::vector<SharedLeaf> leaves;
  for (const auto& [pointer, value] : flat_a.items()) {
    const auto it = flat_b.find(pointer);
    if (it == flat_b.end() || (!(value.is_number() && it->is_number()) && value == *it)) continue;
    std::string key = pointer.substr(1);
    std::replace(key.begin(), key.end(), '/', '.');
    leaves.push_back({.key = key, .a = value, .b = *it});
  }
  return leaves;
}

std::string comparison_table(const std::vector<SharedLeaf>& leaves, const std::string& name_a,
                             const std::string& name_b) {
  std::vector<std::vector<std::string>> rows{{"summary key", "A", "B", "B-A"}};
  for (const SharedLeaf& leaf : leaves) {
    rows.push_back(
        {leaf.key, value_text(leaf.a), value_text(leaf.b), difference_text(leaf.a, leaf.b)});
  }
  return "A: " + name_a + "\nB: " + name_b + "\n" + text_table(rows);
}

}  // namespace hilstation::daemon
