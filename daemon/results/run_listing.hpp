#pragma once
// `hilstation runs`: the directories under a runs folder, newest first, each with its config,
// kind, date, verdict and key figures. A directory that is not a run, or whose summary.json is
// broken, is listed as such: the listing never fails on what it finds.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/results/run_summary.hpp"

namespace hilstation::daemon {

struct RunListing {
  std::filesystem::path dir;
  // "2026-12-18T00:54:47.166Z": the first event (the session's start), else when summary.json (or
  // the directory) was last written; sorts as text.
  std::string time_utc;
  std::optional<RunSummary> summary;  // nullopt: not a run, and `problem` says why
  std::string problem;                // "not a run", "broken summary.json"
  std::string detail;                 // "no summary.json", the JSON parser's message
};

// Never throws for what is inside dir.
[[nodiscard]] RunListing read_run_listing(const std::filesystem::path& dir);

// Every directory directly under root, newest first. Throws std::runtime_error when root is not
// a directory.
[[nodiscard]] std::vector<RunListing> list_runs(const std::filesystem::path& root);

// One line per run under a header, columns aligned; the key figures last, "settling 11.62 s,
// tail 0.01803 deg, chatter 0.01998".
[[nodiscard]] std::string runs_table(const std::vector<RunListing>& runs);

// [{"name", "dir", "time_utc", "config", "kind", "verdict", "why", "figures": {name: value}}, ...];
// a directory that is not a run has "problem" and "detail" instead of the run's fields.
[[nodiscard]] nlohmann::ordered_json runs_json(const std::vector<RunListing>& runs);

}  // namespace hilstation::daemon
