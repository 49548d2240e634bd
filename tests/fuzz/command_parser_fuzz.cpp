// libFuzzer target for the console's command language (daemon/console/command_parser.hpp): any
// bytes must be answered without a crash, a hang or a leak; a refusal always says why, and an
// accepted command parses again from its own text to the same command.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "daemon/console/command_parser.hpp"

using namespace hilstation::daemon;

namespace {

bool same(const SessionCommand& a, const SessionCommand& b) {
  return a.kind == b.kind && a.text == b.text && a.fault == b.fault && a.starts_now == b.starts_now &&
         a.clear_all == b.clear_all && a.clear_target == b.clear_target &&
         a.clear_channel == b.clear_channel && a.target_form == b.target_form &&
         a.target_size == b.target_size &&
         std::memcmp(a.target.data(), b.target.data(), sizeof a.target) == 0 && a.note == b.note;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const ParsedCommand first = parse_command(text);
  if (!first.command) {
    if (first.error.empty()) std::abort();  // a refusal must say why
    return 0;
  }
  const ParsedCommand again = parse_command(first.command->text);
  if (!again.command || !same(*first.command, *again.command)) std::abort();
  return 0;
}
