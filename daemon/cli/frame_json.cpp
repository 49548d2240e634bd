#include "daemon/cli/frame_json.hpp"

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace hilstation::daemon {

namespace {

using nlohmann::json;
using namespace hilstation::protocol;

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

const json& field(const json& object, const char* name) {
  const auto it = object.find(name);
  if (it == object.end()) fail(std::string("missing field \"") + name + "\"");
  return *it;
}

template <class Int>
Int integer(const json& object, const char* name, Int default_value, bool required = false) {
  const auto it = object.find(name);
  if (it == object.end()) {
    if (required) fail(std::string("missing field \"") + name + "\"");
    return default_value;
  }
  if (!it->is_number_integer()) fail(std::string("field \"") + name + "\" must be an integer");
  const auto v = it->get<long long>();
  if (v < 0 || static_cast<unsigned long long>(v) > std::numeric_limits<Int>::max()) {
    fail(std::string("field \"") + name + "\" must be in 0.." +
         std::to_string(std::numeric_limits<Int>::max()));
  }
  return static_cast<Int>(v);
}

bool boolean(const json& object, const char* name) {
  const json& v = field(object, name);
  if (!v.is_boolean()) fail(std::string("field \"") + name + "\" must be true or false");
  return v.get<bool>();
}

template <std::size_t N>
std::uint8_t float_array(const json& object, const char* name, std::array<float, N>& out) {
  const json& v = field(object, name);
  if (!v.is_array() || v.empty() || v.size() > N) {
    fail(std::string("field \"") + name + "\" must be an array of 1 to " + std::to_string(N) +
         " numbers");
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) fail(std::string("field \"") + name + "\" must hold numbers only");
    out[i] = static_cast<float>(v[i].get<double>());
  }
  return static_cast<std::uint8_t>(v.size());
}

std::uint8_t valve_mask(const json& object, const char* name) {
  const json& v = field(object, name);
  if (!v.is_array() || v.size() != kValveCount) {
    fail(std::string("field \"") + name + "\" must be an array of 8 booleans or 0/1");
  }
  std::uint8_t mask = 0;
  for (std::size_t i = 0; i < kValveCount; ++i) {
    const bool is_flag = v[i].is_boolean() || (v[i].is_number_integer() && (v[i] == 0 || v[i] == 1));
    if (!is_flag) fail(std::string("field \"") + name + "\" entries must be true/false or 0/1");
    if (v[i] == true || v[i] == 1) mask = static_cast<std::uint8_t>(mask | (1u << i));
  }
  return mask;
}

// The shortest decimal that reads back as the same binary32, so 0.1f prints as 0.1.
double shortest_decimal(float value) {
  std::array<char, 32> text{};
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  return std::strtod(std::string(text.data(), result.ptr).c_str(), nullptr);
}

template <std::size_t N>
nlohmann::ordered_json floats_to_json(const std::array<float, N>& values, std::size_t count) {
  auto out = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < count; ++i) out.push_back(shortest_decimal(values[i]));
  return out;
}

nlohmann::ordered_json mask_to_json(std::uint8_t mask) {
  auto out = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < kValveCount; ++i) out.push_back(((mask >> i) & 1u) != 0);
  return out;
}

BoardKind board_kind(const json& object) {
  const json& v = field(object, "board_kind");
  for (const auto kind : {BoardKind::Host, BoardKind::WheelBoard, BoardKind::ValveBoard}) {
    if (v == board_kind_name(kind)) return kind;
  }
  fail("field \"board_kind\" must be \"host\", \"wheel\" or \"valve\"");
}

std::array<std::uint8_t, 3> firmware(const json& object) {
  const json& v = field(object, "firmware");
  unsigned major = 0, minor = 0, patch = 0;
  char tail = 0;
  if (!v.is_string() ||
      std::sscanf(v.get<std::string>().c_str(), "%u.%u.%u%c", &major, &minor, &patch, &tail) != 3 ||
      major > 255 || minor > 255 || patch > 255) {
    fail("field \"firmware\" must be \"MAJOR.MINOR.PATCH\" with parts 0..255");
  }
  return {static_cast<std::uint8_t>(major), static_cast<std::uint8_t>(minor),
          static_cast<std::uint8_t>(patch)};
}

Message message_from_json(const std::string& type, const json& o) {
  if (type == "hello") {
    return Hello{.board_kind = board_kind(o),
                 .channel_count = integer<std::uint8_t>(o, "channels", 0),
                 .firmware_version = firmware(o)};
  }
  if (type == "heartbeat") return Heartbeat{.uptime_ms = integer<std::uint32_t>(o, "uptime_ms", 0)};
  if (type == "arm") return Arm{.armed = boolean(o, "armed")};
  if (type == "board_status") {
    BoardStatus m;
    if (boolean(o, "armed")) m.flags |= board_flag::kArmed;
    if (o.value("watchdog_active", false)) m.flags |= board_flag::kWatchdogActive;
    if (o.value("fault", false)) m.flags |= board_flag::kFault;
    m.watchdog_trips = integer<std::uint16_t>(o, "watchdog_trips", 0);
    m.crc_errors = integer<std::uint16_t>(o, "crc_errors", 0);
    m.frames_rx = integer<std::uint32_t>(o, "frames_rx", 0);
    return m;
  }
  if (type == "wheel_voltage") {
    WheelVoltage m;
    m.wheel_count = float_array(o, "volts", m.voltage_V);
    return m;
  }
  if (type == "wheel_speed") {
    WheelSpeed m;
    m.ack_seq = integer<std::uint16_t>(o, "ack_seq", 0, true);
    m.wheel_count = float_array(o, "rad_s", m.speed_rad_s);
    if (const auto it = o.find("status"); it != o.end()) {
      if (!it->is_array() || it->size() != m.wheel_count) {
        fail("field \"status\" must have one entry per wheel");
      }
      for (std::size_t i = 0; i < m.wheel_count; ++i) {
        if (!(*it)[i].is_number_integer() || (*it)[i] < 0 || (*it)[i] > 255) {
          fail("field \"status\" entries must be integers 0..255");
        }
        m.status[i] = (*it)[i].get<std::uint8_t>();
      }
    }
    return m;
  }
  if (type == "valve_command") return ValveCommand{.open_mask = valve_mask(o, "valves")};
  if (type == "valve_report") {
    return ValveReport{.ack_seq = integer<std::uint16_t>(o, "ack_seq", 0, true),
                       .applied_mask = valve_mask(o, "valves"),
                       .status = integer<std::uint8_t>(o, "status", 0)};
  }
  fail("unknown message type \"" + type +
       "\" (hello, heartbeat, arm, board_status, wheel_voltage, wheel_speed, valve_command, "
       "valve_report)");
}

struct PayloadToJson {
  nlohmann::ordered_json& out;
  void operator()(const Hello& m) const {
    out["board_kind"] = board_kind_name(m.board_kind);
    out["channels"] = m.channel_count;
    out["firmware"] = std::to_string(m.firmware_version[0]) + "." +
                      std::to_string(m.firmware_version[1]) + "." +
                      std::to_string(m.firmware_version[2]);
  }
  void operator()(const Heartbeat& m) const { out["uptime_ms"] = m.uptime_ms; }
  void operator()(const Arm& m) const { out["armed"] = m.armed; }
  void operator()(const BoardStatus& m) const {
    out["armed"] = (m.flags & board_flag::kArmed) != 0;
    out["watchdog_active"] = (m.flags & board_flag::kWatchdogActive) != 0;
    out["fault"] = (m.flags & board_flag::kFault) != 0;
    out["watchdog_trips"] = m.watchdog_trips;
    out["crc_errors"] = m.crc_errors;
    out["frames_rx"] = m.frames_rx;
  }
  void operator()(const WheelVoltage& m) const {
    out["volts"] = floats_to_json(m.voltage_V, m.wheel_count);
  }
  void operator()(const WheelSpeed& m) const {
    out["ack_seq"] = m.ack_seq;
    out["rad_s"] = floats_to_json(m.speed_rad_s, m.wheel_count);
    out["status"] = std::vector<int>(m.status.begin(), m.status.begin() + m.wheel_count);
  }
  void operator()(const ValveCommand& m) const { out["valves"] = mask_to_json(m.open_mask); }
  void operator()(const ValveReport& m) const {
    out["ack_seq"] = m.ack_seq;
    out["valves"] = mask_to_json(m.applied_mask);
    out["status"] = m.status;
  }
};

}  // namespace

protocol::Frame frame_from_json(const json& object) {
  if (!object.is_object()) fail("each line must be a JSON object");
  const json& type = field(object, "type");
  if (!type.is_string()) fail("field \"type\" must be a string");
  Frame frame;
  frame.board_id = integer<std::uint8_t>(object, "board", 0, true);
  frame.seq = integer<std::uint16_t>(object, "seq", 0);
  frame.message = message_from_json(type.get<std::string>(), object);
  return frame;
}

nlohmann::ordered_json frame_to_json(const protocol::Frame& frame) {
  nlohmann::ordered_json out;
  out["type"] = message_name(message_type(frame.message));
  out["board"] = frame.board_id;
  out["seq"] = frame.seq;
  std::visit(PayloadToJson{out}, frame.message);
  return out;
}

nlohmann::ordered_json decoder_stats_to_json(const protocol::DecoderStats& stats) {
  return nlohmann::ordered_json{{"frames", stats.frames},
          {"crc_errors", stats.crc_errors},
          {"framing_errors", stats.framing_errors},
          {"oversize_frames", stats.oversize_frames},
          {"non_finite", stats.non_finite},
          {"version_mismatches", stats.version_mismatches},
          {"bytes_discarded", stats.bytes_discarded}};
}

}  // namespace hilstation::daemon
