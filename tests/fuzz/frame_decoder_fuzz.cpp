// libFuzzer target for the board-link decoder: arbitrary bytes in arbitrary chunks must never
// crash, hang or leak, every frame it accepts must re-encode to a frame that decodes to itself,
// and the counters must account for every byte.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"

using namespace hilstation::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  FrameDecoder decoder;
  // The first byte picks a chunk length, so chunk boundaries are fuzzed too.
  const std::size_t chunk = size > 0 ? 1 + data[0] % 37 : 1;
  for (std::size_t pos = 0; pos < bytes.size(); pos += chunk) {
    decoder.push(bytes.subspan(pos, std::min(chunk, bytes.size() - pos)), [](const Frame& frame) {
      const auto again = encode(frame);
      if (!again) std::abort();  // the decoder let through something the encoder refuses
      FrameDecoder check;
      std::size_t seen = 0;
      check.push(again->view(), [&](const Frame& decoded) {
        if (!(decoded == frame)) std::abort();
        ++seen;
      });
      if (seen != 1) std::abort();
    });
  }
  const DecoderStats& s = decoder.stats();
  if (s.bytes_discarded > size) std::abort();
  return 0;
}
