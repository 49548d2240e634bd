#pragma once
// Named columns of a CSV file whose first line is its header (a run's telemetry.csv), as doubles.
// Only the columns asked for are kept, so an hour at 1 kHz costs what those columns cost.

#include <filesystem>
#include <string>
#include <vector>

namespace hilstation::daemon {

// One vector per name, in the order asked. Rows with another field count or a field that is not a
// number (a live session's cut last line) are skipped; "nan" and "inf" are numbers. Throws
// std::runtime_error naming the file when it cannot be read or has no column of a name.
[[nodiscard]] std::vector<std::vector<double>> read_csv_columns(
    const std::filesystem::path& file, const std::vector<std::string>& names);

}  // namespace hilstation::daemon
