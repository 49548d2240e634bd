#include "daemon/campaign/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>

#include "daemon/results/plot.hpp"

namespace hilstation::daemon {

namespace {

const Rgb kPass{44, 160, 44};
const Rgb kFail{214, 39, 40};

std::string fmt(const char* format, double v) {
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

std::string percent(double fraction) { return fmt("%.1f %%", 100.0 * fraction); }

std::string interval(const PassRate& r) {
  return fmt("%.1f", 100.0 * r.lo) + "-" + fmt("%.1f %%", 100.0 * r.hi);
}

std::string range_text(const DrawRange& r, const char* unit, const char* format = "%g") {
  const std::string u = *unit ? std::string(" ") + unit : "";
  return r.lo == r.hi ? fmt(format, r.lo) + u : fmt(format, r.lo) + " to " + fmt(format, r.hi) + u;
}

std::string law_name(const std::string& law) { return law == "pd" ? "PD" : "FT adaptive SMC"; }

std::vector<std::string> configurations_of(const CampaignResult& result) {
  std::vector<std::string> names;
  for (const CaseResult& r : result.cases) {
    if (std::find(names.begin(), names.end(), r.c.configuration) == names.end()) {
      names.push_back(r.c.configuration);
    }
  }
  return names;
}

// The fault's size on the envelope's y axis: the value for scale and bias, the wheel for the
// kinds without a value.
double size_of(const CaseResult& r) {
  return r.c.fault_kind == "scale" || r.c.fault_kind == "bias" ? r.c.fault_value
                                                               : static_cast<double>(r.c.fault_wheel);
}

// A drawn range with room for the markers at its ends: every panel shows the whole range drawn,
// so two panels compare at a glance.
std::pair<double, double> padded(const DrawRange& r) {
  const double pad = r.hi > r.lo ? 0.04 * (r.hi - r.lo) : 0.5;
  return {r.lo - pad, r.hi + pad};
}

constexpr double kMaxWheels = 4.0;

std::string size_label(const std::string& kind) {
  if (kind == "scale") return "effectiveness G";
  if (kind == "bias") return "bias [V]";
  return "wheel";
}

Figure independent_axes(std::string title) {
  Figure fig;
  fig.title = std::move(title);
  fig.share_x = false;
  return fig;
}

Series markers(std::string label, Rgb color, Marker marker) {
  Series s;
  s.label = std::move(label);
  s.color = color;
  s.line_width_px = 0;
  s.marker = marker;
  return s;
}

std::filesystem::path write_png(const std::filesystem::path& prefix, const std::string& name,
                                const Figure& figure) {
  const std::filesystem::path file = prefix.parent_path() / (prefix.filename().string() + name);
  std::string error;
  if (!write_figure_png(file, figure, &error)) throw std::runtime_error(error);
  return file;
}

std::filesystem::path envelope_figure(const CampaignConfig& campaign, const CampaignResult& result,
                                      const std::string& configuration,
                                      const std::filesystem::path& prefix) {
  Figure fig = independent_axes(campaign.name + ": envelope on " + configuration +
                                " (pass o, fail x; fault size against onset)");
  for (const std::string& law : campaign.laws) {
    for (const std::string& kind : campaign.fault.kinds) {
      if (kind == "none") continue;
      Series pass = markers("pass", kPass, Marker::Circle);
      Series fail = markers("fail", kFail, Marker::Cross);
      for (const CaseResult& r : result.cases) {
        if (r.c.configuration != configuration || r.c.law != law || r.c.fault_kind != kind ||
            r.status == "missing") {
          continue;
        }
        Series& s = r.passed ? pass : fail;
        s.x.push_back(r.c.fault_onset_s);
        s.y.push_back(size_of(r));
      }
      Subplot sp;
      sp.title = law_name(law) + ", wheel " + kind;
      sp.y_label = size_label(kind);
      sp.x_label = "fault onset [s]";
      sp.series = {pass, fail};
      sp.x_range = padded(campaign.fault.onset_s);
      sp.y_range = kind == "scale"  ? padded(campaign.fault.scale)
                   : kind == "bias" ? padded(campaign.fault.bias_V)
                                    : std::pair{0.5, kMaxWheels + 0.5};
      fig.subplots.push_back(std::move(sp));
    }
  }
  return write_png(prefix, "envelope-" + configuration + ".png", fig);
}

// One panel per stratum dimension: a marker at each law's pass rate, its Wilson interval as a
// vertical bar, the laws side by side around each category.
std::filesystem::path pass_rate_figure(const CampaignConfig& campaign, const CampaignResult& result,
                                       const std::filesystem::path& prefix) {
  Figure fig = independent_axes(campaign.name + ": pass rate per stratum (95 % Wilson interval)");
  for (const std::string dimension : {"configuration", "fault_kind"}) {
    std::vector<std::string> categories;
    for (const auto& [key, rate] : result.strata.at("law/" + dimension)) {
      const std::string value = key.substr(key.find('/') + 1);
      if (std::find(categories.begin(), categories.end(), value) == categories.end()) {
        categories.push_back(value);
      }
    }
    Subplot sp;
    sp.title = dimension == std::string("fault_kind") ? "by fault kind" : "by wheel layout";
    sp.y_label = "pass rate [%]";
    sp.x_label = "";
    sp.y_range = std::pair{-4.0, 104.0};  // a marker at 0 or 100 % stays whole
    sp.x_categories = categories;
    const double n_laws = static_cast<double>(campaign.laws.size());
    for (std::size_t l = 0; l < campaign.laws.size(); ++l) {
      const std::string& law = campaign.laws[l];
      const double offset = (static_cast<double>(l) - (n_laws - 1.0) / 2.0) * 0.12;
      Series rate = markers(law_name(law), palette_color(l), Marker::Circle);
      Series bars;  // the intervals: one segment per category, NaN between them
      bars.color = palette_color(l);
      const auto& rates = result.strata.at("law/" + dimension);
      for (std::size_t k = 0; k < categories.size(); ++k) {
        const auto it = rates.find(law + "/" + categories[k]);
        if (it == rates.end()) continue;
        const double x = static_cast<double>(k) + 1.0 + offset;
        rate.x.push_back(x);
        rate.y.push_back(100.0 * it->second.rate);
        bars.x.insert(bars.x.end(), {x, x, NAN});
        bars.y.insert(bars.y.end(), {100.0 * it->second.lo, 100.0 * it->second.hi, NAN});
      }
      sp.series.push_back(std::move(rate));
      sp.series.push_back(std::move(bars));
    }
    fig.subplots.push_back(std::move(sp));
  }
  return write_png(prefix, "pass-rate.png", fig);
}

// The share of each law's cases settled by time t (the cases that never settled keep it below 1).
std::filesystem::path settling_figure(const CampaignConfig& campaign, const CampaignResult& result,
                                      const std::filesystem::path& prefix) {
  Subplot sp;
  sp.title = "settled into the ±" + fmt("%g", campaign.pass.band_deg) + "° band by time t";
  sp.y_label = "cases [%]";
  sp.x_label = "settling time [s]";
  sp.vlines = {campaign.pass.settling_limit_s};
  sp.vlines_label = "settling limit";
  sp.y_range = std::pair{0.0, 100.0};
  for (std::size_t l = 0; l < campaign.laws.size(); ++l) {
    std::vector<double> times;
    int ran = 0;
    for (const CaseResult& r : result.cases) {
      if (r.c.law != campaign.laws[l] || r.status == "missing") continue;
      ++ran;
      if (r.status == "ok" && r.settling_time_s) times.push_back(*r.settling_time_s);
    }
    std::sort(times.begin(), times.end());
    Series s;
    s.label = law_name(campaign.laws[l]);
    s.color = palette_color(l);
    s.x.push_back(0.0);
    s.y.push_back(0.0);
    for (std::size_t i = 0; i < times.size(); ++i) {  // a step at each case
      s.x.insert(s.x.end(), {times[i], times[i]});
      s.y.insert(s.y.end(), {100.0 * static_cast<double>(i) / ran, 100.0 * static_cast<double>(i + 1) / ran});
    }
    s.x.push_back(campaign.duration_s);
    s.y.push_back(ran > 0 ? 100.0 * static_cast<double>(times.size()) / ran : 0.0);
    sp.series.push_back(std::move(s));
  }
  Figure fig = independent_axes(campaign.name + ": settling time");
  fig.subplots.push_back(std::move(sp));
  return write_png(prefix, "settling.png", fig);
}

std::string rate_row(const std::string& name, const PassRate& r) {
  return "| " + name + " | " + std::to_string(r.cases) + " | " + std::to_string(r.passes) + " | " +
         percent(r.rate) + " | " + interval(r) + " |\n";
}

std::string strata_table(const CampaignResult& result, const std::string& dimension,
                         const std::string& heading) {
  std::string t = "| " + heading + " | cases | passes | pass rate | 95 % interval |\n|---|---:|---:|---:|---|\n";
  for (const auto& [value, rate] : result.strata.at(dimension)) t += rate_row(value, rate);
  return t;
}

// How two laws compare, said from their intervals: apart, or not distinguishable with this
// many cases.
std::string comparison_sentence(const std::string& a, const PassRate& ra, const std::string& b,
                                const PassRate& rb) {
  const double d = 100.0 * (ra.rate - rb.rate);
  std::string s = law_name(a) + " passes " + percent(ra.rate) + " (" + interval(ra) + "), " +
                  law_name(b) + " " + percent(rb.rate) + " (" + interval(rb) + "): ";
  if (ra.lo > rb.hi || rb.lo > ra.hi) {
    s += law_name(d > 0 ? a : b) + " is ahead by " + fmt("%.1f", std::abs(d)) +
         " points, and the two 95 % intervals do not overlap.";
  } else {
    s += "a difference of " + fmt("%.1f", d) +
         " points, inside the overlap of the two 95 % intervals: not distinguishable with " +
         std::to_string(ra.cases + rb.cases) + " cases.";
  }
  return s;
}

// Paired: the same draw on the same layout, one case per law.
std::string paired_sentence(const CampaignConfig& campaign, const CampaignResult& result) {
  if (campaign.laws.size() != 2) return "";
  const std::string& a = campaign.laws[0];
  const std::string& b = campaign.laws[1];
  int both = 0, neither = 0, only_a = 0, only_b = 0;
  std::map<std::pair<int, std::string>, std::map<std::string, bool>> seen;
  for (const CaseResult& r : result.cases) {
    if (r.status != "missing") seen[{r.c.draw, r.c.configuration}][r.c.law] = r.passed;
  }
  for (const auto& [key, laws] : seen) {
    if (laws.size() != 2) continue;
    const bool pa = laws.at(a), pb = laws.at(b);
    both += pa && pb;
    neither += !pa && !pb;
    only_a += pa && !pb;
    only_b += !pa && pb;
  }
  return "Paired on the same fault, conditions and layout (" + std::to_string(both + neither + only_a + only_b) +
         " pairs): both pass " + std::to_string(both) + ", neither " + std::to_string(neither) +
         ", only " + law_name(a) + " " + std::to_string(only_a) + ", only " + law_name(b) + " " +
         std::to_string(only_b) + ".";
}

std::string relative_link(const std::filesystem::path& figure, const std::filesystem::path& report) {
  return std::filesystem::relative(figure, report.parent_path()).generic_string();
}

}  // namespace

std::vector<std::filesystem::path> write_campaign_report(const CampaignConfig& campaign,
                                                         const CampaignResult& result,
                                                         const CampaignReportFiles& files) {
  if (!files.figure_prefix.parent_path().empty()) {
    std::filesystem::create_directories(files.figure_prefix.parent_path());
  }
  std::vector<std::filesystem::path> figures;
  for (const std::string& configuration : configurations_of(result)) {
    figures.push_back(envelope_figure(campaign, result, configuration, files.figure_prefix));
  }
  figures.push_back(pass_rate_figure(campaign, result, files.figure_prefix));
  figures.push_back(settling_figure(campaign, result, files.figure_prefix));

  const FaultDraws& f = campaign.fault;
  const ConditionDraws& d = campaign.conditions;
  std::string kinds;
  for (const auto& k : f.kinds) kinds += (kinds.empty() ? "" : ", ") + k;
  std::string md = "# Campaign " + campaign.name + "\n\n";
  md += "Generated by `" + files.command + "` from " + std::to_string(campaign.cases) +
        " cases (seed " + std::to_string(campaign.seed) + "), each a `hilstation simulate` of " +
        fmt("%g", campaign.duration_s) +
        " s: the same session code as a HIL run, with the boards emulated in process behind "
        "the radio model. Do not edit: rerun the command.\n\n";
  md += "## What varied\n\n";
  md += "* one wheel fault per case, kind drawn from " + kinds + ", on a wheel drawn among the "
        "layout's; effectiveness " + range_text(f.scale, "") + ", bias " + range_text(f.bias_V, "V") +
        ", onset " + range_text(f.onset_s, "s") +
        (f.length_s ? ", lasting " + range_text(*f.length_s, "s") : ", lasting to the end") + "\n";
  md += "* frame loss " + range_text(d.loss, "") + " and byte corruption " + range_text(d.corrupt, "") +
        " each way" + (d.latency_ms ? ", latency " + range_text(*d.latency_ms, "ms") : "") + "\n";
  md += "* body inertia x " + range_text(d.inertia_scale, "") + " and wheel motor constants x " +
        range_text(d.motor_constant_scale, "") + " against the law's model" +
        (d.tach_noise_rad_s ? ", tachometer noise " + range_text(*d.tach_noise_rad_s, "rad/s") : "") +
        (d.initial_angle_deg ? ", initial eigenaxis angle " + range_text(*d.initial_angle_deg, "deg") +
                                   " about a random axis"
                             : "") + "\n";
  md += "* every draw runs once on each (layout, law) pair: ";
  for (std::size_t i = 0; i < campaign.sessions.size(); ++i) {
    md += (i ? ", " : "") + campaign.sessions[i].source.stem().string();
  }
  md += " x ";
  for (std::size_t i = 0; i < campaign.laws.size(); ++i) md += (i ? ", " : "") + law_name(campaign.laws[i]);
  md += "\n\n## Pass criteria\n\n";
  md += "A case passes when it runs to its end without a safe stop, its attitude error is inside ±" +
        fmt("%g", campaign.pass.band_deg) + "° on every axis from " +
        fmt("%g", campaign.pass.settling_limit_s) + " s at the latest to the end, and its largest "
        "|angle| over the last 10 s is at most " +
        fmt("%g", campaign.pass.tail_limit_deg.value_or(campaign.pass.band_deg)) + "°.\n\n";

  md += "## Result\n\n";
  int ran = 0;
  std::string outcome_list;
  for (const auto& [status, n] : result.statuses) {
    if (status != "missing") ran += n;
    outcome_list += (outcome_list.empty() ? "" : ", ") + status + " " + std::to_string(n);
  }
  md += std::to_string(ran) + " of " + std::to_string(campaign.cases) + " cases ran (" + outcome_list +
        "); " + std::to_string(result.overall.passes) + " passed: " + percent(result.overall.rate) +
        " (95 % Wilson interval " + interval(result.overall) + ").\n\n";
  const auto& by_law = result.strata.count("law") ? result.strata.at("law") : std::map<std::string, PassRate>{};
  if (campaign.laws.size() == 2 && by_law.count(campaign.laws[0]) && by_law.count(campaign.laws[1])) {
    md += comparison_sentence(campaign.laws[0], by_law.at(campaign.laws[0]), campaign.laws[1],
                              by_law.at(campaign.laws[1])) + " " + paired_sentence(campaign, result) + "\n\n";
  }
  if (result.strata.count("law/fault_kind")) {
    for (const std::string& law : campaign.laws) {
      const auto& kinds_of = result.strata.at("law/fault_kind");
      if (const auto it = kinds_of.find(law + "/none"); it != kinds_of.end()) {
        md += "Without a fault, " + law_name(law) + " passes " + std::to_string(it->second.passes) +
              " of " + std::to_string(it->second.cases) + " cases (" + percent(it->second.rate) + ").\n";
      }
    }
    md += "\n";
  }
  if (!result.strata.empty()) {
    md += strata_table(result, "law", "law") + "\n";
    md += strata_table(result, "law/configuration", "law / layout") + "\n";
    md += strata_table(result, "law/fault_kind", "law / fault kind") + "\n";
    md += strata_table(result, "target", "faulty wheel") + "\n";
  }
  md += "Why the cases that did not pass failed:\n\n| law | verdict | cases |\n|---|---|---:|\n";
  for (const std::string& law : campaign.laws) {
    std::map<std::string, int> verdicts;
    for (const CaseResult& r : result.cases) {
      if (r.c.law == law && !r.passed && r.status != "missing") ++verdicts[r.verdict];
    }
    for (const auto& [verdict, n] : verdicts) {
      md += "| " + law_name(law) + " | " + verdict + " | " + std::to_string(n) + " |\n";
    }
  }
  md += "\nSettling time of the cases that settled, and the largest |angle| over the last 10 s "
        "(nearest-rank percentiles):\n\n| law | settled | settling p50 | p90 | max | tail p50 | tail p95 |\n"
        "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const std::string& law : campaign.laws) {
    const LawDistributions spread = law_distributions(result, law);
    const std::vector<double>& s = spread.settling_time_s;
    const std::vector<double>& t = spread.tail_deg;
    const auto p = [](const std::vector<double>& v, double q, const char* format) {
      return v.empty() ? std::string("-") : fmt(format, percentile(v, q));
    };
    md += "| " + law_name(law) + " | " + std::to_string(s.size()) + " | " + p(s, 50, "%.2f s") + " | " +
          p(s, 90, "%.2f s") + " | " + p(s, 100, "%.2f s") + " | " + p(t, 50, "%.3f°") + " | " +
          p(t, 95, "%.3f°") + " |\n";
  }
  md += "\n## Figures\n\n";
  for (const auto& figure : figures) {
    md += "![" + figure.stem().string() + "](" + relative_link(figure, files.report) + ")\n\n";
  }
  std::ofstream out(files.report);
  out << md;
  if (!out.flush()) throw std::runtime_error("cannot write " + files.report.string());
  return figures;
}

}  // namespace hilstation::daemon
