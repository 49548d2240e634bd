#pragma once
// The emulator's end of a pseudo-terminal: the master fd, which the emulator reads and writes,
// and the slave path (/dev/pts/N), which the daemon opens with drivers::TtyTransport.
//
// Why the emulator holds a slave fd of its own: on Linux a pty master whose slave has never been
// opened, or whose last slave fd was closed, reports POLLHUP and read() fails with EIO at once.
// Holding a slave fd from creation keeps the master quiet (no hang-up, no busy poll) until the
// daemon opens the slave. Once the host has spoken (the first byte arrives) the emulator closes
// its own slave fd, so that the host's close is seen as a hang-up on the master (POLLHUP/EIO).
// The slave is set raw (cfmakeraw) here as well, so nothing is echoed or translated even before
// the daemon configures it.

#include <string>

namespace hilstation::daemon {

class PtyEndpoint {
 public:
  // posix_openpt + grantpt + unlockpt; master non-blocking and close-on-exec; holds a raw slave
  // fd. Throws std::runtime_error naming the failed step.
  PtyEndpoint();
  ~PtyEndpoint();
  PtyEndpoint(const PtyEndpoint&) = delete;
  PtyEndpoint& operator=(const PtyEndpoint&) = delete;

  [[nodiscard]] int master_fd() const noexcept { return master_; }
  [[nodiscard]] const std::string& slave_path() const noexcept { return slave_path_; }
  [[nodiscard]] bool holding_slave() const noexcept { return slave_ >= 0; }

  // Opens (raw) and keeps a slave fd, discarding anything queued in either direction. Throws
  // std::runtime_error if the slave cannot be opened.
  void hold_slave();
  // Closes the emulator's own slave fd (idempotent).
  void release_slave() noexcept;

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

}  // namespace hilstation::daemon
