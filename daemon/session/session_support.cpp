#include "daemon/session/session_support.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

namespace hilstation::daemon {

namespace {

using nlohmann::ordered_json;
using namespace std::chrono_literals;

// The only state a signal handler may touch.
std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};
extern "C" void on_session_stop_signal(int signal_number) {
  g_stop_signal.store(signal_number);
  g_stop_requested.store(true);
}

std::string utc_stamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%dT%H%M%SZ", &tm);
  return text;
}

}  // namespace

std::filesystem::path prepare_run_directory(const std::filesystem::path& out_dir,
                                            const std::string& name,
                                            const std::filesystem::path& source) {
  const std::filesystem::path dir =
      out_dir.empty() ? std::filesystem::path("runs") / (name + "-" + utc_stamp()) : out_dir;
  std::filesystem::create_directories(dir);
  if (!source.empty() && std::filesystem::exists(source)) {
    std::filesystem::copy_file(source, dir / "config.toml",
                               std::filesystem::copy_options::overwrite_existing);
  }
  return dir;
}

std::shared_ptr<spdlog::logger> make_session_logger(const std::filesystem::path& dir) {
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>((dir / "daemon.log").string(), true);
  console->set_level(spdlog::level::warn);
  auto logger = std::make_shared<spdlog::logger>("hilstation", spdlog::sinks_init_list{console, file});
  logger->set_level(spdlog::level::info);
  return logger;
}

StopSignals::StopSignals() {
  g_stop_requested.store(false);
  g_stop_signal.store(0);
  struct sigaction action {};
  action.sa_handler = on_session_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

std::atomic<bool>& StopSignals::flag() noexcept { return g_stop_requested; }
int StopSignals::signal_number() noexcept { return g_stop_signal.load(); }

ProgressLine::ProgressLine(Poll poll) {
  thread_ = std::thread([this, poll = std::move(poll)] {
    const bool tty = isatty(STDERR_FILENO) != 0;
    double next_line_s = 0.0;
    std::string text;
    while (!done_.load()) {
      std::this_thread::sleep_for(tty ? 500ms : 100ms);
      double t_s = 0.0;
      if (!poll(text, t_s) || (!tty && t_s < next_line_s)) continue;
      next_line_s = t_s + 5.0;
      std::fprintf(stderr, "%s%s%s", tty ? "\r" : "", text.c_str(), tty ? "   " : "\n");
    }
    if (tty) std::fprintf(stderr, "\n");
  });
}

ProgressLine::~ProgressLine() {
  done_.store(true);
  if (thread_.joinable()) thread_.join();
}

ordered_json timing_json(const timing::TimingSummary& s) {
  return {{"p50", s.p50_us}, {"p99", s.p99_us}, {"max", s.max_us}};
}

ordered_json optional_json(const std::optional<double>& v) {
  return v ? ordered_json(*v) : ordered_json(nullptr);
}

ordered_json loop_summary_json(const TimingSnapshot& loop, double rate_Hz, OverrunPolicy policy,
                               const RealtimeSetup& rt, bool manual_clock,
                               std::uint64_t stale_report_cycles) {
  return {
      {"rate_hz", rate_Hz},
      {"cycles", loop.cycles},
      {"overruns", loop.overruns},
      {"slips", loop.slips},
      {"overrun_policy", to_string(policy)},
      {"wake_latency_us", timing_json(loop.wake_latency)},
      {"execution_us", timing_json(loop.execution)},
      {"drift_ms", loop.drift_ms},
      {"sched_fifo", rt.sched_fifo},
      {"memory_locked", rt.memory_locked},
      {"realtime", manual_clock ? "manual clock" : rt.summary()},
      {"stale_report_cycles", stale_report_cycles},
  };
}

ordered_json link_summary_json(const drivers::LinkStats& link, const std::string& device) {
  return {
      {"device", device},
      {"tx_frames", link.frames_tx},
      {"rx_frames", link.frames_rx},
      {"crc_errors", link.crc_errors},
      {"framing_errors", link.framing_errors},
      {"lost_frames", link.lost_frames},
      {"bytes_discarded", link.bytes_discarded},
      {"rtt_ms",
       {{"p50", link.rtt.p50_us / 1e3}, {"p99", link.rtt.p99_us / 1e3}, {"max", link.rtt.max_us / 1e3}}},
  };
}

int session_exit_code(const std::string& stop_reason, int signal_number) noexcept {
  if (stop_reason == "completed") return 0;
  if (stop_reason == "signal") return 128 + signal_number;
  return 2;
}

}  // namespace hilstation::daemon
