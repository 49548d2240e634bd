#pragma once
// A campaign's campaign.json as the e2e tests compare two runs of the same cases (local and
// Slurm engines, whole and resumed).

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace hilstation::test {

inline nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

// campaign.json without what two runs of the same cases cannot share: their wall times.
inline nlohmann::json without_timing(nlohmann::json j) {
  j.erase("timing");
  return j;
}

}  // namespace hilstation::test
