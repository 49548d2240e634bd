// Real-time factor of `hilstation simulate`: the RWA session (same scheduler, controllers and
// wheel physics, board emulated in process on a manual clock) timed over several runs.
//   rwa_simulate_bench [CONFIG] [--seconds S] [--runs N]
// Prints the median wall time, the real-time factor and control cycles per second.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/config/rwa_config.hpp"
#include "daemon/session/rwa/rwa_session.hpp"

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
  std::vector<double> wall_s;
  RwaRunRequest request;
  request.config = load_rwa_config(config);
  request.config.duration_s = seconds;
  request.config.out_dir = std::filesystem::temp_directory_path() / "hilstation-simulate-bench";
  request.mode = SessionMode::Simulate;
  request.progress = false;
  for (int r = 0; r < runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    if (run_rwa_session(request) != 0) {
      std::fprintf(stderr, "run %d did not complete\n", r);
      return 1;
    }
    wall_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(wall_s.begin(), wall_s.end());
  const double median = wall_s[wall_s.size() / 2];
  const double cycles = seconds * request.config.rate_Hz;
  std::printf("config %s, %.0f s simulated at %.0f Hz, %d runs (run directory written each run)\n",
              request.config.name.c_str(), seconds, request.config.rate_Hz, runs);
  std::printf("wall time median %.3f s (min %.3f, max %.3f)\n", median, wall_s.front(),
              wall_s.back());
  std::printf("real-time factor %.0fx, %.0f control cycles per second\n", seconds / median,
              cycles / median);
  return 0;
}
