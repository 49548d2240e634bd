#include "drivers/wheel_command.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace hilstation::drivers {

WheelCommand WheelCommand::make(std::span<const double> voltage_V, int wheel_count,
                                double limit_V) noexcept {
  assert(wheel_count >= 1 && wheel_count <= static_cast<int>(protocol::kMaxWheels));
  assert(limit_V > 0.0);
  WheelCommand c;
  c.wheel_count_ = wheel_count;
  for (int i = 0; i < wheel_count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double v = k < voltage_V.size() ? voltage_V[k] : 0.0;
    if (!std::isfinite(v)) {
      ++c.non_finite_;
      continue;  // stays 0 V
    }
    c.clipped_ = c.clipped_ || std::abs(v) > limit_V;
    c.voltage_V_[k] = std::clamp(v, -limit_V, limit_V);
  }
  return c;
}

WheelCommand WheelCommand::zero(int wheel_count) noexcept {
  assert(wheel_count >= 1 && wheel_count <= static_cast<int>(protocol::kMaxWheels));
  WheelCommand c;
  c.wheel_count_ = wheel_count;
  return c;
}

protocol::WheelVoltage WheelCommand::message() const noexcept {
  protocol::WheelVoltage m;
  m.wheel_count = static_cast<std::uint8_t>(wheel_count_);
  for (int i = 0; i < wheel_count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    m.voltage_V[k] = static_cast<float>(voltage_V_[k]);
  }
  return m;
}

}  // namespace hilstation::drivers
