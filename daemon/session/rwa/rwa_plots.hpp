#pragma once
// The thesis figure set of an RWA session, written as PNGs into the run directory:
//   attitude.png  Euler angles (3-2-1) with the +-band, rate error omega_e, body torque A tau_rw
//                 and the adaptive gain rho (the layout of thesis Figs. 4.15 / 4.18);
//   wheels.png    wheel speeds, commanded voltages and reaction torques per wheel
//                 (Figs. 4.16 / 4.19).
// Fault onsets (rising edges of fault_flags) are drawn as dashed vertical markers.

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/results/plot_support.hpp"
#include "daemon/session/rwa/rwa_telemetry.hpp"

namespace hilstation::daemon {

struct RwaPlotOptions {
  std::string profile_name;  // "thesis" or "lab": which profile produced the results
  std::string config_name;   // session config (e.g. the TOML file's stem)
  double band_deg = 0.5;     // the attitude band drawn on the Euler angle plot
  int width_px = 1400;
  int subplot_height_px = 260;
};

using RwaPlotsResult = PlotsResult;

RwaPlotsResult write_rwa_plots(const std::filesystem::path& dir,
                               std::span<const RwaTelemetry> records,
                               const RwaPlotOptions& options);
RwaPlotsResult write_rwa_plots(const std::filesystem::path& dir,
                               std::span<const RwaTelemetry> records, std::string_view profile_name,
                               std::string_view config_name = {});

}  // namespace hilstation::daemon
