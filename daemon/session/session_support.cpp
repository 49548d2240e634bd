#include "daemon/session/session_support.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

namespace hilstation::daemon {

namespace {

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
                                            const std::filesystem::path& source,
                                            const std::string& effective_config) {
  const std::filesystem::path dir =
      out_dir.empty() ? std::filesystem::path("runs") / (name + "-" + utc_stamp()) : out_dir;
  std::filesystem::create_directories(dir);
  if (!source.empty() && std::filesystem::exists(source)) {
    std::filesystem::copy_file(source, dir / "config.toml",
                               std::filesystem::copy_options::overwrite_existing);
  }
  const std::filesystem::path effective = dir / "effective-config.toml";
  std::ofstream out(effective);
  out << "# " << name << " as it ran, every key (run or simulate this file to repeat it)\n"
      << effective_config;
  if (!out.flush()) throw std::runtime_error("cannot write " + effective.string());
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

}  // namespace hilstation::daemon
