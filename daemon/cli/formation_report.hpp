#pragma once
// What the two halves of `hilstation report formation` share (formation_report.cpp: the runs,
// Tables 2.2-3.4, the fuel claim, the scenario list; formation_report_effort.cpp: the control
// effort J of Figs. 3.12-3.13): the runner of the study files, the chapter 3 cases and the
// fully actuated baselines they are compared with, and the number formats of the results file.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "daemon/session/formation/formation_session.hpp"

namespace hilstation::daemon::formation_report {

using Vec3 = Eigen::Vector3d;

// Loads the study files of one folder and runs them without outputs, one progress line each.
class Runner {
 public:
  explicit Runner(std::filesystem::path dir) : dir_(std::move(dir)) {}

  [[nodiscard]] FormationConfig load(const std::string& name) const {
    return load_formation_config(dir_ / (name + ".toml"));
  }
  FormationSessionResult run(const FormationConfig& c, const std::string& label) {
    ++count_;
    std::fprintf(stderr, "[%2d] %-58s", count_, label.c_str());
    std::fflush(stderr);
    FormationSessionResult r = run_formation(c, {.write_outputs = false, .progress = false});
    std::fprintf(stderr, " %5.2f s\n", r.wall_s);
    return r;
  }
  [[nodiscard]] const std::filesystem::path& dir() const noexcept { return dir_; }

 private:
  std::filesystem::path dir_;
  int count_ = 0;
};

// Chapter 3, Tables 3.3 and 3.4: one underactuated case, the thesis' numbers and our runs.
struct Ch3Case {
  const char* column;
  const char* file;
  Vec3 thesis_error_m;  // Table 3.3
  Vec3 thesis_dv_m_s;   // Table 3.4 (0 where the thruster is missing)
  FormationSessionResult km1, km05, km05_ff;  // 1 km, 0.5 km, 0.5 km with the feed-forward
};

// A fully actuated chapter 2 law (lab gains, every thruster, 0.1 s loop) on the scenarios of
// the underactuated cases: S1 (no disturbance) and S2 (differential J2), at 1 km and 0.5 km.
struct Baseline {
  const char* law_name;
  FormationLawChoice law;
  FormationSessionResult km1, km05;        // S1
  FormationSessionResult j2_km1, j2_km05;  // S2
};

inline std::string sci(double v) {
  if (!std::isfinite(v)) return "non-finite";
  char text[32];
  std::snprintf(text, sizeof text, "%.2e", v);
  return text;
}

inline std::string ratio(double ours, double thesis) {
  if (thesis == 0.0 || !std::isfinite(ours)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", ours / thesis);
  return text;
}

inline std::string percent(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * v);
  return text;
}

inline const char* yes_no(bool ok) { return ok ? "yes" : "**no**"; }

// Figs. 3.12 and 3.13: the table of J with the thesis' orderings, and the two figures beside
// the results file `out_md`, linked from it.
void write_control_effort(std::ostream& md, const std::vector<Ch3Case>& cases,
                          const std::vector<Baseline>& baselines);
void write_effort_figures(std::ostream& md, const std::filesystem::path& out_md,
                          const std::vector<Ch3Case>& cases, const std::vector<Baseline>& baselines);

}  // namespace hilstation::daemon::formation_report
