#include "drivers/link_config.hpp"

#include <charconv>
#include <vector>

namespace hilstation::drivers {
namespace {

using protocol::unexpected;
using ParseResult = protocol::Result<LinkConfig, std::string>;

constexpr std::uint32_t kMaxBaudRate_Bd = 20'000'000;

std::vector<std::string_view> split(std::string_view text, char separator) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    if (end == std::string_view::npos) {
      fields.push_back(text.substr(start));
      return fields;
    }
    fields.push_back(text.substr(start, end - start));
    start = end + 1;
  }
}

template <class T>
std::optional<T> parse_unsigned(std::string_view text) {
  T value{};
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (text.empty() || ec != std::errc{} || ptr != last) return std::nullopt;
  return value;
}

std::string bad(std::string_view spec, std::string_view why) {
  std::string message = "bad link spec '";
  message += spec;
  message += "': ";
  message += why;
  message +=
      " (expected serial:DEVICE:BAUD[:FLOW], pty:PATH[:BAUD[:FLOW]], tcp:HOST:PORT or loop:)";
  return message;
}

// Parses BAUD at fields[i] and an optional FLOW after it.
std::optional<std::string> parse_baud_and_flow(std::string_view spec,
                                               const std::vector<std::string_view>& fields,
                                               std::size_t i, std::uint32_t& baud,
                                               FlowControl& flow) {
  const auto value = parse_unsigned<std::uint32_t>(fields[i]);
  if (!value || *value == 0 || *value > kMaxBaudRate_Bd) {
    return bad(spec, "baud rate '" + std::string(fields[i]) +
                         "' is not a positive whole number of at most 20000000");
  }
  baud = *value;
  if (fields.size() > i + 1) {
    const auto parsed_flow = parse_flow_control(fields[i + 1]);
    if (!parsed_flow) {
      return bad(spec, "flow control '" + std::string(fields[i + 1]) +
                           "' is not one of none, rtscts, xonxoff");
    }
    flow = *parsed_flow;
  }
  if (fields.size() > i + 2) return bad(spec, "too many ':' fields");
  return std::nullopt;
}

}  // namespace

std::string_view flow_control_name(FlowControl flow) noexcept {
  switch (flow) {
    case FlowControl::None:
      return "none";
    case FlowControl::RtsCts:
      return "rtscts";
    case FlowControl::XonXoff:
      return "xonxoff";
  }
  return "none";
}

std::optional<FlowControl> parse_flow_control(std::string_view text) noexcept {
  if (text == "none") return FlowControl::None;
  if (text == "rtscts") return FlowControl::RtsCts;
  if (text == "xonxoff") return FlowControl::XonXoff;
  return std::nullopt;
}

protocol::Result<LinkConfig, std::string> parse_link_spec(std::string_view spec) {
  const std::size_t colon = spec.find(':');
  if (colon == std::string_view::npos) return unexpected(bad(spec, "no 'kind:' prefix"));
  const std::string_view kind = spec.substr(0, colon);
  const std::string_view rest = spec.substr(colon + 1);

  if (kind == "loop") {
    if (!rest.empty()) return unexpected(bad(spec, "loop: takes no arguments"));
    return LinkConfig{LoopLink{}};
  }
  if (rest.empty()) return unexpected(bad(spec, "nothing after '" + std::string(kind) + ":'"));
  const std::vector<std::string_view> fields = split(rest, ':');

  if (kind == "serial") {
    SerialLink link;
    link.device = std::string(fields[0]);
    if (link.device.empty()) return unexpected(bad(spec, "empty device path"));
    if (fields.size() < 2) {
      return unexpected(
          bad(spec, "a serial link needs a baud rate, e.g. serial:" + link.device + ":115200"));
    }
    if (auto error = parse_baud_and_flow(spec, fields, 1, link.baud_rate_Bd, link.flow_control)) {
      return unexpected(std::move(*error));
    }
    return LinkConfig{std::move(link)};
  }
  if (kind == "pty") {
    PtyLink link;
    link.path = std::string(fields[0]);
    if (link.path.empty()) return unexpected(bad(spec, "empty tty path"));
    if (fields.size() >= 2) {
      std::uint32_t baud = 0;
      if (auto error = parse_baud_and_flow(spec, fields, 1, baud, link.flow_control)) {
        return unexpected(std::move(*error));
      }
      link.baud_rate_Bd = baud;
    }
    return LinkConfig{std::move(link)};
  }
  if (kind == "tcp") {
    if (fields.size() != 2) return unexpected(bad(spec, "a tcp link is tcp:HOST:PORT"));
    TcpLink link;
    link.host = std::string(fields[0]);
    if (link.host.empty()) return unexpected(bad(spec, "empty host"));
    const auto port = parse_unsigned<std::uint16_t>(fields[1]);
    if (!port || *port == 0) {
      return unexpected(bad(spec, "port '" + std::string(fields[1]) + "' is not in 1..65535"));
    }
    link.port = *port;
    return LinkConfig{std::move(link)};
  }
  return unexpected(bad(spec, "unknown link kind '" + std::string(kind) + "'"));
}

std::string to_spec(const LinkConfig& config) {
  struct Visitor {
    std::string operator()(const SerialLink& link) const {
      std::string spec = "serial:" + link.device + ":" + std::to_string(link.baud_rate_Bd);
      if (link.flow_control != FlowControl::None) {
        spec += ":";
        spec += flow_control_name(link.flow_control);
      }
      return spec;
    }
    std::string operator()(const PtyLink& link) const {
      std::string spec = "pty:" + link.path;
      if (link.baud_rate_Bd) {
        spec += ":" + std::to_string(*link.baud_rate_Bd);
        if (link.flow_control != FlowControl::None) {
          spec += ":";
          spec += flow_control_name(link.flow_control);
        }
      }
      return spec;
    }
    std::string operator()(const TcpLink& link) const {
      return "tcp:" + link.host + ":" + std::to_string(link.port);
    }
    std::string operator()(const LoopLink&) const { return "loop:"; }
  };
  return std::visit(Visitor{}, config);
}

}  // namespace hilstation::drivers
