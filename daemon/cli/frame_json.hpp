#pragma once
// JSON form of board-link frames, as the `hilstation frame` tool reads and writes them:
//   {"type":"wheel_voltage","board":1,"seq":7,"volts":[0.5,-1.25,0,2]}
// Field names per type are listed in docs/protocol.md.

#include <nlohmann/json.hpp>
#include <string>

#include "protocol/frame_decoder.hpp"
#include "protocol/messages.hpp"

namespace hilstation::daemon {

// Throws std::invalid_argument with a message naming the field for anything malformed.
[[nodiscard]] protocol::Frame frame_from_json(const nlohmann::json& object);
// Keys in a fixed, readable order: type, board, seq, then the payload fields.
[[nodiscard]] nlohmann::ordered_json frame_to_json(const protocol::Frame& frame);
[[nodiscard]] nlohmann::ordered_json decoder_stats_to_json(const protocol::DecoderStats& stats);

}  // namespace hilstation::daemon
