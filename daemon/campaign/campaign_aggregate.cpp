#include "daemon/campaign/campaign_aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "daemon/campaign/case_runner.hpp"

namespace hilstation::daemon {

namespace {

using nlohmann::ordered_json;

std::optional<double> number_at(const nlohmann::json& j, const char* table, const char* key) {
  if (!j.contains(table) || !j[table].contains(key) || !j[table][key].is_number()) return std::nullopt;
  return j[table][key].get<double>();
}

// The verdict of a case that ran to a summary, by the campaign's [pass] criteria.
void judge(const CampaignConfig& campaign, const nlohmann::json& summary, CaseResult& r) {
  r.settling_time_s = number_at(summary, "attitude", "settling_time_s");
  r.tail_deg = number_at(summary, "attitude", "max_abs_euler_deg_tail");
  r.chatter_index = number_at(summary, "attitude", "chatter_index");
  const std::string stop = summary.contains("safe_stop") ? summary["safe_stop"].value("reason", "") : "";
  const double tail_limit = campaign.pass.tail_limit_deg.value_or(campaign.pass.band_deg);
  if (stop != "completed") {
    r.verdict = "safe stop (" + stop + ")";
  } else if (!r.settling_time_s) {
    r.verdict = "never settled";
  } else if (*r.settling_time_s > campaign.pass.settling_limit_s) {
    r.verdict = "settled late";
  } else if (!r.tail_deg || *r.tail_deg > tail_limit) {
    r.verdict = "tail above limit";
  } else {
    r.verdict = "pass";
    r.passed = true;
  }
}

CaseResult case_result(const CampaignConfig& campaign, const std::filesystem::path& out_dir, int i) {
  CaseResult r;
  r.c = campaign_case(campaign, i);
  const std::filesystem::path dir = case_directory(out_dir, i);
  const auto outcome = read_case_outcome(dir);
  if (!outcome) {
    r.status = r.verdict = "missing";
    return r;
  }
  r.status = outcome->status;
  r.wall_s = outcome->wall_s;
  if (r.status != "ok") {
    r.verdict = r.status;
    return r;
  }
  std::ifstream in(dir / "summary.json");
  const auto summary = nlohmann::json::parse(in, nullptr, false);
  if (summary.is_discarded()) {
    r.status = r.verdict = "failed";  // an "ok" whose summary cannot be read is not a result
    return r;
  }
  judge(campaign, summary, r);
  return r;
}

ordered_json rate_json(const PassRate& r) {
  return {{"cases", r.cases}, {"passes", r.passes}, {"pass_rate", r.rate},
          {"wilson_95", {r.lo, r.hi}}};
}

ordered_json optional_number(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? ordered_json(*v) : ordered_json(nullptr);
}

ordered_json distribution_json(const std::vector<double>& values) {
  ordered_json j{{"count", values.size()}};
  for (const auto& [name, p] : {std::pair{"p50", 50.0}, {"p90", 90.0}, {"p95", 95.0}, {"p99", 99.0},
                                {"max", 100.0}}) {
    j[name] = values.empty() ? ordered_json(nullptr) : ordered_json(percentile(values, p));
  }
  return j;
}

std::string target_of(const CampaignCase& c) {
  return c.fault_wheel > 0 ? "wheel" + std::to_string(c.fault_wheel) : "none";
}

}  // namespace

PassRate wilson_interval(int passes, int cases, double z) {
  PassRate r{.cases = cases, .passes = passes};
  if (cases <= 0) return r;
  const double n = cases;
  const double p = passes / n;
  const double z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z / (1.0 + z2 / n) * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  r.rate = p;
  r.lo = std::max(0.0, centre - half);
  r.hi = std::min(1.0, centre + half);
  return r;
}

LawDistributions law_distributions(const CampaignResult& result, const std::string& law) {
  LawDistributions d;
  for (const CaseResult& r : result.cases) {
    if (r.c.law != law || r.status != "ok") continue;
    if (r.settling_time_s) d.settling_time_s.push_back(*r.settling_time_s);
    if (r.tail_deg && std::isfinite(*r.tail_deg)) d.tail_deg.push_back(*r.tail_deg);
  }
  return d;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

CampaignResult aggregate_campaign(const CampaignConfig& campaign,
                                  const std::filesystem::path& out_dir) {
  CampaignResult result;
  std::map<std::string, std::map<std::string, std::pair<int, int>>> counts;  // passes, cases
  int ran = 0, passes = 0;
  for (int i = 0; i < campaign.cases; ++i) {
    CaseResult r = case_result(campaign, out_dir, i);
    ++result.statuses[r.status];
    if (r.status != "missing") {
      ++ran;
      passes += r.passed ? 1 : 0;
      const std::string target = target_of(r.c);
      for (const auto& [dimension, value] :
           {std::pair<std::string, std::string>{"law", r.c.law},
            {"configuration", r.c.configuration},
            {"fault_kind", r.c.fault_kind},
            {"target", target},
            {"law/configuration", r.c.law + "/" + r.c.configuration},
            {"law/fault_kind", r.c.law + "/" + r.c.fault_kind}}) {
        auto& [p, n] = counts[dimension][value];
        p += r.passed ? 1 : 0;
        ++n;
      }
    }
    result.cases.push_back(std::move(r));
  }
  result.overall = wilson_interval(passes, ran);
  for (const auto& [dimension, values] : counts) {
    for (const auto& [value, pn] : values) {
      result.strata[dimension][value] = wilson_interval(pn.first, pn.second);
    }
  }
  return result;
}

nlohmann::ordered_json campaign_json(const CampaignConfig& campaign, const CampaignResult& result) {
  ordered_json j;
  j["campaign"] = campaign.name;
  j["seed"] = campaign.seed;
  j["cases"] = campaign.cases;
  ordered_json sessions = ordered_json::array();
  for (const auto& s : campaign.sessions) sessions.push_back(s.source.stem().string());
  j["sessions"] = sessions;
  j["laws"] = campaign.laws;
  j["duration_s"] = campaign.duration_s;
  j["pass_criteria"] = {
      {"band_deg", campaign.pass.band_deg},
      {"settling_limit_s", campaign.pass.settling_limit_s},
      {"tail_limit_deg", campaign.pass.tail_limit_deg.value_or(campaign.pass.band_deg)},
      {"safe_stop", "none (a safe stop fails the case)"}};
  ordered_json statuses;
  for (const char* s : {"ok", "failed", "crashed", "timeout", "missing"}) {
    const auto it = result.statuses.find(s);
    statuses[s] = it == result.statuses.end() ? 0 : it->second;
  }
  j["outcomes"] = statuses;
  j["overall"] = rate_json(result.overall);
  ordered_json strata;
  for (const auto& [dimension, values] : result.strata) {
    for (const auto& [value, rate] : values) strata[dimension][value] = rate_json(rate);
  }
  j["strata"] = strata;

  ordered_json settling, tail, verdicts;
  for (const std::string& law : campaign.laws) {
    const LawDistributions d = law_distributions(result, law);
    settling[law] = distribution_json(d.settling_time_s);
    tail[law] = distribution_json(d.tail_deg);
  }
  for (const CaseResult& r : result.cases) {
    auto& v = verdicts[r.c.law][r.verdict];
    v = v.is_null() ? 1 : v.get<int>() + 1;
  }
  j["settling_time_s"] = settling;
  j["tail_deg"] = tail;
  j["verdicts"] = verdicts;

  ordered_json not_ok = ordered_json::array();
  for (const CaseResult& r : result.cases) {
    if (r.status == "ok" || r.status == "missing") continue;
    not_ok.push_back({{"case", r.c.index}, {"status", r.status},
                      {"outcome", "cases/" + case_directory_name(r.c.index) + "/outcome.json"}});
  }
  j["not_ok"] = not_ok;

  ordered_json cases = ordered_json::array();
  for (const CaseResult& r : result.cases) {
    cases.push_back({{"case", r.c.index},
                     {"draw", r.c.draw},
                     {"configuration", r.c.configuration},
                     {"law", r.c.law},
                     {"fault", r.c.fault ? ordered_json(*r.c.fault) : ordered_json(nullptr)},
                     {"loss", r.c.loss},
                     {"inertia_scale", r.c.inertia_scale},
                     {"motor_constant_scale", r.c.motor_constant_scale},
                     {"status", r.status},
                     {"verdict", r.verdict},
                     {"settling_time_s", optional_number(r.settling_time_s)},
                     {"tail_deg", optional_number(r.tail_deg)},
                     {"chatter_index", optional_number(r.chatter_index)}});
  }
  j["case_results"] = cases;

  std::vector<double> walls;
  double total = 0.0;
  for (const CaseResult& r : result.cases) {
    if (r.status == "missing") continue;
    walls.push_back(r.wall_s);
    total += r.wall_s;
  }
  j["timing"] = {{"case_wall_s", distribution_json(walls)}, {"case_wall_s_total", total}};
  return j;
}

}  // namespace hilstation::daemon
