#pragma once
// The one place a wheel voltage command is made safe to send (style.md "Safe state is
// explicit"): every entry finite, a NaN or infinite voltage becoming 0 V (counted), and within
// +-limit_V. The wheel board client (drivers/wheel_board_client.hpp) and the session's in-process
// board take only a WheelCommand, so nothing else clamps or replaces NaN on the way to a wheel.

#include <array>
#include <cstdint>
#include <span>

#include "protocol/messages.hpp"

namespace hilstation::drivers {

class WheelCommand {
 public:
  using Voltages = std::array<double, protocol::kMaxWheels>;

  // The first wheel_count entries of voltage_V (missing ones are 0 V), each non-finite one
  // replaced by 0 V and each clamped to +-limit_V (an infinite limit clamps nothing).
  // Precondition: 1 <= wheel_count <= protocol::kMaxWheels, limit_V > 0 (asserted).
  [[nodiscard]] static WheelCommand make(std::span<const double> voltage_V, int wheel_count,
                                         double limit_V) noexcept;
  // 0 V on every wheel: the safe command.
  [[nodiscard]] static WheelCommand zero(int wheel_count) noexcept;

  [[nodiscard]] int wheel_count() const noexcept { return wheel_count_; }
  [[nodiscard]] const Voltages& voltage_V() const noexcept { return voltage_V_; }
  [[nodiscard]] int non_finite() const noexcept { return non_finite_; }  // entries sent as 0 V
  [[nodiscard]] bool clipped() const noexcept { return clipped_; }       // some |entry| > limit
  // The wire message (float32 volts).
  [[nodiscard]] protocol::WheelVoltage message() const noexcept;

 private:
  WheelCommand() = default;

  Voltages voltage_V_{};
  int wheel_count_ = 0;
  int non_finite_ = 0;
  bool clipped_ = false;
};

}  // namespace hilstation::drivers
