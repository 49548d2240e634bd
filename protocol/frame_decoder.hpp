#pragma once
// Streaming decoder for the board link. Feed it bytes in any chunking; it yields each valid
// frame once and counts everything it had to throw away. Allocation-free; one instance per
// receive direction, used from one thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "protocol/cobs.hpp"
#include "protocol/messages.hpp"
#include "protocol/result.hpp"

namespace hilstation::protocol {

// Status vocabulary after F Prime's DeframingProtocol.
enum class DecodeStatus : std::uint8_t {
  Frame,            // a valid frame was produced
  NeedMore,         // byte consumed, no frame complete yet
  BadLength,        // the frame grew past kMaxWireBytes (oversize) and was dropped
  BadCrc,           // well-formed stuffing, CRC mismatch
  BadFormat,        // bad stuffing, too short, unknown type, payload length or field value
  NonFinite,        // a NaN or Inf physical value
  VersionMismatch,  // valid envelope and CRC, other protocol version: see peer_version()
};

struct DecoderStats {
  std::uint64_t frames = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t framing_errors = 0;
  std::uint64_t oversize_frames = 0;
  std::uint64_t non_finite = 0;
  std::uint64_t version_mismatches = 0;
  std::uint64_t bytes_discarded = 0;  // every byte of every rejected frame, delimiters aside
  bool operator==(const DecoderStats&) const = default;
};

// Decodes one packet body (the bytes between two delimiters, still stuffed).
[[nodiscard]] Result<Frame, DecodeStatus> decode_stuffed(std::span<const std::byte> stuffed,
                                                         std::uint8_t& version_seen) noexcept;

class FrameDecoder {
 public:
  // Consumes one byte. Returns Frame (with `out` filled) when it completed a valid frame.
  DecodeStatus push(std::byte byte, Frame& out) noexcept;

  // Consumes a chunk, calling on_frame(const Frame&) for every valid frame in it.
  template <class OnFrame>
  void push(std::span<const std::byte> bytes, OnFrame&& on_frame) {
    Frame frame;
    for (const std::byte b : bytes) {
      if (push(b, frame) == DecodeStatus::Frame) on_frame(static_cast<const Frame&>(frame));
    }
  }

  // A valid frame that reached this end already decoded (an in-process radio that carries frames
  // whole, daemon/emulator/board_radio.hpp): counted as push() counts one.
  void count_whole_frame() noexcept { ++stats_.frames; }
  [[nodiscard]] const DecoderStats& stats() const noexcept { return stats_; }
  // Bytes of a frame still waiting for its delimiter (at end of input: an incomplete frame).
  [[nodiscard]] std::uint64_t pending_bytes() const noexcept { return size_ + overflow_bytes_; }
  // Protocol version of the last frame refused for its version, if any.
  [[nodiscard]] std::optional<std::uint8_t> peer_version() const noexcept {
    return peer_version_;
  }

 private:
  std::array<std::byte, cobs_max_encoded_size(kMaxPacketBytes)> buffer_{};
  std::size_t size_ = 0;
  std::uint64_t overflow_bytes_ = 0;
  DecoderStats stats_;
  std::optional<std::uint8_t> peer_version_;
};

[[nodiscard]] std::string_view decode_status_text(DecodeStatus status) noexcept;

}  // namespace hilstation::protocol
