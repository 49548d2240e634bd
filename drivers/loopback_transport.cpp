#include "drivers/loopback_transport.hpp"

#include <deque>
#include <mutex>

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>

namespace hilstation::drivers {

struct LoopbackTransport::Link : std::enable_shared_from_this<LoopbackTransport::Link> {
  struct End {
    ReceiveHandler on_receive;
    ErrorHandler on_error;
    bool open = true;
    bool started = false;
    bool deliver = true;
    std::string name;
    std::deque<std::vector<std::byte>> inbox;
    std::vector<std::vector<std::byte>> sent;
    TransportCounters counters;
  };

  explicit Link(boost::asio::io_context& io) : strand(boost::asio::make_strand(io)) {}

  // Queues bytes for `side` and schedules delivery (caller holds mutex).
  void enqueue(int side, std::vector<std::byte> bytes) {
    ends[side].inbox.push_back(std::move(bytes));
    schedule_drain(side);
  }
  void schedule_drain(int side) {
    boost::asio::post(strand, [self = shared_from_this(), side] { self->drain(side); });
  }
  void drain(int side) {
    std::lock_guard lock(mutex);
    End& end = ends[side];
    while (end.open && end.started && !end.inbox.empty()) {
      std::vector<std::byte> chunk = std::move(end.inbox.front());
      end.inbox.pop_front();
      end.counters.bytes_rx += chunk.size();
      if (end.on_receive) end.on_receive(std::span<const std::byte>(chunk));
    }
  }

  std::recursive_mutex mutex;  // held during callbacks: nothing runs after close() returns
  boost::asio::strand<boost::asio::io_context::executor_type> strand;
  End ends[2];
};

LoopbackTransport::Pair LoopbackTransport::make_pair(boost::asio::io_context& io,
                                                     std::string name_a, std::string name_b) {
  auto link = std::make_shared<Link>(io);
  link->ends[0].name = name_a;
  link->ends[1].name = name_b;
  return Pair(std::make_unique<LoopbackTransport>(link, 0, std::move(name_a)),
              std::make_unique<LoopbackTransport>(link, 1, std::move(name_b)));
}

LoopbackTransport::LoopbackTransport(std::shared_ptr<Link> link, int side, std::string name)
    : link_(std::move(link)), side_(side), name_(std::move(name)) {}

LoopbackTransport::~LoopbackTransport() { LoopbackTransport::close(); }

void LoopbackTransport::set_receive_handler(ReceiveHandler handler) {
  std::lock_guard lock(link_->mutex);
  link_->ends[side_].on_receive = std::move(handler);
}

void LoopbackTransport::set_error_handler(ErrorHandler handler) {
  std::lock_guard lock(link_->mutex);
  link_->ends[side_].on_error = std::move(handler);
}

void LoopbackTransport::start() {
  std::lock_guard lock(link_->mutex);
  Link::End& end = link_->ends[side_];
  if (!end.open || end.started) return;
  end.started = true;
  link_->schedule_drain(side_);
}

SendStatus LoopbackTransport::send(std::span<const std::byte> bytes) noexcept {
  try {
    std::lock_guard lock(link_->mutex);
    Link::End& end = link_->ends[side_];
    if (!end.open) {
      ++end.counters.send_errors;
      return SendStatus::Error;
    }
    if (bytes.empty()) return SendStatus::Ok;
    end.sent.emplace_back(bytes.begin(), bytes.end());
    end.counters.bytes_tx += bytes.size();
    Link::End& peer = link_->ends[1 - side_];
    if (end.deliver && peer.open) link_->enqueue(1 - side_, {bytes.begin(), bytes.end()});
    return SendStatus::Ok;
  } catch (...) {
    return SendStatus::Error;
  }
}

void LoopbackTransport::close() {
  std::lock_guard lock(link_->mutex);
  Link::End& end = link_->ends[side_];
  end.open = false;
  end.inbox.clear();
}

bool LoopbackTransport::is_open() const noexcept {
  std::lock_guard lock(link_->mutex);
  return link_->ends[side_].open;
}

std::size_t LoopbackTransport::tx_pending_bytes() const noexcept { return 0; }

TransportCounters LoopbackTransport::counters() const noexcept {
  std::lock_guard lock(link_->mutex);
  return link_->ends[side_].counters;
}

std::vector<std::vector<std::byte>> LoopbackTransport::sent_chunks() const {
  std::lock_guard lock(link_->mutex);
  return link_->ends[side_].sent;
}

std::vector<std::byte> LoopbackTransport::sent_bytes() const {
  std::lock_guard lock(link_->mutex);
  std::vector<std::byte> all;
  for (const auto& chunk : link_->ends[side_].sent)
    all.insert(all.end(), chunk.begin(), chunk.end());
  return all;
}

void LoopbackTransport::clear_sent() {
  std::lock_guard lock(link_->mutex);
  link_->ends[side_].sent.clear();
}

void LoopbackTransport::inject(std::span<const std::byte> bytes) {
  std::lock_guard lock(link_->mutex);
  if (!link_->ends[side_].open) return;
  link_->enqueue(side_, {bytes.begin(), bytes.end()});
}

void LoopbackTransport::simulate_device_gone() {
  boost::asio::post(link_->strand, [link = link_, side = side_] {
    std::lock_guard lock(link->mutex);
    Link::End& end = link->ends[side];
    if (!end.open) return;
    end.open = false;
    end.inbox.clear();
    TransportError error;
    error.kind = TransportErrorKind::DeviceGone;
    error.code = std::make_error_code(std::errc::io_error);
    error.message = end.name + ": device disappeared while open (simulated); link closed";
    if (end.on_error) end.on_error(error);
  });
}

void LoopbackTransport::set_delivery(bool deliver) {
  std::lock_guard lock(link_->mutex);
  link_->ends[side_].deliver = deliver;
}

}  // namespace hilstation::drivers
