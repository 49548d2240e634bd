#include "daemon/campaign/campaign_progress.hpp"

#include <unistd.h>

#include <cmath>

namespace hilstation::daemon {

namespace {

std::string duration_text(double s) {
  char text[32];
  if (s >= 3600.0) {
    std::snprintf(text, sizeof text, "%dh%02dm", static_cast<int>(s / 3600.0),
                  static_cast<int>(std::fmod(s, 3600.0) / 60.0));
  } else if (s >= 60.0) {
    std::snprintf(text, sizeof text, "%dm%02ds", static_cast<int>(s / 60.0),
                  static_cast<int>(std::fmod(s, 60.0)));
  } else {
    std::snprintf(text, sizeof text, "%.0fs", s);
  }
  return text;
}

}  // namespace

CampaignProgress::CampaignProgress(std::string name, int total, bool enabled, std::FILE* out)
    : name_(std::move(name)),
      total_(total),
      enabled_(enabled),
      out_(out),
      terminal_(isatty(fileno(out)) == 1) {}

void CampaignProgress::update(int done, int not_ok, const std::string& note) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - printed_).count();
  if (since < (terminal_ ? 0.25 : kLogInterval_s)) return;
  printed_ = now;
  print(done, not_ok, false, note);
}

void CampaignProgress::finish(int done, int not_ok) {
  if (enabled_) print(done, not_ok, true);
}

void CampaignProgress::print(int done, int not_ok, bool last, const std::string& note) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0.0 ? done / elapsed : 0.0;
  const std::string eta =
      last ? "took " + duration_text(elapsed)
           : rate > 0.0 ? "ETA " + duration_text((total_ - done) / rate) : "ETA -";
  std::fprintf(out_, "%scampaign %s: %d/%d cases, %d not ok, %.1f cases/s, %s%s%s%s",
               terminal_ ? "\r" : "", name_.c_str(), done, total_, not_ok, rate, eta.c_str(),
               note.empty() ? "" : "; ", note.c_str(), terminal_ && !last ? "   " : "\n");
  std::fflush(out_);
}

}  // namespace hilstation::daemon
