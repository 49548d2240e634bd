#pragma once
// The progress line of a running campaign, for either engine: cases done of the total, how many
// did not end "ok", the rate and the time left. On a terminal it rewrites one line; into a file
// or a pipe (a batch job's log) it writes a line every kLogInterval_s. An engine may add a note
// (the Slurm engine: its tasks running and pending). Not thread-safe: either engine calls it
// from its one thread.

#include <chrono>
#include <cstdio>
#include <string>

namespace hilstation::daemon {

class CampaignProgress {
 public:
  CampaignProgress(std::string name, int total, bool enabled, std::FILE* out = stderr);
  void update(int done, int not_ok, const std::string& note = {});
  void finish(int done, int not_ok);

  static constexpr double kLogInterval_s = 10.0;

 private:
  void print(int done, int not_ok, bool last, const std::string& note = {});

  std::string name_;
  int total_;
  bool enabled_;
  std::FILE* out_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point printed_{};
};

}  // namespace hilstation::daemon
