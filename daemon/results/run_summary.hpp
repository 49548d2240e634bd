#pragma once
// What `hilstation runs` and `hilstation compare` read from a run directory's summary.json: the
// kind of run, its verdict (pass, fail or stopped, and why) and the few figures that judge it.
// One table per kind (run_summary.cpp) names those summary keys, so listing and comparing agree.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace hilstation::daemon {

enum class Verdict { Pass, Fail, Stopped };
[[nodiscard]] std::string_view to_string(Verdict verdict) noexcept;

struct KeyFigure {
  std::string name;             // a JSON key with the unit: "settling_s", "tail_mm", "chatter"
  std::string label;            // as printed: "settling", "tail", "chatter"
  std::string unit;             // as printed: "s", "mm"; empty for an index
  std::optional<double> value;  // nullopt: null or absent in the summary (e.g. never settled)
  friend bool operator==(const KeyFigure&, const KeyFigure&) = default;
};

struct RunSummary {
  std::string kind;    // "rwa", "rwa numerical" (the §4.4 study), "safe", "formation", or as found
  std::string config;  // the session file's name
  Verdict verdict = Verdict::Fail;
  std::string why;  // what failed or stopped the run: "link_lost", "never within ±0.5 deg"
  std::vector<KeyFigure> figures;
};

// "pass", "fail: link_lost", "stopped: signal".
[[nodiscard]] std::string verdict_text(const RunSummary& run);

// The number at a JSON pointer ("/attitude/settling_time_s"); nullopt when absent, null or not a
// number.
[[nodiscard]] std::optional<double> summary_number(const nlohmann::ordered_json& summary,
                                                   const char* pointer);

// Reads DIR/summary.json in file order. Throws std::runtime_error naming the file when it is
// missing or not JSON.
[[nodiscard]] nlohmann::ordered_json read_summary_file(const std::filesystem::path& dir);

// The kind, verdict and key figures of a summary. Throws std::runtime_error for JSON that is not
// a run summary (no "kind" string). A kind this code does not know gets no figures and passes
// unless its safe stop says otherwise.
[[nodiscard]] RunSummary interpret_summary(const nlohmann::ordered_json& summary);

}  // namespace hilstation::daemon
