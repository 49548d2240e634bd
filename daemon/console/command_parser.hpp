#pragma once
// The console's command language (docs/console.md "Commands"), one line of text from
// `POST /api/command`, the WebSocket or `hilstation ctl`:
//
//   fault SPEC                   the --fault grammar; without @START it starts at the next cycle
//   clear TARGET | clear all     wheel1, valve3, link, board, camera
//   target euler X Y Z           degrees, 3-2-1 about body x, y, z (RWA)
//   target quat Q1 Q2 Q3 Q4      scalar last (RWA)
//   target X Y                   metres on the table (SAFE)
//   mark TEXT                    an operator note
//   stop                         the normal safe stop
//
// The parser knows the words and the numbers; whether the session can take the command (a wheel
// it has, a target on its table) is the session's check (LiveSession::submit). Any input is
// answered, never thrown at: it is also the fuzz target's entry (tests/fuzz/).

#include <optional>
#include <string>
#include <string_view>

#include "daemon/session/live_session.hpp"

namespace hilstation::daemon {

inline constexpr std::size_t kMaxCommandBytes = 1024;
inline constexpr std::size_t kMaxMarkBytes = 200;

struct ParsedCommand {
  std::optional<SessionCommand> command;
  std::string error;  // when there is no command: what is wrong and what the form is
};

[[nodiscard]] ParsedCommand parse_command(std::string_view text);

}  // namespace hilstation::daemon
