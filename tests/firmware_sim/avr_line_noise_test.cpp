// Line noise into the ATmega2560 builds of both boards (issue 10): 10 s of random bytes and of
// real frames with one byte changed, at the line's full rate, never arm a board or move one of
// its outputs, and leave it answering the next good frame.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "daemon/emulator/simulated_avr.hpp"
#include "protocol/frame_encoder.hpp"
#include "support/firmware_elf.hpp"
#include "support/golden_frames.hpp"

namespace hilstation::firmware_sim {
namespace {

using daemon::SimulatedAvr;
using namespace daemon::atmega2560;

bool wheel_outputs_off(const SimulatedAvr& mcu) {
  constexpr std::uint8_t kConnected = kCom1a1 | kCom1b1;
  return (mcu.reg8(kTccr1a) & kConnected) == 0 && (mcu.reg8(kTccr3a) & kConnected) == 0;
}

bool valves_closed(const SimulatedAvr& mcu) { return mcu.reg8(kPortC) == 0; }

// The frames a board would act on if they arrived whole: arm it, then drive every output.
std::vector<protocol::Frame> frames_that_would_act(std::uint8_t board_id) {
  const protocol::Message drive =
      board_id == 1 ? protocol::Message(protocol::WheelVoltage{
                          .wheel_count = 4, .voltage_V = {2.0F, -2.0F, 2.0F, -2.0F}})
                    : protocol::Message(protocol::ValveCommand{.open_mask = 0x21});
  return {protocol::Frame{.board_id = board_id, .seq = 1, .message = protocol::Arm{.armed = true}},
          protocol::Frame{.board_id = board_id, .seq = 2, .message = drive}};
}

template <class OutputsOff>
void expect_noise_moves_nothing(const char* board, std::uint8_t board_id, OutputsOff outputs_off) {
  SimulatedAvr mcu(test::firmware_elf(board), 4);
  ASSERT_TRUE(mcu.run_ms(5));  // its start-up: USART0 enabled
  std::mt19937 rng(board_id);
  std::uniform_int_distribution<int> byte(0, 255), nonzero(1, 255);
  std::bernoulli_distribution frame_next(0.5);
  std::vector<std::vector<std::uint8_t>> encoded;
  for (const auto& f : frames_that_would_act(board_id)) {
    const auto e = protocol::encode(f);
    ASSERT_TRUE(e);
    std::vector<std::uint8_t> wire;
    for (const std::byte b : e->view()) wire.push_back(std::to_integer<std::uint8_t>(b));
    encoded.push_back(std::move(wire));
  }
  // 1000 chunks of 57 bytes, each within 1 ms of the last: 11-13 s of a busy line at simavr's
  // receiving rate.
  constexpr int kChunks = 1000;
  constexpr std::size_t kChunkBytes = 57;
  int damaged_frames = 0;
  for (int chunk = 0; chunk < kChunks; ++chunk) {
    std::vector<std::uint8_t> bytes;
    while (bytes.size() < kChunkBytes) {
      if (frame_next(rng)) {
        // A real frame with one byte between its delimiters changed into another non-zero one:
        // the frame still starts and ends where it did, only its content is wrong.
        std::vector<std::uint8_t> f = encoded[static_cast<std::size_t>(chunk) % encoded.size()];
        const auto at = std::uniform_int_distribution<std::size_t>(1, f.size() - 2)(rng);
        std::uint8_t changed = f[at];
        while (changed == f[at]) changed = static_cast<std::uint8_t>(nonzero(rng));
        f[at] = changed;
        bytes.insert(bytes.end(), f.begin(), f.end());
        ++damaged_frames;
      } else {
        bytes.push_back(static_cast<std::uint8_t>(byte(rng)));
      }
    }
    mcu.send(bytes);
    while (mcu.bytes_waiting() > 0) ASSERT_TRUE(mcu.run_ms(1)) << board << " chunk " << chunk;
    ASSERT_TRUE(outputs_off(mcu)) << board << " chunk " << chunk;
    for (const auto& f : mcu.take()) {
      if (const auto* s = std::get_if<protocol::BoardStatus>(&f.message)) {
        ASSERT_FALSE(s->flags & protocol::board_flag::kArmed) << board << " chunk " << chunk;
      }
    }
  }
  EXPECT_GT(damaged_frames, 1000) << board;

  // Still alive: a good hello (its leading delimiter ends whatever the noise left half-read) is
  // answered.
  mcu.send(test::golden_wire_frames()[0]);  // the host's hello of docs/protocol.md
  ASSERT_TRUE(mcu.run_ms(20));
  int hellos = 0;
  for (const auto& f : mcu.take()) {
    if (std::holds_alternative<protocol::Hello>(f.message)) ++hellos;
  }
  EXPECT_EQ(hellos, 1) << board;
  EXPECT_TRUE(outputs_off(mcu)) << board;
}

TEST(AvrLineNoise, TenSecondsOfNoiseAndDamagedFramesNeverArmTheWheelBoardOrDriveAWheel) {
  expect_noise_moves_nothing("wheel_board", 1, wheel_outputs_off);
}

TEST(AvrLineNoise, TenSecondsOfNoiseAndDamagedFramesNeverArmTheValveBoardOrOpenAValve) {
  expect_noise_moves_nothing("valve_board", 2, valves_closed);
}

}  // namespace
}  // namespace hilstation::firmware_sim
