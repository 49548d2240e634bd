// `hilstation report formation`, the control effort section: J of Eq. 3.56 for Case I, Case II
// and the fully actuated baselines, the orderings of Figs. 3.12-3.13 and the two figures.

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "daemon/cli/formation_report.hpp"
#include "daemon/results/plot.hpp"

namespace hilstation::daemon::formation_report {
namespace {

// The runs Figs. 3.12-3.13 compare at one scale: the underactuated cases' and the baselines'.
struct EffortColumn {
  const char* name;         // table column
  const char* panel_title;  // figure panel
  FormationSessionResult Ch3Case::*underactuated;
  FormationSessionResult Baseline::*none, Baseline::*j2;
};
const EffortColumn kEffortColumns[] = {
    {"PCF 1 km", "PCF 1 km (as stated)", &Ch3Case::km1, &Baseline::km1, &Baseline::j2_km1},
    {"PCF 0.5 km", "PCF 0.5 km", &Ch3Case::km05, &Baseline::km05, &Baseline::j2_km05},
    // The fully actuated laws track the reference rate already: no feed-forward variant.
    {"0.5 km + feed-forward", "PCF 0.5 km, Case I/II with the reference feed-forward",
     &Ch3Case::km05_ff, &Baseline::km05, &Baseline::j2_km05}};

// Case I (case_two false) or Case II, without disturbance or with J2 (chapter3_cases order).
const FormationSessionResult& underactuated_run(const std::vector<Ch3Case>& cases,
                                                const EffortColumn& c, bool j2, bool case_two) {
  return cases[(j2 ? 2U : 0U) + (case_two ? 1U : 0U)].*c.underactuated;
}

const FormationSessionResult& baseline_run(const Baseline& b, const EffortColumn& c, bool j2) {
  return b.*(j2 ? c.j2 : c.none);
}

double effort(const FormationSessionResult& r) { return r.run.control_effort_m2_s3; }

// J from `from_orbits` to the end of the run (J(t) read at the last plot point at or before it).
double effort_after(const FormationSessionResult& r, double from_orbits) {
  double at_from = 0.0;
  for (std::size_t i = 0; i < r.effort_t_orbits.size() && r.effort_t_orbits[i] <= from_orbits; ++i) {
    at_from = r.effort_m2_s3[i];
  }
  return r.run.control_effort_m2_s3 - at_from;
}

}  // namespace

// Figs. 3.12 and 3.13: J of Eq. 3.56 for Case I, Case II and the fully actuated baselines, and
// the orderings the thesis draws from them (it prints no values).
void write_control_effort(std::ostream& md, const std::vector<Ch3Case>& cases,
                          const std::vector<Baseline>& baselines) {
  md << "| figure | disturbance | scale | J Case I | J Case II";
  for (const Baseline& b : baselines) md << " | J " << b.law_name << " | its max \\|e\\|, m";
  md << " |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const bool j2 : {false, true}) {
    for (const EffortColumn& c : kEffortColumns) {
      md << "| " << (j2 ? "3.13" : "3.12") << " | " << (j2 ? "differential J2" : "none") << " | "
         << c.name << " | " << sci(effort(underactuated_run(cases, c, j2, false))) << " | "
         << sci(effort(underactuated_run(cases, c, j2, true)));
      for (const Baseline& b : baselines) {
        const FormationSessionResult& f = baseline_run(b, c, j2);
        md << " | " << sci(effort(f)) << " | " << sci(f.run.max_steady_error_m.maxCoeff());
      }
      md << " |\n";
    }
  }
  md << "\n| ordering the thesis reports | baseline";
  for (const EffortColumn& c : kEffortColumns) md << " | " << c.name;
  md << " |\n|---|---|---|---|---|\n";
  const auto row = [&](const char* claim, const Baseline* b, auto holds) {
    md << "| " << claim << " | " << (b != nullptr ? b->law_name : "-");
    for (const EffortColumn& c : kEffortColumns) md << " | " << holds(c);
    md << " |\n";
  };
  const auto one = [&](const EffortColumn& c, bool j2) -> const FormationSessionResult& {
    return underactuated_run(cases, c, j2, false);
  };
  const auto two = [&](const EffortColumn& c, bool j2) -> const FormationSessionResult& {
    return underactuated_run(cases, c, j2, true);
  };
  row("Fig. 3.12: J(Case I) < J(Case II)", nullptr, [&](const EffortColumn& c) {
    return std::string(yes_no(effort(one(c, false)) < effort(two(c, false))));
  });
  row("Fig. 3.12: the same, J counted from orbit 1 (after the start)", nullptr,
      [&](const EffortColumn& c) {
        return std::string(
            yes_no(effort_after(one(c, false), 1.0) < effort_after(two(c, false), 1.0)));
      });
  for (const Baseline& b : baselines) {
    row("Fig. 3.12: J(Case I) and J(Case II) below the fully actuated J", &b,
        [&](const EffortColumn& c) {
          const double f = effort(baseline_run(b, c, false));
          return std::string(yes_no(effort(one(c, false)) < f && effort(two(c, false)) < f));
        });
    row("Fig. 3.13: J(Case I) below the fully actuated J (\"slightly\", the thesis says; ratio)", &b,
        [&](const EffortColumn& c) {
          const double r = effort(one(c, true)) / effort(baseline_run(b, c, true));
          return std::string(yes_no(r < 1.0)) + " (" + ratio(r, 1.0) + ")";
        });
    row("Fig. 3.13: J(Case II) not below the fully actuated J (ratio)", &b,
        [&](const EffortColumn& c) {
          const double r = effort(two(c, true)) / effort(baseline_run(b, c, true));
          return std::string(yes_no(r >= 1.0)) + " (" + ratio(r, 1.0) + ")";
        });
  }
  // How much of J the start costs, for the laws as printed (the curves below show it).
  const auto first_orbit_share = [&](FormationSessionResult Ch3Case::*which) {
    double lo = 1.0, hi = 0.0;
    for (const Ch3Case& c : cases) {
      const double share = 1.0 - effort_after(c.*which, 1.0) / effort(c.*which);
      lo = std::min(lo, share);
      hi = std::max(hi, share);
    }
    return percent(lo) + " to " + percent(hi);
  };
  md << "\nWith the laws as printed, " << first_orbit_share(&Ch3Case::km1) << " (1 km) and "
     << first_orbit_share(&Ch3Case::km05)
     << " (0.5 km) of J is spent in the first orbit: at the start the switching term alone has "
        "to absorb the reference rate Lambda dX_d that the printed law leaves out, and J weighs "
        "those saturated samples quadratically where Delta V weighs them linearly, so the J "
        "orderings can differ from the Delta V ones of Table 3.4. With the feed-forward the "
        "first orbit takes "
     << first_orbit_share(&Ch3Case::km05_ff) << " of J.\n\n";
}

// Figs. 3.12 and 3.13 as the thesis draws them, J(t) curves, on a log scale (the laws differ by
// orders of magnitude): one PNG per figure beside the results file, linked from it.
void write_effort_figures(std::ostream& md, const std::filesystem::path& out_md,
                          const std::vector<Ch3Case>& cases, const std::vector<Baseline>& baselines) {
  const auto log_curve = [](std::string label, const FormationSessionResult& r) {
    Series s;
    s.label = std::move(label);
    for (std::size_t i = 0; i < r.effort_m2_s3.size(); ++i) {
      if (r.effort_m2_s3[i] <= 0.0) continue;  // before the first thrust
      s.x.push_back(r.effort_t_orbits[i]);
      s.y.push_back(std::log10(r.effort_m2_s3[i]));
    }
    return s;
  };
  for (const bool j2 : {false, true}) {
    Figure figure;
    figure.title = std::string(j2 ? "Fig. 3.13" : "Fig. 3.12") + ": control effort J(t), Eq. 3.56, " +
                   (j2 ? "differential J2" : "no disturbance");
    for (const EffortColumn& c : kEffortColumns) {
      Subplot p;
      p.title = c.panel_title;
      p.y_label = "log₁₀ J [m²/s³]";
      p.x_label = "time [orbits]";
      p.series = {log_curve("Case I", underactuated_run(cases, c, j2, false)),
                  log_curve("Case II", underactuated_run(cases, c, j2, true))};
      // The baselines' curves nearly coincide: the first is drawn wider, so both show.
      int width_px = 2 * static_cast<int>(baselines.size());
      for (const Baseline& b : baselines) {
        p.series.push_back(log_curve(std::string("fully actuated ") + b.law_name,
                                     baseline_run(b, c, j2)));
        p.series.back().line_width_px = width_px;
        width_px -= 2;
      }
      figure.subplots.push_back(std::move(p));
    }
    const std::string name = out_md.stem().string() + (j2 ? "-fig3_13.png" : "-fig3_12.png");
    std::string error;
    if (!write_figure_png(out_md.parent_path() / name, figure, &error)) {
      throw std::runtime_error(error);  // "cannot write 'FILE': why"
    }
    md << "![" << figure.title << "](" << name << ")\n\n";
  }
}

}  // namespace hilstation::daemon::formation_report
