#pragma once
// The figure set of a SAFE session, written as PNGs into the run directory:
//   errors.png      X and Y tracking errors on the table with the +-band (thesis Figs. 3.19,
//                   3.20), the body-frame errors and the sliding surfaces;
//   trajectory.png  the estimated path on the table, start and target (equal axis scales);
//   valves.png      valve activity: each valve's reported state (one row per valve), and the
//                   pose age the law used.
// Fault onsets are dashed vertical markers.

#include <array>
#include <filesystem>
#include <span>
#include <string>

#include "daemon/results/plot_support.hpp"
#include "daemon/session/safe/safe_telemetry.hpp"

namespace hilstation::daemon {

struct SafePlotOptions {
  std::string title;   // e.g. "safe_full, fully_actuated, lab profile"
  double band_m = 0.02;
  std::array<double, 2> start_m{};
  std::array<double, 2> target_m{};
};

PlotsResult write_safe_plots(const std::filesystem::path& dir,
                             std::span<const SafeTelemetry> records, const SafePlotOptions& options);

}  // namespace hilstation::daemon
