#include "drivers/framed_link.hpp"

#include "protocol/frame_encoder.hpp"

namespace hilstation::drivers {

FramedLink::FramedLink(Transport& transport, spdlog::logger& logger)
    : transport_(transport), logger_(logger) {
  transport_.set_receive_handler([this](std::span<const std::byte> bytes) { on_bytes(bytes); });
  transport_.set_error_handler([this](const TransportError& error) {
    if (on_error_) on_error_(error);
  });
}

SendStatus FramedLink::send(const protocol::Frame& frame) noexcept {
  const auto encoded = protocol::encode(frame);
  if (!encoded) {
    stats_.record_tx_refused();
    return SendStatus::Error;
  }
  const std::span<const std::byte> bytes = encoded->view();
  const SendStatus status = transport_.send(bytes);
  if (status == SendStatus::Ok) {
    stats_.record_tx_frame(bytes.size());
  } else {
    stats_.record_tx_refused();
  }
  return status;
}

void FramedLink::on_bytes(std::span<const std::byte> bytes) {
  stats_.record_rx_bytes(bytes.size());
  decoder_.push(bytes, [this](const protocol::Frame& frame) {
    stats_.record_rx_frame(frame.board_id, frame.seq);
    if (on_frame_) on_frame_(frame);
  });
  stats_.record_decoder(decoder_.stats());
  if (const auto peer = decoder_.peer_version())
    peer_version_.store(*peer, std::memory_order_relaxed);
}

}  // namespace hilstation::drivers
