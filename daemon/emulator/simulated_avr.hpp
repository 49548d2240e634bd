#pragma once
// One simulated ATmega2560 at 16 MHz running a firmware ELF in simavr (libsimavr-dev), cycle for
// cycle: the firmware-in-the-loop bench's MCU (docs/firmware.md). USART0 is wired to byte queues:
// the host's bytes enter its receiver one per byte time of the line, or of simavr's receiver when
// that is longer (it takes a byte per its own frame time from the firmware's divisor and frame
// format, 57 143 Bd for 57 600 at 16 MHz, so a continuous stream at the host's rate filled its
// 64-byte FIFO and lost bytes; a real receiver resynchronises on each start bit); its
// transmitted bytes are decoded by protocol::FrameDecoder. The pins and registers are read and
// the ADC inputs driven from outside. No clock: time is the MCU's cycle count, which the owner
// advances.

#include <cstdint>
#include <deque>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "protocol/frame_decoder.hpp"
#include "protocol/messages.hpp"

struct avr_t;
struct avr_irq_t;
struct avr_uart_t;

namespace hilstation::daemon {

// ATmega2560 data-space addresses (avr-libc's iom2560.h: I/O registers + 0x20).
namespace atmega2560 {
inline constexpr std::uint16_t kPinA = 0x20;
inline constexpr std::uint16_t kPortA = 0x22;
inline constexpr std::uint16_t kPortC = 0x28;
inline constexpr std::uint16_t kTccr1a = 0x80;
inline constexpr std::uint16_t kOcr1a = 0x88;
inline constexpr std::uint16_t kOcr1b = 0x8A;
inline constexpr std::uint16_t kTccr3a = 0x90;
inline constexpr std::uint16_t kOcr3a = 0x98;
inline constexpr std::uint16_t kOcr3b = 0x9A;
inline constexpr std::uint16_t kUcsr0a = 0xC0;
inline constexpr std::uint16_t kUbrr0 = 0xC4;
inline constexpr std::uint8_t kCom1a1 = 1U << 7;  // COMnA1 in TCCRnA: OCnA connected
inline constexpr std::uint8_t kCom1b1 = 1U << 5;  // COMnB1: OCnB connected
inline constexpr std::uint8_t kU2x0 = 1U << 1;    // UCSR0A: double speed
}  // namespace atmega2560

class SimulatedAvr {
 public:
  static constexpr std::uint32_t kClock_Hz = 16'000'000;

  // Loads `elf` into a fresh ATmega2560 with the wheel-count straps PA4/PA5 driven to
  // strapped_wheels - 1 (1..4), and paces the host's bytes at `baud_Bd` (10 bits a byte).
  // Throws std::invalid_argument naming the problem: no such file, unreadable, not an ELF, an ELF
  // for another machine, or for another AVR than the ATmega2560's avr6 core; a rate <= 0.
  SimulatedAvr(const std::filesystem::path& elf, std::uint8_t strapped_wheels,
               double baud_Bd = 57600.0);
  SimulatedAvr(const SimulatedAvr&) = delete;
  SimulatedAvr& operator=(const SimulatedAvr&) = delete;
  ~SimulatedAvr();

  [[nodiscard]] std::uint64_t cycle() const noexcept;
  [[nodiscard]] static std::uint64_t cycles_of_ms(double ms) noexcept {
    return static_cast<std::uint64_t>(ms * kClock_Hz / 1000.0);
  }

  // Runs the MCU up to `end_cycle`, handing USART0 the queued bytes at their cycles. False once
  // the MCU has crashed or stopped (simavr's cpu_Crashed / cpu_Done: the firmware ran off its
  // code or slept with interrupts off); it then runs no more.
  [[nodiscard]] bool run_until(std::uint64_t end_cycle);
  [[nodiscard]] bool run_ms(double ms) { return run_until(cycle() + cycles_of_ms(ms)); }
  [[nodiscard]] bool stopped() const noexcept { return stopped_; }
  [[nodiscard]] std::uint32_t pc() const noexcept;  // byte address

  // Queues bytes for USART0's receiver: the first not before `first_cycle` (nor before the
  // previous byte's time is over), each next one a byte time later.
  void send(std::span<const std::uint8_t> bytes, std::uint64_t first_cycle);
  void send(std::span<const std::uint8_t> bytes) { send(bytes, cycle()); }
  // The frame's encoding (false: the protocol refuses to encode it).
  [[nodiscard]] bool send(const protocol::Frame& frame);
  [[nodiscard]] std::size_t bytes_waiting() const noexcept { return pending_.size(); }
  [[nodiscard]] std::uint64_t byte_cycles() const noexcept { return byte_cycles_; }

  // Frames decoded from USART0's output since the last call, appended to `out`.
  void take(std::vector<protocol::Frame>& out);
  [[nodiscard]] std::vector<protocol::Frame> take();
  // The decoder of USART0's output: every byte it rejected (CRC, framing, version, ...) is a
  // firmware bug or a simulation fault, never line noise.
  [[nodiscard]] const protocol::DecoderStats& decoder_stats() const noexcept {
    return decoder_.stats();
  }

  [[nodiscard]] std::uint8_t reg8(std::uint16_t address) const noexcept;
  [[nodiscard]] std::uint16_t reg16(std::uint16_t address) const noexcept;
  // ADC input `channel` (0..15) at `mV` against the 5 V AVcc reference.
  void set_adc_mV(unsigned channel, std::uint32_t mV);

  // USART0's rate as the firmware set it (UBRR0 and U2X0), in Bd, and simavr's time for one
  // received byte at that rate, in cycles.
  [[nodiscard]] double usart0_baud_Bd() const noexcept;
  [[nodiscard]] std::uint64_t usart0_byte_cycles() const noexcept;

  // From now on, the cycles of every call of the function at `symbol` (entry to next entry: the
  // main loop and the interrupts in between included) are recorded; the symbol's address comes
  // from avr-nm on `elf`. False when avr-nm or the symbol is missing.
  [[nodiscard]] bool record_calls(const std::filesystem::path& elf, const std::string& symbol);
  [[nodiscard]] const std::vector<std::uint64_t>& call_cycles() const noexcept {
    return call_cycles_;
  }

 private:
  struct TimedByte {
    std::uint8_t value = 0;
    std::uint64_t cycle = 0;
  };
  static void on_uart_byte(avr_irq_t* irq, std::uint32_t value, void* self);

  avr_t* avr_ = nullptr;
  avr_irq_t* uart_input_ = nullptr;
  avr_uart_t* uart0_ = nullptr;
  std::uint64_t byte_cycles_;
  std::deque<TimedByte> pending_;
  std::uint64_t next_byte_cycle_ = 0;
  std::vector<std::uint8_t> tx_;
  protocol::FrameDecoder decoder_;
  bool stopped_ = false;
  std::uint32_t call_address_ = 0;
  std::uint64_t call_entry_cycle_ = 0;
  std::vector<std::uint64_t> call_cycles_;
};

}  // namespace hilstation::daemon
