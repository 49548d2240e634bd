#include "daemon/results/run_summary.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace hilstation::daemon {
namespace {

using nlohmann::ordered_json;

struct FigureSpec {
  const char* pointer;  // in summary.json
  const char* name;
  const char* label;
  const char* unit;
  double scale = 1.0;  // summary unit -> printed unit (m -> mm)
};

// What judges a run of one kind: the time it entered its band (null: it never did, a fail),
// the band, and the figures `runs` prints. The pointers are the keys the sessions write
// (rwa_session.cpp, rwa_numerical_report.cpp, safe_session.cpp, formation_session.cpp).
struct KindSpec {
  const char* kind;
  const char* settling_pointer;
  const char* band_pointer;
  const char* band_unit;
  double band_scale;
  std::vector<FigureSpec> figures;
};

const std::vector<KindSpec>& kind_specs() {
  static const std::vector<KindSpec> specs{
      {"rwa",
       "/attitude/settling_time_s",
       "/attitude/band_deg",
       "deg",
       1.0,
       {{"/attitude/settling_time_s", "settling_s", "settling", "s"},
        {"/attitude/max_abs_euler_deg_tail", "tail_deg", "tail", "deg"},
        {"/attitude/chatter_index", "chatter", "chatter", ""}}},
      {"rwa numerical",
       "/qe_settling/time_s",
       "/qe_settling/band",
       "",
       1.0,
       {{"/qe_settling/time_s", "settling_s", "settling", "s"}}},
      {"safe",
       "/position/settling_time_s",
       "/position/band_m",
       "mm",
       1e3,
       {{"/position/settling_time_s", "settling_s", "settling", "s"},
        {"/position/max_error_m_tail", "tail_mm", "tail", "mm", 1e3},
        {"/valves/open_time_total_s", "valves_open_s", "valves open", "s"}}},
      {"formation",
       "/convergence_time_s",
       "/converged_band_m",
       "m",
       1.0,
       {{"/convergence_time_s", "convergence_s", "convergence", "s"},
        {"/steady_state_error_m/x", "steady_x_m", "steady x", "m"},
        {"/steady_state_error_m/y", "steady_y_m", "y", "m"},
        {"/steady_state_error_m/z", "steady_z_m", "z", "m"},
        {"/delta_v_per_orbit_m_s/total", "delta_v_m_s", "dV/orbit", "m/s"},
        {"/control_effort_m2_s3", "effort_m2_s3", "J", "m²/s³"}}},
  };
  return specs;
}

std::string kind_of(const ordered_json& summary) {
  std::string kind = summary["kind"].get<std::string>();
  if (summary.value("plant", "") == "numerical") kind += " numerical";
  return kind;
}

// Why the run did not pass, or nullopt; the safe stop first, since it ends the run.
std::optional<std::pair<Verdict, std::string>> failure(const ordered_json& summary,
                                                       const KindSpec* spec) {
  if (summary.contains("safe_stop") && summary["safe_stop"].is_object()) {
    const ordered_json& stop = summary["safe_stop"];
    const std::string reason = stop.value("reason", "");
    if (reason == "signal") return std::pair{Verdict::Stopped, reason};
    if (!reason.empty() && reason != "completed") return std::pair{Verdict::Fail, reason};
    if (!stop.value("acknowledged", true)) {
      return std::pair{Verdict::Fail, std::string("safe stop not acknowledged by the board")};
    }
  }
  if (!summary.value("finite", true)) {
    return std::pair{Verdict::Fail, std::string("diverged (state not finite)")};
  }
  if (const auto at = summary_number(summary, "/diverged_at_s")) {
    char text[64];
    std::snprintf(text, sizeof text, "diverged at %g s", *at);
    return std::pair{Verdict::Fail, std::string(text)};
  }
  if (spec != nullptr && !summary_number(summary, spec->settling_pointer)) {
    char text[96];
    const auto band = summary_number(summary, spec->band_pointer);
    std::snprintf(text, sizeof text, "never within ±%g%s%s", band.value_or(NAN) * spec->band_scale,
                  *spec->band_unit ? " " : "", spec->band_unit);
    return std::pair{Verdict::Fail, std::string(text)};
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> summary_number(const ordered_json& summary, const char* pointer) {
  const ordered_json::json_pointer at(pointer);
  if (!summary.contains(at) || !summary[at].is_number()) return std::nullopt;
  return summary[at].get<double>();
}

std::string_view to_string(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::Pass:
      return "pass";
    case Verdict::Fail:
      return "fail";
    case Verdict::Stopped:
      return "stopped";
  }
  return "fail";
}

std::string verdict_text(const RunSummary& run) {
  std::string text(to_string(run.verdict));
  return run.why.empty() ? text : text + ": " + run.why;
}

ordered_json read_summary_file(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "summary.json";
  std::ifstream in(file);
  if (!in) throw std::runtime_error("no " + file.string());
  try {
    return ordered_json::parse(in);
  } catch (const ordered_json::parse_error& e) {
    throw std::runtime_error(file.string() + " is not JSON: " + e.what());
  }
}

RunSummary interpret_summary(const ordered_json& summary) {
  if (!summary.is_object() || !summary.contains("kind") || !summary["kind"].is_string()) {
    throw std::runtime_error("not a run summary (no \"kind\")");
  }
  RunSummary run;
  run.kind = kind_of(summary);
  // RWA and SAFE sessions name their file "config", the studies "name".
  for (const char* key : {"config", "name"}) {
    if (run.config.empty() && summary.contains(key) && summary[key].is_string()) {
      run.config = summary[key].get<std::string>();
    }
  }
  const KindSpec* spec = nullptr;
  for (const KindSpec& s : kind_specs()) {
    if (run.kind == s.kind) spec = &s;
  }
  if (const auto failed = failure(summary, spec)) {
    std::tie(run.verdict, run.why) = *failed;
  } else {
    run.verdict = Verdict::Pass;
  }
  if (spec != nullptr) {
    for (const FigureSpec& f : spec->figures) {
      std::optional<double> value = summary_number(summary, f.pointer);
      if (value) *value *= f.scale;
      run.figures.push_back({.name = f.name, .label = f.label, .unit = f.unit, .value = value});
    }
  }
  return run;
}

}  // namespace hilstation::daemon
