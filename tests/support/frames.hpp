#pragma once
// Picking messages out of the frames a board emulator produced.

#include <variant>
#include <vector>

#include "protocol/messages.hpp"

namespace hilstation::test {

// Every message of type T in `frames`, in order.
template <class T>
std::vector<T> messages_of(const std::vector<protocol::Frame>& frames) {
  std::vector<T> out;
  for (const protocol::Frame& f : frames) {
    if (const auto* m = std::get_if<T>(&f.message)) out.push_back(*m);
  }
  return out;
}

}  // namespace hilstation::test
