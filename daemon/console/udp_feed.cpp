#include "daemon/console/udp_feed.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <boost/asio/ip/udp.hpp>
#include <boost/asio/io_context.hpp>
#include <nlohmann/json.hpp>

namespace hilstation::daemon {

namespace asio = boost::asio;
using asio::ip::udp;

class UdpFeed::Socket {
 public:
  explicit Socket(const udp::endpoint& to) : socket_(io_), to_(to) {
    boost::system::error_code ec;
    socket_.open(to.protocol(), ec);
    if (!ec) socket_.non_blocking(true, ec);
    if (ec) throw std::runtime_error("--udp: cannot open a UDP socket: " + ec.message());
  }
  bool send(const std::string& datagram) {
    boost::system::error_code ec;
    socket_.send_to(asio::buffer(datagram), to_, 0, ec);
    return !ec;
  }

 private:
  asio::io_context io_;
  udp::socket socket_;
  udp::endpoint to_;
};

UdpFeed::UdpFeed(const std::string& host_port, const std::vector<LivePoint>& points) {
  const auto colon = host_port.rfind(':');
  unsigned port = 0;
  const char* digits = host_port.data() + (colon == std::string::npos ? 0 : colon + 1);
  const auto [end, ec] = std::from_chars(digits, host_port.data() + host_port.size(), port);
  if (colon == std::string::npos || ec != std::errc{} || end != host_port.data() + host_port.size() ||
      port == 0 || port > 65535) {
    throw std::invalid_argument("--udp \"" + host_port + "\": expected HOST:PORT, e.g. 127.0.0.1:9870");
  }
  std::string host = host_port.substr(0, colon);
  if (host == "localhost") host = "127.0.0.1";
  boost::system::error_code bad;
  const auto address = asio::ip::make_address(host, bad);
  if (bad) throw std::invalid_argument("--udp \"" + host_port + "\": \"" + host + "\" is not an IP address");
  socket_ = std::make_unique<Socket>(udp::endpoint(address, static_cast<unsigned short>(port)));
  for (const LivePoint& p : points) keys_.push_back(nlohmann::json(p.key).dump());
}

UdpFeed::~UdpFeed() = default;

void UdpFeed::on_sample(double t_s, std::span<const double> values) {
  char number[40];
  buffer_.assign("{\"t\":");
  std::snprintf(number, sizeof number, "%.6f", t_s);
  buffer_ += number;
  for (std::size_t k = 0; k < values.size() && k < keys_.size(); ++k) {
    if (!std::isfinite(values[k])) continue;  // PlotJuggler has no NaN: the curve has a gap
    std::snprintf(number, sizeof number, "%.9g", values[k]);
    buffer_ += ',';
    buffer_ += keys_[k];
    buffer_ += ':';
    buffer_ += number;
  }
  buffer_ += '}';
  (socket_->send(buffer_) ? sent_ : dropped_).fetch_add(1, std::memory_order_relaxed);
}

}  // namespace hilstation::daemon
