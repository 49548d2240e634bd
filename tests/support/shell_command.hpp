#pragma once
// A shell command as the e2e tests run tools (the binary, octave-cli): its standard output as
// text and its exit code. Redirect stderr in the command ("2>&1") to read it too.

#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace hilstation::test {

inline std::string run_shell(const std::string& command, int* exit_code = nullptr) {
  std::FILE* pipe = popen(command.c_str(), "r");
  EXPECT_NE(pipe, nullptr) << command;
  if (pipe == nullptr) return "";
  std::string out;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  const int status = pclose(pipe);
  if (exit_code != nullptr) *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

}  // namespace hilstation::test
