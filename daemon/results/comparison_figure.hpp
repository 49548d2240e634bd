#pragma once
// The figure of `hilstation compare`: two runs of one kind overlaid on the same axes, from their
// telemetry.csv. RWA: the Euler angle errors (3-2-1) per axis with the settling band; SAFE: the X
// and Y errors on the table with the band, and both paths with the target; formation: the
// relative-position errors per axis with the converged band.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/results/plot.hpp"

namespace hilstation::daemon {

struct ComparedRun {
  std::string label;  // legend entry: "A: rwa_orthogonal3-20261218T005447Z"
  std::filesystem::path dir;
  nlohmann::ordered_json summary;
};

// Throws std::runtime_error for a kind without a comparison figure or a telemetry.csv that cannot
// be read or lacks a column.
[[nodiscard]] Figure comparison_figure(const std::string& kind, const ComparedRun& a,
                                       const ComparedRun& b);

}  // namespace hilstation::daemon
