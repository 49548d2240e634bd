#include "firmware/firmware_test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "protocol/frame_encoder.hpp"

namespace hilstation::firmware_test {

protocol::Frame to_cpp(const fw_frame& f) {
  protocol::Frame out{.board_id = f.board_id, .seq = f.seq, .message = {}};
  switch (f.type) {
    case FW_MSG_HELLO:
      out.message = protocol::Hello{
          .board_kind = static_cast<protocol::BoardKind>(f.u.hello.board_kind),
          .channel_count = f.u.hello.channel_count,
          .firmware_version = {f.u.hello.firmware_version[0], f.u.hello.firmware_version[1],
                               f.u.hello.firmware_version[2]}};
      break;
    case FW_MSG_HEARTBEAT:
      out.message = protocol::Heartbeat{.uptime_ms = f.u.heartbeat_uptime_ms};
      break;
    case FW_MSG_ARM: out.message = protocol::Arm{.armed = f.u.arm}; break;
    case FW_MSG_BOARD_STATUS:
      out.message = protocol::BoardStatus{.flags = f.u.board_status.flags,
                                          .watchdog_trips = f.u.board_status.watchdog_trips,
                                          .crc_errors = f.u.board_status.crc_errors,
                                          .frames_rx = f.u.board_status.frames_rx};
      break;
    case FW_MSG_WHEEL_VOLTAGE: {
      protocol::WheelVoltage m{.wheel_count = f.u.wheel_voltage.wheel_count, .voltage_V = {}};
      for (std::size_t i = 0; i < m.wheel_count; ++i) m.voltage_V[i] = f.u.wheel_voltage.voltage_V[i];
      out.message = m;
      break;
    }
    case FW_MSG_WHEEL_SPEED: {
      protocol::WheelSpeed m{.ack_seq = f.u.wheel_speed.ack_seq,
                             .wheel_count = f.u.wheel_speed.wheel_count, .speed_rad_s = {},
                             .status = {}};
      for (std::size_t i = 0; i < m.wheel_count; ++i) {
        m.speed_rad_s[i] = f.u.wheel_speed.speed_rad_s[i];
        m.status[i] = f.u.wheel_speed.status[i];
      }
      out.message = m;
      break;
    }
    case FW_MSG_VALVE_COMMAND:
      out.message = protocol::ValveCommand{.open_mask = f.u.valve_open_mask};
      break;
    case FW_MSG_VALVE_REPORT:
      out.message = protocol::ValveReport{.ack_seq = f.u.valve_report.ack_seq,
                                          .applied_mask = f.u.valve_report.applied_mask,
                                          .status = f.u.valve_report.status};
      break;
    default: ADD_FAILURE() << "unknown firmware message type " << int{f.type};
  }
  return out;
}

fw_frame to_c(const protocol::Frame& frame) {
  fw_frame f{};
  f.type = static_cast<std::uint8_t>(protocol::message_type(frame.message));
  f.board_id = frame.board_id;
  f.seq = frame.seq;
  std::visit(
      [&f](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, protocol::Hello>) {
          f.u.hello.board_kind = static_cast<std::uint8_t>(m.board_kind);
          f.u.hello.channel_count = m.channel_count;
          for (std::size_t i = 0; i < 3; ++i) f.u.hello.firmware_version[i] = m.firmware_version[i];
        } else if constexpr (std::is_same_v<T, protocol::Heartbeat>) {
          f.u.heartbeat_uptime_ms = m.uptime_ms;
        } else if constexpr (std::is_same_v<T, protocol::Arm>) {
          f.u.arm = m.armed;
        } else if constexpr (std::is_same_v<T, protocol::BoardStatus>) {
          f.u.board_status = {m.flags, m.watchdog_trips, m.crc_errors, m.frames_rx};
        } else if constexpr (std::is_same_v<T, protocol::WheelVoltage>) {
          f.u.wheel_voltage.wheel_count = m.wheel_count;
          for (std::size_t i = 0; i < FW_MAX_WHEELS; ++i) f.u.wheel_voltage.voltage_V[i] = m.voltage_V[i];
        } else if constexpr (std::is_same_v<T, protocol::WheelSpeed>) {
          f.u.wheel_speed.ack_seq = m.ack_seq;
          f.u.wheel_speed.wheel_count = m.wheel_count;
          for (std::size_t i = 0; i < FW_MAX_WHEELS; ++i) {
            f.u.wheel_speed.speed_rad_s[i] = m.speed_rad_s[i];
            f.u.wheel_speed.status[i] = m.status[i];
          }
        } else if constexpr (std::is_same_v<T, protocol::ValveCommand>) {
          f.u.valve_open_mask = m.open_mask;
        } else {
          f.u.valve_report = {m.ack_seq, m.applied_mask, m.status};
        }
      },
      frame.message);
  return f;
}


protocol::Frame random_frame(std::mt19937_64& rng) {
  auto u8 = [&rng] { return static_cast<std::uint8_t>(rng()); };
  auto u16 = [&rng] { return static_cast<std::uint16_t>(rng()); };
  auto f32 = [&rng] {
    // Any finite bit pattern: denormals, -0 and the extremes included.
    for (;;) {
      const auto bits = static_cast<std::uint32_t>(rng());
      const float v = std::bit_cast<float>(bits);
      if (std::isfinite(v)) return v;
    }
  };
  const auto count = static_cast<std::uint8_t>(1 + rng() % FW_MAX_WHEELS);
  protocol::Frame f{.board_id = u8(), .seq = u16(), .message = {}};
  switch (rng() % 8) {
    case 0:
      f.message = protocol::Hello{.board_kind = static_cast<protocol::BoardKind>(rng() % 3),
                                  .channel_count = u8(), .firmware_version = {u8(), u8(), u8()}};
      break;
    case 1: f.message = protocol::Heartbeat{.uptime_ms = static_cast<std::uint32_t>(rng())}; break;
    case 2: f.message = protocol::Arm{.armed = (rng() & 1U) != 0}; break;
    case 3:
      f.message = protocol::BoardStatus{.flags = u8(), .watchdog_trips = u16(),
                                        .crc_errors = u16(),
                                        .frames_rx = static_cast<std::uint32_t>(rng())};
      break;
    case 4: {
      protocol::WheelVoltage m{.wheel_count = count, .voltage_V = {}};
      for (std::size_t i = 0; i < count; ++i) m.voltage_V[i] = f32();
      f.message = m;
      break;
    }
    case 5: {
      protocol::WheelSpeed m{.ack_seq = u16(), .wheel_count = count, .speed_rad_s = {}, .status = {}};
      for (std::size_t i = 0; i < count; ++i) {
        m.speed_rad_s[i] = f32();
        m.status[i] = u8();
      }
      f.message = m;
      break;
    }
    case 6: f.message = protocol::ValveCommand{.open_mask = u8()}; break;
    default:
      f.message = protocol::ValveReport{.ack_seq = u16(), .applied_mask = u8(), .status = u8()};
  }
  return f;
}

std::vector<std::uint8_t> wire_of(const protocol::Frame& frame) {
  const auto encoded = protocol::encode(frame);
  EXPECT_TRUE(encoded.has_value());
  std::vector<std::uint8_t> out;
  for (const std::byte b : encoded->view()) out.push_back(static_cast<std::uint8_t>(b));
  return out;
}

fw_board_config board_config(std::uint8_t board_id) {
  return fw_board_config{.board_id = board_id,
                         .watchdog_ms = 250,
                         .status_period_ms = 1000,
                         .report_period_ms = 0,
                         .firmware_version = {1, 0, 0}};
}

Bench::Bench() { fw_host_port_init(&port_); }

void Bench::init_wheels(const fw_wheel_config& wheels, const fw_board_config& board) {
  is_valve_ = false;
  fw_wheel_board_init(&wheels_, &board, &wheels, &port_.hal);
}

void Bench::init_valves(const fw_valve_config& valves, const fw_board_config& board) {
  is_valve_ = true;
  fw_valve_board_init(&valves_, &board, &valves, &port_.hal);
}

fw_board& Bench::board() noexcept { return is_valve_ ? valves_.board : wheels_.board; }

void Bench::poll() { fw_board_poll(&board()); }

void Bench::send(const protocol::Frame& frame) { send_bytes(wire_of(frame)); }

void Bench::send_bytes(std::span<const std::uint8_t> bytes) {
  ASSERT_EQ(fw_host_port_feed(&port_, bytes.data(), bytes.size()), bytes.size());
  poll();
}

void Bench::advance_to(std::uint32_t t_ms) {
  port_.now_ms = t_ms;
  poll();
}

void Bench::run_to(std::uint32_t t_ms) {
  while (port_.now_ms != t_ms) {
    ++port_.now_ms;
    poll();
  }
}

std::vector<protocol::Frame> Bench::take() {
  std::vector<std::uint8_t> bytes(FW_HOST_TX_BYTES);
  bytes.resize(fw_host_port_take(&port_, bytes.data(), bytes.size()));
  std::vector<protocol::Frame> frames;
  for (const std::uint8_t b : bytes) {
    protocol::Frame frame;
    if (host_decoder_.push(static_cast<std::byte>(b), frame) == protocol::DecodeStatus::Frame) {
      frames.push_back(frame);
    }
  }
  return frames;
}

protocol::Frame arm(bool armed, std::uint8_t board_id, std::uint16_t seq) {
  return {.board_id = board_id, .seq = seq, .message = protocol::Arm{.armed = armed}};
}

protocol::Frame volts(std::vector<float> v, std::uint16_t seq, std::uint8_t board_id) {
  protocol::WheelVoltage m{.wheel_count = static_cast<std::uint8_t>(v.size()), .voltage_V = {}};
  for (std::size_t i = 0; i < v.size(); ++i) m.voltage_V[i] = v[i];
  return {.board_id = board_id, .seq = seq, .message = m};
}

protocol::Frame valves(std::uint8_t mask, std::uint16_t seq, std::uint8_t board_id) {
  return {.board_id = board_id, .seq = seq, .message = protocol::ValveCommand{.open_mask = mask}};
}

}  // namespace hilstation::firmware_test
