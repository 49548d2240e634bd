#pragma once
// Plain-text tables for the terminal (`hilstation runs`, `hilstation compare`): columns padded to
// their widest cell, counted in characters so that UTF-8 units ("±0.5 deg", "m²/s³") line up.

#include <string>
#include <vector>

namespace hilstation::daemon {

// One line per row, cells separated by two spaces, no trailing blanks; rows may differ in length.
[[nodiscard]] std::string text_table(const std::vector<std::vector<std::string>>& rows);

}  // namespace hilstation::daemon
