// The ATmega2560 build of the firmware (build/firmware/avr/*.elf) in simavr: docs/protocol.md's
// golden frames fed into the simulated USART0, the replies decoded by protocol/, and the PWM,
// direction, valve and ADC pins read and driven in the simulated MCU. The seed of the
// firmware-in-the-loop bench (issue 10).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "support/golden_frames.hpp"

extern "C" {
#include <simavr/avr_adc.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
}

// simavr's avr_terminate() frees neither all of an MCU's IRQs nor what elf_read_firmware()
// allocated besides the flash image; LeakSanitizer (the sanitizer build) reads this hook.
extern "C" const char* __lsan_default_suppressions() { return "leak:libsimavr.so\n"; }

namespace hilstation::firmware_sim {
namespace {

constexpr std::uint32_t kClock_Hz = 16'000'000;

// ATmega2560 data-space addresses (avr-libc's iom2560.h, I/O registers + 0x20).
constexpr std::uint16_t kPortA = 0x22;
constexpr std::uint16_t kPortC = 0x28;
constexpr std::uint16_t kTccr1a = 0x80;
constexpr std::uint16_t kOcr1a = 0x88;
constexpr std::uint16_t kOcr1b = 0x8A;
constexpr std::uint16_t kTccr3a = 0x90;
constexpr std::uint16_t kOcr3a = 0x98;
constexpr std::uint16_t kOcr3b = 0x9A;
constexpr std::uint8_t kCom1a1 = 1U << 7;
constexpr std::uint8_t kCom1b1 = 1U << 5;

std::string elf_path(const char* board) {
  return std::string(HILSTATION_FIRMWARE_AVR_DIR) + "/" + board + ".elf";
}


// One simulated ATmega2560 running an ELF, its USART0 wired to byte vectors.
class SimulatedAvr {
 public:
  SimulatedAvr(const std::string& elf, std::uint8_t strapped_wheels) {
    elf_firmware_t firmware{};
    if (elf_read_firmware(elf.c_str(), &firmware) != 0) {
      ADD_FAILURE() << "cannot read " << elf;
      return;
    }
    firmware.frequency = kClock_Hz;
    avr_ = avr_make_mcu_by_name("atmega2560");
    avr_init(avr_);
    avr_load_firmware(avr_, &firmware);
    std::free(firmware.flash);  // avr_load_firmware copied it
    avr_->vcc = avr_->avcc = avr_->aref = 5000;
    std::uint32_t flags = 0;  // no stdio echo of the binary frames
    avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            &SimulatedAvr::on_uart_byte, this);
    // Straps PA4/PA5 (wheel count - 1), driven from outside so that they win over the
    // firmware's pull-ups.
    avr_ioport_external_t straps{};
    straps.name = 'A';
    straps.mask = 0x30;
    straps.value = static_cast<std::uint8_t>((strapped_wheels - 1U) << 4) & 0x30U;
    avr_ioctl(avr_, AVR_IOCTL_IOPORT_SET_EXTERNAL('A'), &straps);
  }
  SimulatedAvr(const SimulatedAvr&) = delete;
  SimulatedAvr& operator=(const SimulatedAvr&) = delete;
  ~SimulatedAvr() {
    if (avr_ != nullptr) avr_terminate(avr_);
  }

  [[nodiscard]] bool loaded() const noexcept { return avr_ != nullptr; }

  // Runs the MCU for ms milliseconds of simulated time, handing USART0 the queued host bytes
  // one per byte time of the line (simavr's receive FIFO holds only a few).
  void run_ms(double ms) {
    const avr_cycle_count_t end = avr_->cycle + static_cast<avr_cycle_count_t>(ms * kClock_Hz / 1000.0);
    avr_irq_t* input = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    while (avr_->cycle < end) {
      if (!pending_.empty() && avr_->cycle >= next_byte_cycle_) {
        avr_raise_irq(input, pending_.front());
        pending_.erase(pending_.begin());
        next_byte_cycle_ = avr_->cycle + kByteCycles;
      }
      const int state = avr_run(avr_);
      ASSERT_NE(state, cpu_Crashed);
      ASSERT_NE(state, cpu_Done);
      if (poll_address_ != 0 && avr_->pc == poll_address_) {
        if (poll_entry_cycle_ != 0) poll_cycles_.push_back(avr_->cycle - poll_entry_cycle_);
        poll_entry_cycle_ = avr_->cycle;
      }
    }
  }

  // From now on, the cycles of every fw_board_poll() call (entry to next entry: the main loop
  // and the interrupts in between included) are recorded.
  void record_polls(const std::string& elf) {
    poll_address_ = symbol_address(elf, "fw_board_poll");
    ASSERT_NE(poll_address_, 0u);
    poll_cycles_.clear();
    poll_entry_cycle_ = 0;
  }
  [[nodiscard]] const std::vector<avr_cycle_count_t>& poll_cycles() const noexcept {
    return poll_cycles_;
  }

  // Queues bytes for USART0's receiver.
  void send(const std::vector<std::uint8_t>& bytes) {
    pending_.insert(pending_.end(), bytes.begin(), bytes.end());
  }
  void send(const protocol::Frame& frame) {
    const auto encoded = protocol::encode(frame);
    ASSERT_TRUE(encoded.has_value());
    std::vector<std::uint8_t> bytes;
    for (const std::byte b : encoded->view()) bytes.push_back(static_cast<std::uint8_t>(b));
    send(bytes);
  }

  // Frames transmitted since the last call.
  std::vector<protocol::Frame> take() {
    std::vector<protocol::Frame> frames;
    for (const std::uint8_t b : tx_) {
      protocol::Frame frame;
      if (decoder_.push(static_cast<std::byte>(b), frame) == protocol::DecodeStatus::Frame) {
        frames.push_back(frame);
      }
    }
    tx_.clear();
    return frames;
  }

  [[nodiscard]] std::uint8_t reg8(std::uint16_t address) const { return avr_->data[address]; }
  [[nodiscard]] std::uint16_t reg16(std::uint16_t address) const {
    return static_cast<std::uint16_t>(avr_->data[address] | (avr_->data[address + 1] << 8));
  }
  void set_adc_mV(unsigned channel, std::uint32_t mV) {
    avr_raise_irq(avr_io_getirq(avr_, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + channel), mV);
  }

 private:
  static void on_uart_byte(avr_irq_t*, std::uint32_t value, void* self) {
    static_cast<SimulatedAvr*>(self)->tx_.push_back(static_cast<std::uint8_t>(value));
  }

  // 10 bits at 57600 Bd.
  static constexpr avr_cycle_count_t kByteCycles = kClock_Hz * 10 / 57600;

  static std::uint32_t symbol_address(const std::string& elf, const std::string& name) {
    const std::string command = "avr-nm " + elf;
    FILE* nm = popen(command.c_str(), "r");
    if (nm == nullptr) return 0;
    char line[256];
    std::uint32_t address = 0;
    while (std::fgets(line, sizeof line, nm) != nullptr) {
      unsigned value = 0;
      char type = 0;
      char symbol[200] = {};
      if (std::sscanf(line, "%x %c %199s", &value, &type, symbol) == 3 && name == symbol) {
        address = value;
      }
    }
    pclose(nm);
    return address;
  }

  avr_t* avr_ = nullptr;
  std::uint32_t poll_address_ = 0;
  avr_cycle_count_t poll_entry_cycle_ = 0;
  std::vector<avr_cycle_count_t> poll_cycles_;
  std::vector<std::uint8_t> pending_;
  avr_cycle_count_t next_byte_cycle_ = 0;
  std::vector<std::uint8_t> tx_;
  protocol::FrameDecoder decoder_;
};

template <class T>
std::vector<T> messages_of(const std::vector<protocol::Frame>& frames) {
  std::vector<T> out;
  for (const auto& f : frames) {
    if (const auto* m = std::get_if<T>(&f.message)) out.push_back(*m);
  }
  return out;
}

// Golden frames by their order in docs/protocol.md.
enum Golden : std::size_t { kHelloHost, kHelloWheel, kHeartbeat, kArm, kBoardStatus, kVolts4,
                            kVolts3, kWheelSpeed, kValveCommand, kValveReport };

TEST(AvrWheelBoard, AnswersTheGoldenHelloArmAndWheelVoltageAndDrivesItsPins) {
  const auto golden = test::golden_wire_frames();
  ASSERT_EQ(golden.size(), 10u);
  SimulatedAvr mcu(elf_path("wheel_board"), 4);
  ASSERT_TRUE(mcu.loaded());
  mcu.run_ms(5);
  EXPECT_TRUE(mcu.take().empty());  // silent until spoken to

  mcu.send(golden[kHelloHost]);
  mcu.run_ms(10);
  auto hellos = messages_of<protocol::Hello>(mcu.take());
  ASSERT_EQ(hellos.size(), 1u);
  EXPECT_EQ(hellos[0], (protocol::Hello{.board_kind = protocol::BoardKind::WheelBoard,
                                        .channel_count = 4, .firmware_version = {1, 0, 0}}));

  mcu.send(golden[kArm]);
  mcu.run_ms(10);
  auto status = messages_of<protocol::BoardStatus>(mcu.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].flags, protocol::board_flag::kArmed);

  mcu.send(golden[kVolts4]);  // seq 7: 0.5, -1.25, 0, 2 V of a 5 V supply
  mcu.run_ms(20);  // 27 bytes in and 33 out at 57600 Bd: 10.5 ms
  const auto speeds = messages_of<protocol::WheelSpeed>(mcu.take());
  ASSERT_EQ(speeds.size(), 1u);
  EXPECT_EQ(speeds[0].ack_seq, 7);
  EXPECT_EQ(speeds[0].wheel_count, 4);
  // Duty of an 800-count period, high for OCR + 1 counts: 10 %, 25 %, off, 40 %; wheel 2
  // reversed on PA1.
  EXPECT_EQ(mcu.reg16(kOcr1a), 79);
  EXPECT_EQ(mcu.reg16(kOcr1b), 199);
  EXPECT_EQ(mcu.reg16(kOcr3b), 319);
  EXPECT_TRUE(mcu.reg8(kTccr1a) & kCom1a1);
  EXPECT_FALSE(mcu.reg8(kTccr3a) & kCom1a1);  // COM3A1: wheel 3 at 0 V is disconnected
  EXPECT_EQ(mcu.reg8(kPortA) & 0x0F, 0x02);

  // No command for the watchdog time (250 ms from the last at 30 ms): a board_status at
  // once, every PWM output disconnected.
  mcu.run_ms(225);
  EXPECT_TRUE(mcu.take().empty());
  mcu.run_ms(15);
  status = messages_of<protocol::BoardStatus>(mcu.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].flags, protocol::board_flag::kArmed | protocol::board_flag::kWatchdogActive);
  EXPECT_EQ(status[0].watchdog_trips, 1);
  EXPECT_FALSE(mcu.reg8(kTccr1a) & (kCom1a1 | kCom1b1));
  EXPECT_FALSE(mcu.reg8(kTccr3a) & (kCom1a1 | kCom1b1));
}

TEST(AvrWheelBoard, ReportsTheTachometerVoltageOnTheAdcAsSpeed) {
  SimulatedAvr mcu(elf_path("wheel_board"), 3);
  ASSERT_TRUE(mcu.loaded());
  mcu.set_adc_mV(0, 3750);  // 768 counts: +256 of 512 = half of +523.6 rad/s
  mcu.set_adc_mV(1, 1250);  // 256 counts: -261.8 rad/s
  mcu.run_ms(100);  // the filter settles (4.5 ms time constant)
  mcu.send(protocol::Frame{.board_id = 1, .seq = 3,
                           .message = protocol::WheelVoltage{.wheel_count = 3, .voltage_V = {}}});
  mcu.run_ms(20);
  const auto speeds = messages_of<protocol::WheelSpeed>(mcu.take());
  ASSERT_EQ(speeds.size(), 1u);
  EXPECT_EQ(speeds[0].wheel_count, 3);  // the straps
  EXPECT_NEAR(speeds[0].speed_rad_s[0], 261.8F, 1.1F);  // one ADC count is 1.02 rad/s
  EXPECT_NEAR(speeds[0].speed_rad_s[1], -261.8F, 1.1F);
  EXPECT_EQ(speeds[0].status[0], protocol::wheel_flag::kWatchdogZeroed);  // disarmed
}

TEST(AvrValveBoard, OpensTheGoldenValveCommandsValvesOnPortCAndClosesThemOnTheWatchdog) {
  const auto golden = test::golden_wire_frames();
  ASSERT_EQ(golden.size(), 10u);
  SimulatedAvr mcu(elf_path("valve_board"), 4);
  ASSERT_TRUE(mcu.loaded());
  mcu.run_ms(5);
  mcu.send(protocol::Frame{.board_id = 2, .seq = 0, .message = protocol::Arm{.armed = true}});
  mcu.run_ms(10);
  ASSERT_EQ(messages_of<protocol::BoardStatus>(mcu.take()).size(), 1u);
  mcu.send(golden[kValveCommand]);  // seq 3: valves 1 and 6
  mcu.run_ms(5);
  const auto reports = messages_of<protocol::ValveReport>(mcu.take());
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].ack_seq, 3);
  EXPECT_EQ(reports[0].status, 0);
  EXPECT_EQ(mcu.reg8(kPortC), 0x21);
  mcu.run_ms(250);
  EXPECT_EQ(mcu.reg8(kPortC), 0x00);
  const auto status = messages_of<protocol::BoardStatus>(mcu.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_TRUE(status[0].flags & protocol::board_flag::kWatchdogActive);
}

// Runs a board at its session rate for 2 s (a command and its report each period) in simavr,
// which counts the MCU's cycles exactly. Printed and returned: the worst poll (a frame handled,
// its report encoded and queued, a control tick) and the core's share of the 16 MHz: the cycles
// of every poll beyond those of an idle one (no tick, no byte), interrupts included.
struct LoadFigures {
  avr_cycle_count_t worst_poll = 0;
  avr_cycle_count_t idle_poll = 0;
  double load = 0.0;
};

template <class Report>
LoadFigures measure_load(const char* board, std::uint8_t board_id, double rate_Hz,
                         const protocol::Message& command) {
  SimulatedAvr mcu(elf_path(board), 4);
  EXPECT_TRUE(mcu.loaded());
  mcu.run_ms(5);
  mcu.send(protocol::Frame{.board_id = board_id, .seq = 0, .message = protocol::Arm{.armed = true}});
  mcu.run_ms(10);
  mcu.record_polls(elf_path(board));
  const int periods = static_cast<int>(2.0 * rate_Hz);
  for (int k = 0; k < periods; ++k) {
    mcu.send(protocol::Frame{.board_id = board_id, .seq = static_cast<std::uint16_t>(k + 1),
                             .message = command});
    mcu.run_ms(1000.0 / rate_Hz);
  }
  EXPECT_EQ(messages_of<Report>(mcu.take()).size(), static_cast<std::size_t>(periods));
  LoadFigures f;
  const auto& polls = mcu.poll_cycles();
  f.worst_poll = *std::max_element(polls.begin(), polls.end());
  f.idle_poll = *std::min_element(polls.begin(), polls.end());
  avr_cycle_count_t total = 0;
  for (const auto cycles : polls) total += cycles;
  f.load = static_cast<double>(total - f.idle_poll * polls.size()) / static_cast<double>(total);
  std::printf("%s at %.0f Hz: worst poll %llu cycles (%.0f us), idle poll %llu cycles, "
              "load %.2f %% of 16 MHz\n",
              board, rate_Hz, static_cast<unsigned long long>(f.worst_poll),
              static_cast<double>(f.worst_poll) / 16.0,
              static_cast<unsigned long long>(f.idle_poll), 100.0 * f.load);
  return f;
}

// Issue 10: the core stays under 10 % of the MCU at the session rates (config/rwa_*.toml: 50 Hz,
// here with 4 wheels; config/safe_*.toml: 10 Hz), and no poll takes a millisecond (the next
// tick would come late).
TEST(AvrBoardTiming, TheCoreStaysUnderTenPercentOfTheMcuAtTheSessionRates) {
  const auto wheels = measure_load<protocol::WheelSpeed>(
      "wheel_board", 1, 50.0,
      protocol::WheelVoltage{.wheel_count = 4, .voltage_V = {1.0F, -2.0F, 3.0F, -4.0F}});
  EXPECT_LT(wheels.load, 0.10);
  EXPECT_LT(wheels.worst_poll, kClock_Hz / 1000);
  const auto valves = measure_load<protocol::ValveReport>("valve_board", 2, 10.0,
                                                          protocol::ValveCommand{.open_mask = 0x11});
  EXPECT_LT(valves.load, 0.10);
  EXPECT_LT(valves.worst_poll, kClock_Hz / 1000);
}

}  // namespace
}  // namespace hilstation::firmware_sim
