#pragma once

#include <stdexcept>
#include <string>

namespace hilstation::daemon {

// Every problem of a file at once, each "FILE:LINE: what is wrong (allowed ...)".
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace hilstation::daemon
