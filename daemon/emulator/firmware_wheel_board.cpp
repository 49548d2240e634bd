#include "daemon/emulator/firmware_wheel_board.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <spdlog/fmt/fmt.h>

namespace hilstation::daemon {
namespace {

// The physics step: the firmware's millisecond tick, on which it also samples the ADC.
constexpr std::uint64_t kPhysicsCycles = SimulatedAvr::kClock_Hz / 1000;
constexpr double kPhysicsStep_s = 1e-3;
constexpr double kAvcc_mV = 5000.0;
constexpr double kPwmSteps = 800.0;  // TOP = ICR = 799
// USART0 is set up within microseconds of reset; 2 ms leave the C runtime's start-up room.
constexpr double kUsartSetUp_ms = 2.0;

struct PwmChannel {
  std::uint16_t ocr;
  std::uint16_t tccra;
  std::uint8_t com;
};
constexpr PwmChannel kPwm[protocol::kMaxWheels] = {
    {atmega2560::kOcr1a, atmega2560::kTccr1a, atmega2560::kCom1a1},
    {atmega2560::kOcr1b, atmega2560::kTccr1a, atmega2560::kCom1b1},
    {atmega2560::kOcr3a, atmega2560::kTccr3a, atmega2560::kCom1a1},
    {atmega2560::kOcr3b, atmega2560::kTccr3a, atmega2560::kCom1b1},
};

std::uint8_t strapped(std::size_t wheels) {
  if (wheels < 1 || wheels > protocol::kMaxWheels) {
    throw std::invalid_argument("the wheel board straps 1 to 4 wheels, not " +
                                std::to_string(wheels));
  }
  return static_cast<std::uint8_t>(wheels);
}

}  // namespace

FirmwareWheelBoard::FirmwareWheelBoard(FirmwareWheelBoardConfig config, std::mt19937_64& rng,
                                       timing::TimePoint power_on)
    : config_(std::move(config)),
      rng_(rng),
      power_on_(power_on),
      mcu_(config_.elf, strapped(config_.wheels.size()), config_.baud_Bd) {
  wheels_.reserve(config_.wheels.size());
  for (const auto& params : config_.wheels) wheels_.emplace_back(params, kPhysicsStep_s);
  write_tachometers();
  if (!mcu_.run_ms(kUsartSetUp_ms)) {
    throw std::invalid_argument("firmware " + config_.elf.string() + ": the MCU stopped within " +
                                fmt::format("{}", kUsartSetUp_ms) + " ms of reset (pc " +
                                fmt::format("{:#x}", mcu_.pc()) + ")");
  }
  const double firmware_Bd = mcu_.usart0_baud_Bd();
  if (std::abs(firmware_Bd / config_.baud_Bd - 1.0) > 0.03) {
    throw std::invalid_argument(fmt::format(
        "firmware {}: its USART0 runs at {:.0f} Bd, the line at {:.0f} Bd (rebuild it with "
        "FIRMWARE_BAUD={:.0f} ./scripts/build-firmware.sh, or set the baud to the firmware's)",
        config_.elf.string(), firmware_Bd, config_.baud_Bd, config_.baud_Bd));
  }
  // Those 2 ms are the first two physics steps (0 V: the firmware drives nothing yet).
  physics_steps_ = static_cast<std::uint64_t>(kUsartSetUp_ms);
}

std::uint64_t FirmwareWheelBoard::cycle_of(timing::TimePoint t) const noexcept {
  const auto ns = std::max<std::int64_t>(0, (t - power_on_).count());
  return static_cast<std::uint64_t>(ns) * (SimulatedAvr::kClock_Hz / 1'000'000) / 1000;
}

std::chrono::nanoseconds FirmwareWheelBoard::simulated() const noexcept {
  return std::chrono::nanoseconds(mcu_.cycle() * 1000 / (SimulatedAvr::kClock_Hz / 1'000'000));
}

timing::TimePoint FirmwareWheelBoard::next_deadline() const noexcept {
  return power_on_ + std::chrono::milliseconds(physics_steps_ + 1);
}

// At each millisecond boundary: the wheels integrated over the step just ended with the voltage
// held since its start (zero-order hold, as the C++ board), their new speeds on the ADC, and
// the drive the MCU outputs now held over the next step.
void FirmwareWheelBoard::run_to(std::uint64_t cycle) {
  while ((physics_steps_ + 1) * kPhysicsCycles <= cycle) {
    if (!mcu_.run_until((physics_steps_ + 1) * kPhysicsCycles)) return;
    step_physics();
  }
  (void)mcu_.run_until(cycle);
}

void FirmwareWheelBoard::step_physics() {
  for (Wheel& w : wheels_)
    w.speed_rad_s = w.bench(sim::WheelFailure::Healthy, w.speed_rad_s, w.voltage_V);
  ++physics_steps_;
  write_tachometers();
  read_drives();
}

void FirmwareWheelBoard::read_drives() {
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    const FirmwareWheel drive = wheel(i);
    wheels_[i].voltage_V = (drive.reverse ? -drive.duty : drive.duty) * config_.supply_V;
  }
}

void FirmwareWheelBoard::write_tachometers() {
  const double mV_per_rad_s = 0.5 * kAvcc_mV / config_.tach_full_scale_rad_s;
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    double speed = wheels_[i].speed_rad_s;
    if (config_.tach_noise_rad_s > 0.0) {
      speed += std::normal_distribution<double>(0.0, config_.tach_noise_rad_s)(rng_);
    }
    const double mV = std::clamp(0.5 * kAvcc_mV + speed * mV_per_rad_s, 0.0, kAvcc_mV);
    mcu_.set_adc_mV(static_cast<unsigned>(i), static_cast<std::uint32_t>(std::lround(mV)));
  }
}

FirmwareWheel FirmwareWheelBoard::wheel(std::size_t index) const {
  assert(index < wheels_.size());
  const PwmChannel& ch = kPwm[index];
  const bool connected = (mcu_.reg8(ch.tccra) & ch.com) != 0;
  return FirmwareWheel{
      .speed_rad_s = wheels_[index].speed_rad_s,
      .voltage_V = wheels_[index].voltage_V,
      .duty = connected ? (mcu_.reg16(ch.ocr) + 1.0) / kPwmSteps : 0.0,
      .reverse = (mcu_.reg8(atmega2560::kPortA) & (1U << index)) != 0,
  };
}

void FirmwareWheelBoard::receive(std::span<const std::byte> bytes, timing::TimePoint at,
                                 std::vector<protocol::Frame>& out) {
  tick(at, out);
  if (bytes.empty()) return;
  const std::uint64_t last = cycle_of(at);
  const std::uint64_t span = (bytes.size() - 1) * mcu_.byte_cycles();
  bytes_.clear();
  for (const std::byte b : bytes) bytes_.push_back(static_cast<std::uint8_t>(b));
  mcu_.send(bytes_, last > span ? last - span : 0);
}

void FirmwareWheelBoard::tick(timing::TimePoint now, std::vector<protocol::Frame>& out) {
  run_to(cycle_of(now));
  const std::size_t before = out.size();
  mcu_.take(out);
  frames_tx_ += out.size() - before;
}

}  // namespace hilstation::daemon
