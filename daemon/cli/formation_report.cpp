// `hilstation report formation --out docs/results-formation.md`: runs the thesis' formation
// scenarios (config/formation_*.toml, through daemon/session/formation/formation_session) and writes Tables 2.2,
// 2.3, 3.3 and 3.4 side by side with the thesis, the orderings it reports, the fuel claim of the
// abstract against a named fully actuated baseline, and one line per scenario file.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/formation_report.hpp"
#include "daemon/results/plot.hpp"
#include "daemon/session/formation/formation_session.hpp"

namespace hilstation::daemon {

namespace {

using namespace formation_report;
using controllers::FormationRunResult;
constexpr const char* kAxes[3] = {"x", "y", "z"};

struct ReportOptions {
  std::string what;
  std::string out = "docs/results-formation.md";
  std::string config_dir = "config";
};

// ---------------------------------------------------------------- chapter 2

struct Ch2Case {
  const char* column;  // thesis column name
  const char* file;
  FormationLawChoice law;
  Vec3 thesis_error_m;
  Vec3 thesis_dv_m_s;
  FormationSessionResult lab, printed;
};

std::vector<Ch2Case> chapter2_cases() {
  // Table 2.2 (km in the thesis, here m) and Table 2.3 (m/s per orbit), copied exactly.
  return {
      {"circular, ASMC", "formation_circular", FormationLawChoice::Asmc,
       Vec3(2.4e-2, 1.1e-2, 6.3e-2), Vec3(0.0409, 0.1183, 0.0555), {}, {}},
      {"circular, ANTSMC", "formation_circular", FormationLawChoice::Antsmc,
       Vec3(5.6e-5, 2.8e-5, 3.5e-5), Vec3(0.0231, 0.0374, 0.0235), {}, {}},
      {"elliptic, ASMC", "formation_elliptic", FormationLawChoice::Asmc,
       Vec3(7.8e-1, 4.2e-1, 1.5e-1), Vec3(0.1382, 0.1541, 0.3050), {}, {}},
      {"elliptic, ANTSMC", "formation_elliptic", FormationLawChoice::Antsmc,
       Vec3(1.5e-4, 0.5e-4, 1.3e-4), Vec3(0.1211, 0.0734, 0.2627), {}, {}},
  };
}

void run_chapter2(Runner& runner, std::vector<Ch2Case>& cases) {
  for (Ch2Case& c : cases) {
    FormationConfig config = runner.load(c.file);
    config.law = c.law;
    config.profile = controllers::GainProfile::lab;
    c.lab = runner.run(config, std::string("Table 2.2/2.3 ") + c.column + " (lab)");
    config.profile = controllers::GainProfile::thesis;
    c.printed = runner.run(config, std::string("Table 2.2/2.3 ") + c.column + " (Table 2.1)");
  }
}

void write_ch2_table(std::ostream& md, const std::vector<Ch2Case>& cases, bool errors) {
  md << "| " << (errors ? "max steady \\|e\\|, m" : "Delta V, m/s per orbit")
     << " | case | thesis | ours (lab) | ratio | ours (Table 2.1 gains) | ratio |\n"
        "|---|---|---|---|---|---|---|\n";
  for (int a = 0; a < 3; ++a) {
    for (const Ch2Case& c : cases) {
      const double thesis = errors ? c.thesis_error_m[a] : c.thesis_dv_m_s[a];
      const double lab = errors ? c.lab.run.max_steady_error_m[a]
                                : c.lab.run.delta_v_per_orbit_m_s[a];
      const double printed = errors ? c.printed.run.max_steady_error_m[a]
                                    : c.printed.run.delta_v_per_orbit_m_s[a];
      md << "| " << (errors ? "\\|e_" : "Delta V_") << kAxes[a] << (errors ? "\\|" : "") << " | "
         << c.column << " | " << sci(thesis) << " | " << sci(lab) << " | " << ratio(lab, thesis)
         << " | " << sci(printed) << " | " << ratio(printed, thesis) << " |\n";
    }
  }
  md << "\n";
}

void write_ch2_orderings(std::ostream& md, const std::vector<Ch2Case>& c) {
  const auto all_below = [](const Vec3& a, const Vec3& b) { return (a.array() < b.array()).all(); };
  const auto& e = [&](int k) { return c[static_cast<std::size_t>(k)].lab.run.max_steady_error_m; };
  const auto& dv = [&](int k) {
    return c[static_cast<std::size_t>(k)].lab.run.delta_v_per_orbit_m_s;
  };
  const double ratio_lo = std::min((e(0).array() / e(1).array()).minCoeff(),
                                   (e(2).array() / e(3).array()).minCoeff());
  const double ratio_hi = std::max((e(0).array() / e(1).array()).maxCoeff(),
                                   (e(2).array() / e(3).array()).maxCoeff());
  md << "| ordering the thesis reports (lab profile) | holds |\n|---|---|\n"
     << "| Table 2.2: ANTSMC error below ASMC on every axis, both orbits | "
     << yes_no(all_below(e(1), e(0)) && all_below(e(3), e(2))) << " (ASMC/ANTSMC ratio "
     << ratio(ratio_lo, 1.0) << " to " << ratio(ratio_hi, 1.0) << "; thesis 393 to 8400) |\n"
     << "| Table 2.2: elliptic error above circular for both laws, every axis | "
     << yes_no(all_below(e(0), e(2)) && all_below(e(1), e(3))) << " |\n"
     << "| Table 2.3: ANTSMC Delta V below ASMC on every axis, both orbits | "
     << yes_no(all_below(dv(1), dv(0)) && all_below(dv(3), dv(2))) << " |\n"
     << "| Table 2.3: elliptic Delta V above circular for both laws, every axis | "
     << yes_no(all_below(dv(0), dv(2)) && all_below(dv(1), dv(3))) << " |\n\n";
}

// ---------------------------------------------------------------- chapter 3

std::vector<Ch3Case> chapter3_cases() {
  return {
      {"no disturbance, Case I", "formation_s1_case1", Vec3(1.8e-3, 5.0e-3, 2.0e-10),
       Vec3(0.0, 6.1e-5, 1.9e-4), {}, {}, {}},
      {"no disturbance, Case II", "formation_s3_case2", Vec3(7.2e-3, 5.0e-4, 1.2e-9),
       Vec3(4.3e-4, 0.0, 1.9e-4), {}, {}, {}},
      {"differential J2, Case I", "formation_s2_case1_j2", Vec3(2.2e-2, 5.0e-2, 8.0e-6),
       Vec3(0.0, 8.5e-3, 5.5e-3), {}, {}, {}},
      {"differential J2, Case II", "formation_s4_case2_j2", Vec3(2.0e-1, 1.8e-2, 5.0e-8),
       Vec3(8.6e-3, 0.0, 5.5e-3), {}, {}, {}},
  };
}

FormationConfig at_radius(FormationConfig c, double radius_m) {
  for (auto& g : c.scenario.geometries) g.radius_m = radius_m;
  return c;
}

void run_chapter3(Runner& runner, std::vector<Ch3Case>& cases) {
  for (Ch3Case& c : cases) {
    FormationConfig config = runner.load(c.file);
    const std::string label = std::string("Table 3.3/3.4 ") + c.column;
    c.km1 = runner.run(config, label + ", 1 km");
    c.km05 = runner.run(at_radius(config, 500.0), label + ", 0.5 km");
    config.reference_feedforward = true;
    c.km05_ff = runner.run(at_radius(config, 500.0), label + ", 0.5 km, feed-forward");
  }
}

void write_ch3_table(std::ostream& md, const std::vector<Ch3Case>& cases, bool errors) {
  md << "| " << (errors ? "max steady \\|e\\|, m" : "Delta V, m/s per orbit")
     << " | case | thesis | ours, PCF 1 km (as stated) | ratio | ours, PCF 0.5 km | ratio | "
        "ours, 0.5 km + feed-forward | ratio |\n|---|---|---|---|---|---|---|---|---|\n";
  for (int a = 0; a < 3; ++a) {
    for (const Ch3Case& c : cases) {
      const double thesis = errors ? c.thesis_error_m[a] : c.thesis_dv_m_s[a];
      md << "| " << (errors ? "\\|e_" : "Delta V_") << kAxes[a] << (errors ? "\\|" : "") << " | "
         << c.column << " | " << (thesis == 0.0 && !errors ? "... (no thruster)" : sci(thesis));
      for (const FormationSessionResult* r : {&c.km1, &c.km05, &c.km05_ff}) {
        const double ours =
            errors ? r->run.max_steady_error_m[a] : r->run.delta_v_per_orbit_m_s[a];
        md << " | " << sci(ours) << " | " << ratio(ours, thesis);
      }
      md << " |\n";
    }
  }
  md << "\n";
}

// "a to b": the range of ours / thesis over the entries the thesis gives (Delta V or errors).
std::string ratio_range(const std::vector<Ch3Case>& cases,
                        FormationSessionResult Ch3Case::*which, bool errors) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const Ch3Case& c : cases) {
    const Vec3& thesis = errors ? c.thesis_error_m : c.thesis_dv_m_s;
    const FormationRunResult& run = (c.*which).run;
    const Vec3& ours = errors ? run.max_steady_error_m : run.delta_v_per_orbit_m_s;
    for (int a = 0; a < 3; ++a) {
      if (thesis[a] == 0.0) continue;
      lo = std::min(lo, ours[a] / thesis[a]);
      hi = std::max(hi, ours[a] / thesis[a]);
    }
  }
  return ratio(lo, 1.0) + " to " + ratio(hi, 1.0);
}

std::vector<Baseline> run_baselines(Runner& runner, const std::vector<Ch3Case>& cases) {
  std::vector<Baseline> baselines = {
      {"ASMC (§2.2.3, lab gains)", FormationLawChoice::Asmc, {}, {}, {}, {}},
      {"ANTSMC (§2.2.4, lab gains)", FormationLawChoice::Antsmc, {}, {}, {}, {}}};
  for (Baseline& b : baselines) {
    for (const bool j2 : {false, true}) {
      FormationConfig config = runner.load(cases[j2 ? 2 : 0].file);
      config.scenario.step_s = 0.1;  // the loop the lab gains are designed for
      config.law = b.law;
      const std::string label = std::string("fully actuated ") + b.law_name + (j2 ? ", J2" : "");
      (j2 ? b.j2_km1 : b.km1) = runner.run(config, label + ", 1 km");
      (j2 ? b.j2_km05 : b.km05) = runner.run(at_radius(config, 500.0), label + ", 0.5 km");
    }
  }
  return baselines;
}

// The abstract's claim: Case I against fully actuated ASMC and ANTSMC on S1, metric total
// Delta V per orbit.
void write_fuel_claim(std::ostream& md, const std::vector<Ch3Case>& cases,
                      const std::vector<Baseline>& baselines) {
  double best = -std::numeric_limits<double>::infinity();
  md << "| PCF | Case I law | Case I total Delta V | baseline | baseline total Delta V | baseline "
        "max \\|e\\| | saving of Case I | > 60 %? |\n|---|---|---|---|---|---|---|---|\n";
  for (const Baseline& b : baselines) {
    for (int k = 0; k < 3; ++k) {
      const FormationSessionResult& u =
          k == 0 ? cases[0].km1 : (k == 1 ? cases[0].km05 : cases[0].km05_ff);
      const FormationSessionResult& f = k == 0 ? b.km1 : b.km05;
      const double saving = 1.0 - u.total_delta_v_per_orbit_m_s() / f.total_delta_v_per_orbit_m_s();
      best = std::max(best, saving);
      md << "| " << (k == 0 ? "1 km" : "0.5 km") << " | "
         << (k == 2 ? "with feed-forward (lab)" : "as printed") << " | "
         << sci(u.total_delta_v_per_orbit_m_s()) << " | " << b.law_name << " | "
         << sci(f.total_delta_v_per_orbit_m_s()) << " | " << sci(f.run.max_steady_error_m.maxCoeff())
         << " | " << percent(saving) << " | " << yes_no(saving > 0.6) << " |\n";
    }
  }
  md << "\nLargest saving measured: " << percent(best) << (best > 0.6 ? " (the claim holds)" : " (the claim is not reproduced)")
     << ". Both baselines hold the formation to well under a millimetre and spend about what "
        "cancelling the nonlinear terms along the reference costs; the spec author's ideal "
        "fully actuated baseline (u = -E(X_d), 0.5 km) is 5.95e-4 m/s per orbit. The abstract's "
        "number is not backed by any table of chapter 3 (spec ch3 §9.4); the closest printed "
        "one is Case I 59.5 % below Case II (Table 3.4).\n\n";
}

// ---------------------------------------------------------------- every scenario file

void write_scenarios(std::ostream& md, Runner& runner) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(runner.dir())) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("formation_") && entry.path().extension() == ".toml") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  md << "| file | scenario | law | finite | steady \\|e\\| x / y / z, m | Delta V total, m/s per "
        "orbit | saturated x / y / z, s | converged (\\|e\\| < band) at, s |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& file : files) {
    const FormationConfig c = load_formation_config(file);
    const FormationSessionResult r = runner.run(c, c.name);
    const Vec3& e = r.run.max_steady_error_m;
    const Vec3& s = r.saturation_time_s;
    char sat[64];
    std::snprintf(sat, sizeof sat, "%.0f / %.0f / %.0f", s.x(), s.y(), s.z());
    char conv[48] = "not within the run";
    if (r.convergence_time_s) std::snprintf(conv, sizeof conv, "%.0f (band %g m)", *r.convergence_time_s, c.converged_band_m);
    md << "| " << c.name << " | " << c.title << " | " << to_string(c.law) << " | "
       << yes_no(r.run.finite) << " | " << sci(e.x()) << " / " << sci(e.y()) << " / "
       << sci(e.z()) << " | " << sci(r.total_delta_v_per_orbit_m_s()) << " | " << sat << " | "
       << conv << " |\n";
  }
  md << "\n";
}

// Tables 2.2 and 2.3 with the thesis' orderings.
void write_chapter2(std::ostream& md, const std::vector<Ch2Case>& ch2) {
  md << "## Table 2.2: steady-state errors (100 m offset, Eq. 2.87, 10 orbits, max |e| after 5 "
        "orbits)\n\n"
        "Thesis values converted from km to m. *lab*: `lab_config` (SI, 0.1 s loop); *Table 2.1 "
        "gains*: `table_2_1_config` (the printed gains in km with sat(S/psi)).\n\n";
  write_ch2_table(md, ch2, true);
  md << "## Table 2.3: Delta V per orbit (same runs, 10-orbit average of the integral of "
        "|u|/m_f)\n\n";
  write_ch2_table(md, ch2, false);
  write_ch2_orderings(md, ch2);
  md << "Where they differ: the thesis' ANTSMC errors (0.03-0.15 mm) are 400-8400 times below its "
        "ASMC; ours keep the ordering at a much smaller ratio, and the Delta V of any law that "
        "cancels Eq. 2.87 on 10 kg is at least about 0.80 / 0.22 / 0.43 m/s per orbit (circular "
        "period), above the thesis' Table 2.3 (spec ch2 Q9), so ours are larger. The printed "
        "Table 2.1 gains (km, psi = 0.8) leave most of the offset in place (ASMC) or chatter "
        "(ANTSMC): see the ratio columns.\n\n";

}

// Tables 3.3 and 3.4, and Case I against Case II.
void write_chapter3(std::ostream& md, const std::vector<Ch3Case>& ch3) {
  md << "## Table 3.3: formation-keeping steady-state errors (Case I / II, Eq. 3.55 start, 10 "
        "orbits, max |e| after 2 orbits)\n\n"
        "Table 3.2 read as *corrected* (Case I in orbit-normalised time, Case II with the sign "
        "of K flipped: the printed ones are unstable, spec ch3 §5.4), sampled boundary layer at "
        "1 s, no reference feed-forward (the law as printed). Scale: the stated PCF 1 km and the "
        "0.5 km that the spec author found to match Table 3.4.\n\n";
  write_ch3_table(md, ch3, true);
  md << "Where they differ: ours / thesis is " << ratio_range(ch3, &Ch3Case::km1, true)
     << " at 1 km, " << ratio_range(ch3, &Ch3Case::km05, true) << " at 0.5 km and "
     << ratio_range(ch3, &Ch3Case::km05_ff, true)
     << " with the feed-forward. The errors are set by the sampled boundary layer "
        "(delta_s = g T_s at 1 s, controllers/formation/underactuated_formation.hpp): the printed law "
        "leaves the reference rate Lambda dX_d to the switching term, which then holds S about "
        "T_s |Lambda dX_d| off zero (metres); the feed-forward column adds Lambda dX_d (lab "
        "addition) and shows how much of the error that is. The thesis' e_z of 1e-10 m is "
        "below what a 1 s sampled loop on this model can show. No gain was tuned: Table 3.2 "
        "(corrected reading) for every run.\n\n";
  md << "## Table 3.4: Delta V per orbit (same runs)\n\n";
  write_ch3_table(md, ch3, false);
  md << "Ours / thesis: " << ratio_range(ch3, &Ch3Case::km1, false) << " at the stated 1 km, "
     << ratio_range(ch3, &Ch3Case::km05, false) << " at 0.5 km, "
     << ratio_range(ch3, &Ch3Case::km05_ff, false)
     << " at 0.5 km with the feed-forward: the 0.5 km formation is the closer reading "
        "(spec ch3 §12 found the same).\n\n";
  const double noI = ch3[0].km05.total_delta_v_per_orbit_m_s();
  const double noII = ch3[1].km05.total_delta_v_per_orbit_m_s();
  md << "Case I cheaper than Case II without disturbance (thesis: 59.5 % lower total): "
     << yes_no(noI < noII) << ", " << percent(1.0 - noI / noII) << " lower at 0.5 km, "
     << percent(1.0 - ch3[0].km1.total_delta_v_per_orbit_m_s() /
                          ch3[1].km1.total_delta_v_per_orbit_m_s())
     << " at 1 km.\n\n";

}

// The abstract's fuel claim and Figs. 3.12-3.13, against the fully actuated baselines.
void write_against_baselines(std::ostream& md, const std::filesystem::path& out_md, Runner& runner,
                             const std::vector<Ch3Case>& ch3) {
  md << "## The abstract's claim: more than 60 % fuel saved against a fully actuated formation\n\n"
        "Metric: total Delta V per orbit (sum over the axes of the 10-orbit average of the "
        "integral of |u|/m_f). Scenario: S1 (circular leader, no disturbance, on the reference "
        "from Eq. 3.55, 10 orbits) for both. Underactuated: Case I, Table 3.2 corrected. "
        "Baselines: the chapter 2 laws with all three thrusters, lab gains, 0.1 s loop.\n\n";
  const std::vector<Baseline> baselines = run_baselines(runner, ch3);
  write_fuel_claim(md, ch3, baselines);
  md << "## Figs. 3.12 and 3.13: control effort J of Eq. 3.56\n\n"
        "J = integral over the 10 orbits of u_fx^2 + u_fy^2 + u_fz^2, with u_f the specific force "
        "(thrust / m_f, m/s^2), in m^2/s^3. The thesis prints no value of J, only the orderings "
        "below, and its fully actuated controller (gains picked for steady-state errors similar "
        "to Cases I and II) is not specified (spec ch3 §9.3); the baselines here are the "
        "chapter 2 laws above, which hold far smaller errors than Cases I and II (the max |e| "
        "columns), so they are not the thesis' comparison. Same runs as Tables 3.3-3.4; the "
        "fully actuated laws have no feed-forward variant (they track the reference rate "
        "already), so the last column compares against their 0.5 km runs.\n\n";
  write_control_effort(md, ch3, baselines);
  write_effort_figures(md, out_md, ch3, baselines);

}

int write_report(const ReportOptions& o) {
  const std::filesystem::path out_dir = std::filesystem::path(o.out).parent_path();
  if (!out_dir.empty() && !std::filesystem::is_directory(out_dir)) {
    throw std::runtime_error("cannot write " + o.out + ": no directory " + out_dir.string());
  }
  Runner runner(o.config_dir);
  const auto start = std::chrono::steady_clock::now();
  std::vector<Ch2Case> ch2 = chapter2_cases();
  run_chapter2(runner, ch2);
  std::vector<Ch3Case> ch3 = chapter3_cases();
  run_chapter3(runner, ch3);

  std::ostringstream md;
  md << "# Formation flying results (thesis chapters 2 and 3)\n\n"
        "Generated by `hilstation report formation --out docs/results-formation.md` from the "
        "session files `config/formation_*.toml`; do not edit by hand. Commentary: "
        "docs/formation.md; deviations: docs/thesis-deviations.md.\n\n";
  write_chapter2(md, ch2);
  write_chapter3(md, ch3);
  write_against_baselines(md, o.out, runner, ch3);
  md << "## Every scenario file\n\nEach file as `hilstation simulate` runs it (steady-state "
        "window and band from its [metrics]; speed: docs/performance.md). The 1 km offsets (N1, "
        "N2, S5) and the thesis' fault windows on the elliptic orbit (F1-F3) lose the formation: "
        "see docs/thesis-deviations.md.\n\n";
  write_scenarios(md, runner);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "all runs: %.1f s\n", wall_s);

  std::ofstream out(o.out);
  if (!out) throw std::runtime_error("cannot write " + o.out);
  out << md.str();
  std::fprintf(stderr, "wrote %s\n", o.out.c_str());
  return 0;
}

}  // namespace

void add_report_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ReportOptions>();
  auto* cmd = app.add_subcommand("report", "Regenerate a results file by running its scenarios");
  cmd->add_option("what", o->what, "Which results: formation")
      ->required()
      ->check(CLI::IsMember({"formation"}));
  cmd->add_option("--out", o->out, "Markdown file to write (default docs/results-formation.md)");
  cmd->add_option("--config-dir", o->config_dir, "Where the formation_*.toml files are")
      ->check(CLI::ExistingDirectory);
  cmd->callback([o, &exit_code] { exit_code = write_report(*o); });
}

}  // namespace hilstation::daemon
