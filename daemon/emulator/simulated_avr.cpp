#include "daemon/emulator/simulated_avr.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "protocol/frame_encoder.hpp"

extern "C" {
#include <simavr/avr_adc.h>
#include <simavr/avr_extint.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
}

// simavr's avr_terminate() frees neither all of an MCU's IRQs nor what elf_read_firmware()
// allocated besides the flash image; LeakSanitizer (the sanitizer build) reads this hook.
extern "C" const char* __lsan_default_suppressions() { return "leak:libsimavr.so\n"; }

namespace hilstation::daemon {
namespace {

constexpr std::uint16_t kEmAvr = 83;          // ELF e_machine of Atmel AVR
constexpr std::uint32_t kAvrMachMask = 0x7F;  // e_flags: the AVR core avr-gcc built for
constexpr std::uint32_t kAvr6 = 6;            // avr6: 256 KiB flash, 3-byte PC (ATmega2560/2561)

// Refuses, naming the file and what is wrong, anything simavr's ATmega2560 cannot run: simavr
// itself loads any ELF it can parse and runs whatever its bytes decode to.
void check_elf(const std::filesystem::path& elf) {
  const std::string name = elf.string();
  std::error_code ec;
  if (!std::filesystem::exists(elf, ec))
    throw std::invalid_argument("firmware " + name + ": no such file");
  if (!std::filesystem::is_regular_file(elf, ec)) {
    throw std::invalid_argument("firmware " + name + ": not a regular file");
  }
  std::ifstream in(elf, std::ios::binary);
  std::array<unsigned char, 52> header{};  // an ELF32 header
  if (!in) throw std::invalid_argument("firmware " + name + ": cannot be read");
  in.read(reinterpret_cast<char*>(header.data()), header.size());
  if (in.gcount() != static_cast<std::streamsize>(header.size()) || header[0] != 0x7F ||
      header[1] != 'E' || header[2] != 'L' || header[3] != 'F') {
    throw std::invalid_argument("firmware " + name +
                                ": not an ELF file (build it with "
                                "./scripts/build-firmware.sh: build/firmware/avr/wheel_board.elf)");
  }
  const std::uint16_t machine = static_cast<std::uint16_t>(header[18] | (header[19] << 8));
  if (header[4] != 1 || header[5] != 1 || machine != kEmAvr) {
    throw std::invalid_argument("firmware " + name + ": an ELF for machine " +
                                std::to_string(machine) + ", not for an AVR (" +
                                std::to_string(kEmAvr) + ")");
  }
  const std::uint32_t flags = static_cast<std::uint32_t>(header[36]) |
                              (static_cast<std::uint32_t>(header[37]) << 8) |
                              (static_cast<std::uint32_t>(header[38]) << 16) |
                              (static_cast<std::uint32_t>(header[39]) << 24);
  if ((flags & kAvrMachMask) != kAvr6) {
    throw std::invalid_argument("firmware " + name + ": built for the avr" +
                                std::to_string(flags & kAvrMachMask) +
                                " core, not the ATmega2560's avr6 (avr-gcc -mmcu=atmega2560)");
  }
}

// simavr logs to stdout, where `hilstation emulate` prints its one machine-readable line: its
// errors and warnings go to stderr (the emulator's log), its chatter ("Loaded 9500 .text") nowhere.
void simavr_to_stderr(avr_t*, const int level, const char* format, va_list arguments) {
  if (level > LOG_WARNING) return;
  std::fputs("simavr: ", stderr);
  std::vfprintf(stderr, format, arguments);
}

std::uint64_t byte_cycles_of(double baud_Bd) {
  if (!(baud_Bd > 0.0)) throw std::invalid_argument("USART0 needs a line rate above 0 Bd");
  return static_cast<std::uint64_t>(SimulatedAvr::kClock_Hz * 10.0 / baud_Bd);
}

}  // namespace

SimulatedAvr::SimulatedAvr(const std::filesystem::path& elf, std::uint8_t strapped_wheels,
                           double baud_Bd)
    : byte_cycles_(byte_cycles_of(baud_Bd)) {
  check_elf(elf);
  avr_global_logger_set(simavr_to_stderr);
  elf_firmware_t firmware{};
  if (elf_read_firmware(elf.string().c_str(), &firmware) != 0) {
    throw std::invalid_argument("firmware " + elf.string() + ": simavr cannot load this ELF");
  }
  const std::string mmcu(firmware.mmcu);
  if (!mmcu.empty() && mmcu != "atmega2560") {
    std::free(firmware.flash);
    throw std::invalid_argument("firmware " + elf.string() + ": its .mmcu section names " + mmcu +
                                ", the bench is an ATmega2560");
  }
  firmware.frequency = kClock_Hz;
  avr_ = avr_make_mcu_by_name("atmega2560");
  avr_init(avr_);
  avr_load_firmware(avr_, &firmware);
  std::free(firmware.flash);  // avr_load_firmware copied it
  avr_->vcc = avr_->avcc = avr_->aref = 5000;
  // simavr polls every external interrupt pin held low each cycle by default ("strict" level
  // triggering, masked or not): the idle firmware's floating INT pins made simavr run at 10 MHz
  // instead of 60. The firmware uses no external interrupt.
  for (std::uint8_t i = 0; i < 8; ++i) avr_extint_set_strict_lvl_trig(avr_, i, 0);
  std::uint32_t flags = 0;  // no stdio echo of the binary frames
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          &SimulatedAvr::on_uart_byte, this);
  uart_input_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  for (avr_io_t* io = avr_->io_port; io != nullptr; io = io->next) {
    auto* uart = reinterpret_cast<avr_uart_t*>(io);  // avr_uart_t starts with its avr_io_t
    if (std::strcmp(io->kind, "uart") == 0 && uart->name == '0') uart0_ = uart;
  }
  if (uart0_ == nullptr) throw std::logic_error("simavr's atmega2560 has no UART0");
  // Straps PA4/PA5 (wheel count - 1), driven from outside so that they win over the firmware's
  // pull-ups.
  avr_ioport_external_t straps{};
  straps.name = 'A';
  straps.mask = 0x30;
  straps.value = static_cast<std::uint8_t>(((strapped_wheels - 1U) << 4) & 0x30U);
  avr_ioctl(avr_, AVR_IOCTL_IOPORT_SET_EXTERNAL('A'), &straps);
}

SimulatedAvr::~SimulatedAvr() { avr_terminate(avr_); }

std::uint64_t SimulatedAvr::cycle() const noexcept { return avr_->cycle; }

std::uint32_t SimulatedAvr::pc() const noexcept { return avr_->pc; }

bool SimulatedAvr::run_until(std::uint64_t end_cycle) {
  while (!stopped_ && avr_->cycle < end_cycle) {
    if (!pending_.empty() && avr_->cycle >= pending_.front().cycle &&
        avr_->cycle >= next_byte_cycle_) {
      avr_raise_irq(uart_input_, pending_.front().value);
      pending_.pop_front();
      next_byte_cycle_ = avr_->cycle + std::max(byte_cycles_, usart0_byte_cycles());
    }
    const int state = avr_run(avr_);
    stopped_ = state == cpu_Crashed || state == cpu_Done;
    if (call_address_ != 0 && avr_->pc == call_address_) {
      if (call_entry_cycle_ != 0) call_cycles_.push_back(avr_->cycle - call_entry_cycle_);
      call_entry_cycle_ = avr_->cycle;
    }
  }
  return !stopped_;
}

void SimulatedAvr::send(std::span<const std::uint8_t> bytes, std::uint64_t first_cycle) {
  std::uint64_t at = first_cycle;
  if (!pending_.empty()) at = std::max(at, pending_.back().cycle + byte_cycles_);
  for (const std::uint8_t b : bytes) {
    pending_.push_back({.value = b, .cycle = at});
    at += byte_cycles_;
  }
}

bool SimulatedAvr::send(const protocol::Frame& frame) {
  const auto encoded = protocol::encode(frame);
  if (!encoded) return false;
  std::vector<std::uint8_t> bytes;
  for (const std::byte b : encoded->view()) bytes.push_back(static_cast<std::uint8_t>(b));
  send(bytes);
  return true;
}

void SimulatedAvr::take(std::vector<protocol::Frame>& out) {
  for (const std::uint8_t b : tx_) {
    protocol::Frame frame;
    if (decoder_.push(static_cast<std::byte>(b), frame) == protocol::DecodeStatus::Frame) {
      out.push_back(frame);
    }
  }
  tx_.clear();
}

std::vector<protocol::Frame> SimulatedAvr::take() {
  std::vector<protocol::Frame> frames;
  take(frames);
  return frames;
}

std::uint8_t SimulatedAvr::reg8(std::uint16_t address) const noexcept {
  return avr_->data[address];
}

std::uint16_t SimulatedAvr::reg16(std::uint16_t address) const noexcept {
  return static_cast<std::uint16_t>(avr_->data[address] | (avr_->data[address + 1] << 8));
}

void SimulatedAvr::set_adc_mV(unsigned channel, std::uint32_t mV) {
  avr_raise_irq(avr_io_getirq(avr_, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + static_cast<int>(channel)),
                mV);
}

double SimulatedAvr::usart0_baud_Bd() const noexcept {
  const double divisor = (reg8(atmega2560::kUcsr0a) & atmega2560::kU2x0) != 0 ? 8.0 : 16.0;
  return kClock_Hz / (divisor * (static_cast<double>(reg16(atmega2560::kUbrr0) & 0x0FFF) + 1.0));
}

std::uint64_t SimulatedAvr::usart0_byte_cycles() const noexcept { return uart0_->cycles_per_byte; }

bool SimulatedAvr::record_calls(const std::filesystem::path& elf, const std::string& symbol) {
  const std::string command = "avr-nm " + elf.string();
  FILE* nm = popen(command.c_str(), "r");
  if (nm == nullptr) return false;
  char line[256];
  std::uint32_t address = 0;
  while (std::fgets(line, sizeof line, nm) != nullptr) {
    unsigned value = 0;
    char type = 0;
    char name[200] = {};
    if (std::sscanf(line, "%x %c %199s", &value, &type, name) == 3 && symbol == name)
      address = value;
  }
  pclose(nm);
  call_address_ = address;
  call_cycles_.clear();
  call_entry_cycle_ = 0;
  return address != 0;
}

void SimulatedAvr::on_uart_byte(avr_irq_t*, std::uint32_t value, void* self) {
  static_cast<SimulatedAvr*>(self)->tx_.push_back(static_cast<std::uint8_t>(value));
}

}  // namespace hilstation::daemon
