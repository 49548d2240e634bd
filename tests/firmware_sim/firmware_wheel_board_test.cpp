// The firmware-in-the-loop wheel board (daemon/emulator/firmware_wheel_board): the ATmega2560
// wheel firmware in simavr driving the bench wheels, fed and read as the emulator's radio does.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/emulator/firmware_wheel_board.hpp"
#include "protocol/frame_encoder.hpp"
#include "sim/attitude/wheel_motor.hpp"
#include "support/firmware_elf.hpp"

namespace hilstation::firmware_sim {
namespace {

using namespace std::chrono_literals;
using daemon::FirmwareWheelBoard;
using daemon::FirmwareWheelBoardConfig;

const std::string kWheelElf = test::wheel_firmware_elf();

FirmwareWheelBoardConfig lab_board(int wheels) {
  FirmwareWheelBoardConfig c;
  c.elf = kWheelElf;
  c.wheels.clear();
  for (int i = 1; i <= wheels; ++i)
    c.wheels.push_back(sim::wheel_motor_params(i, sim::ModelProfile::Lab));
  return c;
}

// The board and its clock; frames go in as the radio hands them over (a frame's bytes at the
// arrival of its delimiter) and everything the firmware sends is kept.
class Bench {
 public:
  explicit Bench(FirmwareWheelBoardConfig config)
      : board_(std::move(config), rng_, timing::TimePoint{}) {}

  void send(const protocol::Message& message) {
    const auto encoded =
        protocol::encode(protocol::Frame{.board_id = 1, .seq = seq_++, .message = message});
    ASSERT_TRUE(encoded.has_value());
    // The last byte arrives a frame's byte times after now, as over the radio.
    const auto bytes = encoded->view();
    now_ += std::chrono::microseconds(174 * bytes.size());
    board_.receive(bytes, now_, frames_);
  }
  void run_for(std::chrono::nanoseconds d) {
    now_ += d;
    board_.tick(now_, frames_);
  }
  template <class T>
  std::vector<T> sent() const {
    std::vector<T> out;
    for (const auto& f : frames_) {
      if (const auto* m = std::get_if<T>(&f.message)) out.push_back(*m);
    }
    return out;
  }
  [[nodiscard]] std::uint16_t last_seq() const { return static_cast<std::uint16_t>(seq_ - 1); }
  FirmwareWheelBoard& board() { return board_; }

 private:
  std::mt19937_64 rng_{1};
  FirmwareWheelBoard board_;
  timing::TimePoint now_{};
  std::uint16_t seq_ = 0;
  std::vector<protocol::Frame> frames_;
};

protocol::WheelVoltage volts(float v1, float v2, float v3) {
  return protocol::WheelVoltage{.wheel_count = 3, .voltage_V = {v1, v2, v3, 0.0F}};
}

TEST(FirmwareWheelBoard, DrivesTheWheelsWithItsPwmAndReportsTheirSpeedThroughItsAdc) {
  Bench bench(lab_board(3));
  bench.send(protocol::Hello{});
  bench.run_for(10ms);
  const auto hellos = bench.sent<protocol::Hello>();
  ASSERT_EQ(hellos.size(), 1u);
  EXPECT_EQ(hellos[0].channel_count, 3);  // the straps
  bench.send(protocol::Arm{.armed = true});
  bench.run_for(10ms);
  for (int k = 0; k < 150; ++k) {  // 3 s at 50 Hz
    bench.send(volts(3.0F, -3.0F, 0.0F));
    bench.run_for(20ms);
  }
  // 3 V of the 5 V supply is 480 of the PWM's 800 steps: exactly 3 V; the direction pin signs it.
  EXPECT_DOUBLE_EQ(bench.board().wheel(0).voltage_V, 3.0);
  EXPECT_DOUBLE_EQ(bench.board().wheel(1).voltage_V, -3.0);
  EXPECT_EQ(bench.board().wheel(2).voltage_V, 0.0);
  EXPECT_EQ(bench.board().wheel(2).duty, 0.0);  // the compare output disconnected
  const double true_rad_s = bench.board().wheel(0).speed_rad_s;
  const double reversed_rad_s = bench.board().wheel(1).speed_rad_s;
  EXPECT_GT(true_rad_s, 250.0);  // near the 3 V steady state (~326 rad/s)
  EXPECT_LT(reversed_rad_s, -250.0);
  const auto reports = bench.sent<protocol::WheelSpeed>();
  ASSERT_EQ(reports.size(), 150u);  // every command answered
  const protocol::WheelSpeed& last = reports.back();
  EXPECT_EQ(last.ack_seq, bench.last_seq());
  EXPECT_EQ(last.status[0], 0);
  // The mean of the last 20 ms of ADC samples: within two counts (1.02 rad/s each) of the true
  // speed at the end of a spin-up that has nearly settled.
  EXPECT_NEAR(last.speed_rad_s[0], true_rad_s, 2.1);
  EXPECT_NEAR(last.speed_rad_s[1], reversed_rad_s, 2.1);
  EXPECT_NEAR(last.speed_rad_s[2], 0.0, 1.1);
  EXPECT_EQ(bench.board().mcu().decoder_stats().bytes_discarded, 0u);

  // No command for the firmware's 250 ms watchdog: every PWM output off, the wheels coast down.
  bench.run_for(260ms);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(bench.board().wheel(i).duty, 0.0) << "wheel " << i + 1;
    EXPECT_EQ(bench.board().wheel(i).voltage_V, 0.0) << "wheel " << i + 1;
  }
  EXPECT_LT(bench.board().wheel(0).speed_rad_s, true_rad_s);
  const auto status = bench.sent<protocol::BoardStatus>();
  ASSERT_FALSE(status.empty());
  EXPECT_TRUE(status.back().flags & protocol::board_flag::kWatchdogActive);
}

TEST(FirmwareWheelBoard, RefusesAFileTheAtmega2560CannotRunNamingWhatIsWrong) {
  const auto refused = [](const std::filesystem::path& elf) -> std::string {
    FirmwareWheelBoardConfig c = lab_board(3);
    c.elf = elf;
    std::mt19937_64 rng(1);
    try {
      FirmwareWheelBoard board(c, rng, timing::TimePoint{});
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_NE(refused("/nonexistent/wheel_board.elf").find("no such file"), std::string::npos);
  EXPECT_NE(refused(HILSTATION_FIRMWARE_AVR_DIR).find("not a regular file"), std::string::npos);
  const std::filesystem::path text = std::filesystem::temp_directory_path() / "not-an-elf.txt";
  std::ofstream(text) << "hello\n";
  EXPECT_NE(refused(text).find("not an ELF file"), std::string::npos);
  EXPECT_NE(refused("/proc/self/exe").find("not for an AVR"),
            std::string::npos);  // this test, x86-64
  std::filesystem::remove(text);
}

TEST(FirmwareWheelBoard, RefusesALineWhoseBaudIsNotTheFirmwares) {
  FirmwareWheelBoardConfig c = lab_board(3);
  c.baud_Bd = 115200.0;
  std::mt19937_64 rng(1);
  try {
    FirmwareWheelBoard board(c, rng, timing::TimePoint{});
    ADD_FAILURE() << "a 57600 Bd firmware was accepted on a 115200 Bd line";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("USART0 runs at 57143 Bd, the line at 115200 Bd"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hilstation::firmware_sim
