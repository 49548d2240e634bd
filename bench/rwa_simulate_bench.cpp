// Real-time factor of `hilstation simulate`: the RWA session (same scheduler, controllers and
// wheel physics, board emulated in process on a manual clock) timed over several runs, with the
// run-directory extras ([output] telemetry.csv and the PNG figures) off, as a campaign case
// runs, and on, as `simulate` writes them by default.
//   rwa_simulate_bench [CONFIG] [--seconds S] [--runs N]
// Prints, for each, the median wall and CPU time and the real-time factor per core: simulated
// seconds per second of this process's CPU time (every thread), which is what a pool of
// campaign workers divides among its cores.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/config/rwa_config.hpp"
#include "daemon/session/rwa/rwa_session.hpp"

namespace {

double cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hilstation::daemon;
  std::string config = std::string(HILSTATION_SOURCE_DIR) + "/config/rwa_standard4.toml";
  double seconds = 600.0;
  int runs = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
      runs = std::stoi(argv[++i]);
    } else {
      config = argv[i];
    }
  }
  RwaRunRequest request;
  request.config = load_rwa_config(config);
  request.config.duration_s = seconds;
  request.config.out_dir = std::filesystem::temp_directory_path() / "hilstation-simulate-bench";
  request.mode = SessionMode::Simulate;
  request.progress = false;
  std::printf("config %s, %.0f s simulated at %.0f Hz, %d runs each\n", request.config.name.c_str(),
              seconds, request.config.rate_Hz, runs);
  for (const bool extras : {false, true}) {
    request.config.output = {.telemetry = extras, .figures = extras};
    std::vector<double> wall_s, cpu_used_s;
    for (int r = 0; r < runs; ++r) {
      std::filesystem::remove_all(request.config.out_dir);
      const auto start = std::chrono::steady_clock::now();
      const double cpu_start = cpu_s();
      if (run_rwa_session(request) != 0) {
        std::fprintf(stderr, "run %d did not complete\n", r);
        return 1;
      }
      cpu_used_s.push_back(cpu_s() - cpu_start);
      wall_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    const double wall = median(wall_s), cpu = median(cpu_used_s);
    std::printf("extras %-3s  wall median %.4f s (min %.4f, max %.4f), CPU median %.4f s: "
                "%.0fx real time per core, %.0fx on the wall clock, %.0f control cycles per CPU s\n",
                extras ? "on" : "off", wall, *std::min_element(wall_s.begin(), wall_s.end()),
                *std::max_element(wall_s.begin(), wall_s.end()), cpu, seconds / cpu, seconds / wall,
                seconds * request.config.rate_Hz / cpu);
  }
  return 0;
}
