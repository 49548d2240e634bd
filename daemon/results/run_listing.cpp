#include "daemon/results/run_listing.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include "daemon/results/summary_json.hpp"
#include "daemon/results/text_table.hpp"

namespace hilstation::daemon {
namespace {

using nlohmann::ordered_json;

// The first event's time, "2026-12-18T00:54:47.166Z" in "2026-12-18T00:54:47.166Z t=0.000 INFO
// ..."; "" if there is none.
std::string first_event_time(const std::filesystem::path& dir) {
  std::ifstream in(dir / "events.log");
  std::string line;
  if (!std::getline(in, line)) return "";
  const std::string stamp = line.substr(0, line.find(' '));
  return stamp.size() == 24 && stamp[10] == 'T' && stamp.back() == 'Z' ? stamp : "";
}

// When the file was last written, in the same format; "" if it cannot be read.
std::string modified_time(const std::filesystem::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return "";
  std::tm tm{};
  gmtime_r(&st.st_mtim.tv_sec, &tm);
  char text[40];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  std::snprintf(text + n, sizeof text - n, ".%03ldZ", st.st_mtim.tv_nsec / 1000000);
  return text;
}

// "2026-12-18 00:54:47": the table's date column.
std::string date_text(const std::string& time_utc) {
  std::string date = time_utc.substr(0, 19);
  if (date.size() > 10) date[10] = ' ';
  return date;
}

std::string figures_text(const std::vector<KeyFigure>& figures) {
  std::string text;
  for (const KeyFigure& f : figures) {
    char value[32] = "-";
    if (f.value) std::snprintf(value, sizeof value, "%.4g", *f.value);
    text += (text.empty() ? "" : ", ") + f.label + " " + value;
    if (f.value && !f.unit.empty()) text += " " + f.unit;
  }
  return text;
}

}  // namespace

RunListing read_run_listing(const std::filesystem::path& dir) {
  RunListing listing;
  listing.dir = dir;
  listing.time_utc = first_event_time(dir);
  if (!std::filesystem::exists(dir / "summary.json")) {
    listing.problem = "not a run";
    listing.detail = "no summary.json";
  } else {
    try {
      listing.summary = interpret_summary(read_summary_file(dir));
    } catch (const std::exception& e) {
      listing.problem = "broken summary.json";
      listing.detail = e.what();
    }
  }
  if (listing.time_utc.empty()) {
    listing.time_utc = modified_time(listing.summary ? dir / "summary.json" : dir);
  }
  return listing;
}

std::vector<RunListing> list_runs(const std::filesystem::path& root) {
  std::error_code error;
  if (!std::filesystem::is_directory(root, error)) {
    throw std::runtime_error("no runs directory " + root.string());
  }
  std::vector<RunListing> runs;
  for (const auto& entry : std::filesystem::directory_iterator(root, error)) {
    if (entry.is_directory(error)) runs.push_back(read_run_listing(entry.path()));
  }
  std::sort(runs.begin(), runs.end(), [](const RunListing& a, const RunListing& b) {
    return a.time_utc != b.time_utc ? a.time_utc > b.time_utc : a.dir.filename() > b.dir.filename();
  });
  return runs;
}

std::string runs_table(const std::vector<RunListing>& runs) {
  std::vector<std::vector<std::string>> rows{
      {"name", "config", "kind", "date (UTC)", "verdict", "key figures"}};
  for (const RunListing& r : runs) {
    if (r.summary) {
      rows.push_back({r.dir.filename().string(), r.summary->config, r.summary->kind,
                      date_text(r.time_utc), verdict_text(*r.summary),
                      figures_text(r.summary->figures)});
    } else {
      rows.push_back(
          {r.dir.filename().string(), "-", "-", date_text(r.time_utc), r.problem, r.detail});
    }
  }
  return text_table(rows);
}

ordered_json runs_json(const std::vector<RunListing>& runs) {
  ordered_json out = ordered_json::array();
  for (const RunListing& r : runs) {
    ordered_json j{
        {"name", r.dir.filename().string()}, {"dir", r.dir.string()}, {"time_utc", r.time_utc}};
    if (!r.summary) {
      j["problem"] = r.problem;
      j["detail"] = r.detail;
    } else {
      j["config"] = r.summary->config;
      j["kind"] = r.summary->kind;
      j["verdict"] = to_string(r.summary->verdict);
      j["why"] = r.summary->why;
      ordered_json figures = ordered_json::object();
      for (const KeyFigure& f : r.summary->figures) {
        figures[f.name] = optional_json(f.value);
      }
      j["figures"] = figures;
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace hilstation::daemon
