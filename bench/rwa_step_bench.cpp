// Step-size study of the RWA session's spacecraft model (docs/performance.md, "simulate speed"):
// the same `simulate` sessions (the three layouts fault-free, orthogonal3 with Eq. 4.68 and
// standard4 with Eq. 4.69, 60 s, in process, telemetry on) with the spacecraft's RK4 step at
// each of --steps-ms, each compared with the first (the reference): the largest difference over
// the run of the Euler angles and of the wheel speeds the session read, and of the summary's
// attitude metrics. A last row per session repeats the reference with the initial attitude
// moved by 1e-12 (q0 x component): what the closed loop makes of any perturbation that size,
// since the tachometer's quantum turns a change of a wheel speed across a rounding edge into a
// whole quantum. --smooth turns the tachometer's quantum and noise off, so that the differences
// are the integrator's. Then the model alone (open loop): the reference run's recorded
// reaction torques and wheel speeds, cycle by cycle, through the spacecraft model at each step,
// against the finest step: the attitude angle between them and the body-rate difference, which
// is the integration error without the loop's response to it.
//   rwa_step_bench [--seconds S] [--steps-ms 1,2,5,10,20] [--smooth] [--out DIR]
//   rwa_step_bench --compare REF_RUN_DIR RUN_DIR   (two run directories of the same session)
// The second form compares runs of any two builds, e.g. before and after a model change.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/config/rwa_config.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/session/rwa/rwa_model.hpp"
#include "daemon/session/rwa/rwa_session.hpp"
#include "sim/common/quaternion.hpp"

namespace {

namespace fs = std::filesystem;
using namespace hilstation::daemon;

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  [[nodiscard]] std::vector<std::size_t> matching(const std::string& prefix) const {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i].rfind(prefix, 0) == 0) out.push_back(i);
    }
    return out;
  }
};

Table read_csv(const fs::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("no header in " + path.string());
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) t.columns.push_back(name);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::strtod(cell.c_str(), nullptr));
    t.rows.push_back(std::move(row));
  }
  return t;
}

double metric(const nlohmann::json& summary, const char* key) {
  const auto& v = summary["attitude"][key];
  return v.is_number() ? v.get<double>() : std::nan("");
}

// One line: the largest |difference| of the Euler angles (deg) and wheel speeds (rad/s) over the
// records both runs have, then the summaries' settling time, tail max, tail RMS, chatter index.
void compare(const fs::path& ref, const fs::path& run, const std::string& label) {
  const Table a = read_csv(ref / "telemetry.csv"), b = read_csv(run / "telemetry.csv");
  const auto largest = [&](const std::string& prefix) {
    double worst = 0.0;
    const auto cols = a.matching(prefix);
    for (std::size_t r = 0; r < std::min(a.rows.size(), b.rows.size()); ++r) {
      for (const std::size_t c : cols) worst = std::max(worst, std::abs(a.rows[r][c] - b.rows[r][c]));
    }
    return worst;
  };
  const auto sa = nlohmann::json::parse(std::ifstream(ref / "summary.json"));
  const auto sb = nlohmann::json::parse(std::ifstream(run / "summary.json"));
  std::printf("| %s | %zu / %zu | %.2e | %.2e |", label.c_str(), a.rows.size(), b.rows.size(),
              largest("euler_"), largest("wheel_speed_"));
  for (const char* key : {"settling_time_s", "max_abs_euler_deg_tail", "rms_euler_deg_tail", "chatter_index"}) {
    std::printf(" %.3g (%+.1e) |", metric(sb, key), metric(sb, key) - metric(sa, key));
  }
  std::printf("\n");
}

// The spacecraft of `cfg` driven open loop by the records of `t` (one row per control cycle:
// wheel speeds set and reaction torques held over the period, as RwaSession::read does), with
// the RK4 step step_s; the state after each cycle.
std::vector<hilstation::sim::SpacecraftState> replay(const RwaConfig& cfg, const Table& t, double step_s) {
  namespace sim = hilstation::sim;
  const auto A = hilstation::controllers::WheelDistribution::of(cfg.configuration);
  sim::SpacecraftParams params = spacecraft_params_of(cfg, A);
  params.inertia_B_kg_m2 *= cfg.inertia_scale;
  const sim::SpacecraftModel model(params);
  const Eigen::Vector3d qv0(cfg.q0_vector[0], cfg.q0_vector[1], cfg.q0_vector[2]);
  sim::SpacecraftState x = model.state_held_in_lvlh(
      sim::Quaternion(qv0.x(), qv0.y(), qv0.z(), std::sqrt(std::max(0.0, 1.0 - qv0.squaredNorm()))));
  const auto speeds = t.matching("wheel_speed_"), torques = t.matching("reaction_torque_");
  const double dt = 1.0 / cfg.rate_Hz;
  const int substeps = std::max(1, static_cast<int>(std::ceil(dt / step_s)));
  std::vector<sim::SpacecraftState> out;
  sim::SpacecraftInput input;
  input.drive = sim::WheelDrive::ReactionTorque;
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < speeds.size(); ++i) {
      x.wheel_speed_rad_s[static_cast<Eigen::Index>(i)] = row[speeds[i]];
      input.reaction_torque_Nm[static_cast<Eigen::Index>(i)] = row[torques[i]];
    }
    x = model.steps(row[0], x, input, dt / substeps, substeps);
    out.push_back(x);
  }
  return out;
}

void replay_study(const RwaConfig& cfg, const fs::path& ref, const std::vector<double>& steps_ms,
                  const std::string& session) {
  const Table t = read_csv(ref / "telemetry.csv");
  const auto finest = replay(cfg, t, steps_ms.front() * 1e-3);
  for (const double step_ms : steps_ms) {
    const auto run = replay(cfg, t, step_ms * 1e-3);
    double angle_deg = 0.0, rate = 0.0;
    for (std::size_t k = 0; k < run.size(); ++k) {
      const auto q = hilstation::sim::quat_error(run[k].q_BL, finest[k].q_BL);
      angle_deg = std::max(angle_deg, 2.0 * std::asin(std::min(1.0, q.head<3>().norm())) * 180.0 / M_PI);
      rate = std::max(rate, (run[k].omega_BI_B_rad_s - finest[k].omega_BI_B_rad_s).cwiseAbs().maxCoeff());
    }
    std::printf("| %s, model alone, %g ms | %.2e deg | %.2e rad/s |\n", session.c_str(), step_ms, angle_deg, rate);
  }
}

struct Case {
  const char* config;
  const char* scenario;  // "" fault-free
};

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60.0;
  std::vector<double> steps_ms{1, 2, 5, 10, 20};
  fs::path out = fs::temp_directory_path() / "hilstation-step-study";
  bool smooth = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--compare") == 0 && i + 2 < argc) {
      compare(argv[i + 1], argv[i + 2], fs::path(argv[i + 2]).filename().string());
      return 0;
    }
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else if (std::strcmp(argv[i], "--smooth") == 0) {
      smooth = true;
    } else if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out = argv[++i];
    } else if (std::strcmp(argv[i], "--steps-ms") == 0 && i + 1 < argc) {
      steps_ms.clear();
      std::stringstream list(argv[++i]);
      for (std::string step; std::getline(list, step, ',');) steps_ms.push_back(std::stod(step));
    } else {
      std::fprintf(stderr, "usage: %s [--seconds S] [--steps-ms 1,2,5,10,20] [--smooth] [--out DIR] | --compare REF RUN\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf("| session, step | records ref / run | max Δ Euler (deg) | max Δ wheel speed (rad/s) | "
              "settling s (Δ) | tail max deg (Δ) | tail RMS deg (Δ) | chatter (Δ) |\n"
              "|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : {Case{"rwa_orthogonal3", ""}, Case{"rwa_standard4", ""}, Case{"rwa_pyramid4", ""},
                        Case{"rwa_orthogonal3", "4.68"}, Case{"rwa_standard4", "4.69"}}) {
    const std::string session = std::string(c.config) + (*c.scenario ? std::string(" ") + c.scenario : "");
    std::vector<fs::path> dirs;
    for (std::size_t k = 0; k <= steps_ms.size(); ++k) {
      const bool perturbed = k == steps_ms.size();
      const double step_ms = steps_ms[perturbed ? 0 : k];
      RwaRunRequest request;
      request.config = load_rwa_config(fs::path(HILSTATION_SOURCE_DIR) / "config" / (std::string(c.config) + ".toml"));
      request.config.duration_s = seconds;
      request.config.output = {.telemetry = true, .figures = false};
      request.mode = SessionMode::Simulate;
      request.progress = false;
      request.spacecraft_step_s = step_ms * 1e-3;
      if (perturbed) request.config.q0_vector[0] += 1e-12;
      if (smooth) request.config.emulator.tach_quantum_rad_s = request.config.emulator.tach_noise_rad_s = 0.0;
      std::vector<std::string> host = request.config.host_faults;  // as `simulate --scenario` does
      if (*c.scenario) {
        request.scenario = c.scenario;
        const auto faults = thesis_fault_scenario(c.scenario)->faults;
        host.insert(host.end(), faults.begin(), faults.end());
      }
      request.host_faults = parse_fault_specs(host);
      request.board_faults = request.config.board_faults;
      request.config.out_dir = out / (std::string(c.config) + (*c.scenario ? std::string("-") + c.scenario : "") +
                                      "-" + std::to_string(step_ms) + "ms" + (perturbed ? "-q0+1e-12" : ""));
      fs::remove_all(request.config.out_dir);
      if (run_rwa_session(request) != 0) std::fprintf(stderr, "%s did not complete\n", session.c_str());
      dirs.push_back(request.config.out_dir);
      char label[128];
      std::snprintf(label, sizeof label, "%s, %g ms%s", session.c_str(), step_ms,
                    perturbed ? ", q0 + 1e-12" : "");
      compare(dirs.front(), dirs.back(), label);
    }
    RwaConfig cfg = load_rwa_config(fs::path(HILSTATION_SOURCE_DIR) / "config" / (std::string(c.config) + ".toml"));
    replay_study(cfg, dirs.front(), steps_ms, session);
  }
  return 0;
}
