#pragma once
// [output]: what a run directory holds besides summary.json, events.log and the configuration
// files, which are always written. A campaign turns both off for its thousands of cases
// (docs/performance.md, "simulate speed"); the summary's metrics come from the rows kept in
// memory either way.

namespace hilstation::daemon {

struct OutputOptions {
  bool telemetry = true;  // telemetry.csv
  bool figures = true;    // the PNG figures
};

}  // namespace hilstation::daemon
