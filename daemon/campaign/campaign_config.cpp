// Reading a campaign file with the session files' checker: unknown keys and bad values refused
// with file and line, every problem at once.

#include "daemon/campaign/campaign_config.hpp"

#include <algorithm>

#include "daemon/campaign/slurm_engine.hpp"
#include "daemon/config/toml_checker.hpp"

namespace hilstation::daemon {

namespace {

void range(TomlChecker& t, const std::string& table, const std::string& key, DrawRange& out,
           double min, double max) {
  std::vector<double> v{out.lo, out.hi};
  const std::size_t errors = t.error_count();
  t.numbers(table, key, v, min, max, 2, 2);
  if (t.error_count() != errors) return;
  t.check(v[0] <= v[1], table, key, table + "." + key + " must be [low, high] with low <= high");
  out = {v[0], v[1]};
}

void optional_range(TomlChecker& t, const std::string& table, const std::string& key,
                    std::optional<DrawRange>& out, double min, double max) {
  if (t.find(table, key) == nullptr) return;
  DrawRange r;
  range(t, table, key, r, min, max);
  out = r;
}

void check_members(TomlChecker& t, const std::string& table, const std::string& key,
                   const std::vector<std::string>& values, const std::vector<std::string>& allowed) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  t.check(!values.empty(), table, key, table + "." + key + " must name at least one of " + list);
  for (const auto& v : values) {
    t.check(std::find(allowed.begin(), allowed.end(), v) != allowed.end(), table, key,
            table + "." + key + ": \"" + v + "\" is not one of " + list);
  }
}

void campaign_keys(TomlChecker& t, CampaignConfig& c) {
  t.string("campaign", "name", c.name);
  t.check(!c.name.empty() && c.name.find('/') == std::string::npos, "campaign", "name",
          "campaign.name = \"" + c.name + "\" must be a non-empty file name (no '/')");
  std::vector<std::string> sessions;
  t.strings("campaign", "sessions", sessions, "RWA session files, relative to this file");
  t.check(!sessions.empty(), "campaign", "sessions",
          "campaign.sessions must name at least one RWA session file");
  for (const auto& s : sessions) {
    const std::filesystem::path p(s);
    RwaConfig session;
    session.source = p.is_absolute() ? p : std::filesystem::absolute(c.source).parent_path() / p;
    t.check(std::filesystem::is_regular_file(session.source), "campaign", "sessions",
            "campaign.sessions: " + session.source.string() + " does not exist");
    c.sessions.push_back(session);
  }
  t.strings("campaign", "laws", c.laws);
  check_members(t, "campaign", "laws", c.laws, {"smc", "pd"});
  t.number("campaign", "cases", c.cases, 1, 1000000);
  double seed = static_cast<double>(c.seed);
  t.number("campaign", "seed", seed, 0.0, 9007199254740991.0);  // an integer a double holds
  c.seed = static_cast<std::uint64_t>(seed);
  t.number("campaign", "duration_s", c.duration_s, 1.0, 86400.0, "s");
  t.number("campaign", "case_timeout_s", c.case_timeout_s, 1.0, 86400.0, "s");
  t.boolean("campaign", "keep_telemetry", c.keep_telemetry);
  t.boolean("campaign", "keep_figures", c.keep_figures);

  PassCriteria& p = c.pass;
  t.number("pass", "band_deg", p.band_deg, 0.001, 90.0, "deg");
  t.number("pass", "settling_limit_s", p.settling_limit_s, 0.0, 86400.0, "s");
  t.optional_number("pass", "tail_limit_deg", p.tail_limit_deg, 0.0, 180.0);
  t.check(p.settling_limit_s <= c.duration_s, "pass", "settling_limit_s",
          "pass.settling_limit_s must not exceed campaign.duration_s");

  FaultDraws& f = c.fault;
  t.strings("fault", "kinds", f.kinds);
  check_members(t, "fault", "kinds", f.kinds, {"none", "fail", "scale", "bias", "stuck"});
  range(t, "fault", "scale", f.scale, 0.0, 1.0);
  range(t, "fault", "bias_v", f.bias_V, -5.0, 5.0);
  range(t, "fault", "onset_s", f.onset_s, 0.0, 86400.0);
  optional_range(t, "fault", "length_s", f.length_s, 0.0, 86400.0);

  ConditionDraws& d = c.conditions;
  range(t, "link", "loss", d.loss, 0.0, 0.5);
  range(t, "link", "corrupt", d.corrupt, 0.0, 0.1);
  optional_range(t, "link", "latency_ms", d.latency_ms, 0.0, 1000.0);
  range(t, "plant", "inertia_scale", d.inertia_scale, 0.5, 2.0);
  range(t, "plant", "motor_constant_scale", d.motor_constant_scale, 0.5, 2.0);
  optional_range(t, "plant", "tach_noise_rad_s", d.tach_noise_rad_s, 0.0, 100.0);
  optional_range(t, "plant", "initial_angle_deg", d.initial_angle_deg, 0.0, 180.0);

  SlurmOptions& s = c.slurm;
  t.string("slurm", "partition", s.partition);
  t.string("slurm", "account", s.account);
  t.string("slurm", "time_limit", s.time_limit);
  try {
    (void)parse_slurm_time_limit(s.time_limit);
  } catch (const std::invalid_argument& e) {
    t.check(false, "slurm", "time_limit", e.what());
  }
  t.number("slurm", "cases_per_task", s.cases_per_task, 1, 100000);
  t.number("slurm", "max_parallel", s.max_parallel, 0, 100000);
  t.strings("slurm", "setup", s.setup);
  t.strings("slurm", "sbatch_options", s.sbatch_options);
}

}  // namespace

CampaignConfig load_campaign_config(const std::filesystem::path& path) {
  CampaignConfig c = load_session_file(path, CampaignConfig{}, campaign_keys);
  c.source = std::filesystem::absolute(c.source);
  for (RwaConfig& session : c.sessions) {  // a typo in a session file stops the campaign here
    if (const std::string kind = session_kind(session.source); kind != "rwa") {
      throw ConfigError(path.string() + ": campaign.sessions: " + session.source.string() +
                        " is a " + kind + " session; a campaign runs RWA sessions only");
    }
    session = load_rwa_config(session.source);
    if (session.plant != SessionPlant::Hil) {
      throw ConfigError(path.string() + ": campaign.sessions: " + session.source.string() +
                        " is a numerical study; a campaign runs HIL sessions offline");
    }
  }
  return c;
}

}  // namespace hilstation::daemon
