#pragma once
// Dead-zone compensation for the wheel boards (spec §6, Table 4.1; not in the thesis).
//
// The boards do not move for |e_a| inside a per-wheel band (Table 4.1: +-1.10 / 1.15 / 1.20 /
// 1.15 V, i.e. ~15 mNm at rest, more than the 8.68 mNm rating), which swallows every small
// command near equilibrium (the thesis blames it for the +-0.5 deg HIL residual). The thesis does
// not say what a board does just outside the band, so the inverse comes in two shapes, for the
// two usual driver behaviours; dz = the wheel's band, r = ramp_V (a small threshold),
// v = the Eq. 4.28 voltage, e_b = Kb Omega the back-EMF:
//
//   DeadZoneShape::shift - board outputs sgn(v)(|v| - dz) outside the band (classic dead-zone
//                          nonlinearity). Exact inverse, "add the band":
//       |v| >= r:        v_out = v + sgn(v) dz
//       |v| <  r:        v_out = v (r + dz) / r        (linear through 0, continuous at r)
//   DeadZoneShape::gap   - board leaves the windings open inside the band and applies the
//                          command unchanged outside it (sim/attitude/wheel_motor.hpp models this). No
//                          exact inverse exists: inside the band the only reachable states are
//                          "open" (zero current) and the band edges. Pick the one whose armature
//                          current is nearest to the demanded (v - e_b) / Ra:
//       |v| >= dz:                                v_out = v
//       |v - e_b| < r:                            v_out = 0 (open: ~no current wanted)
//       |sgn(v) dz - v| < |v - e_b|:              v_out = sgn(v) dz (lift to the edge)
//       otherwise:                                v_out = 0 (open)
//     Lifting blindly to the edge would be wrong whenever the wheel spins: at |Omega| below
//     dz / Kb (~134 rad/s) the zero-torque voltage e_b lies inside the band, and a lifted
//     command would pin the wheel at the speed where the edge voltage balances friction.
//
// Zero stays zero and both maps are odd in (v, e_b). It is a separate stage so that it can be
// switched off, or moved into the board firmware, without touching the control law.

#include <span>

#include "controllers/common/controller_types.hpp"
#include "sim/attitude/wheel_motor.hpp"

namespace hilstation::controllers {

// Table 4.1 dead zones for wheels 1..4 [V].
inline constexpr double kTable41DeadZone_V[4] = {1.10, 1.15, 1.20, 1.15};

enum class DeadZoneShape : std::uint8_t { gap, shift };

class DeadZoneCompensator {
 public:
  // dead_zone_V(i) >= 0 and finite, ramp_V >= 0 and finite (gap: ramp_V <= min dead zone).
  static Result<DeadZoneCompensator> make(const WheelVector& dead_zone_V, double ramp_V,
                                          DeadZoneShape shape);
  // Table 4.1 values for the first wheel_count wheels (wheel_count <= 4).
  static DeadZoneCompensator table_4_1(int wheel_count, double ramp_V, DeadZoneShape shape);
  // The dead_zone_V of each sim wheel model (the band the emulator and the boards apply).
  static Result<DeadZoneCompensator> from_motors(std::span<const sim::WheelMotorParams> motors,
                                                 double ramp_V, DeadZoneShape shape);

  [[nodiscard]] double apply(int wheel, double voltage_V, double back_emf_V) const noexcept;
  [[nodiscard]] WheelVector apply(const WheelVector& voltage_V,
                                  const WheelVector& back_emf_V) const noexcept;

  [[nodiscard]] int wheel_count() const noexcept { return static_cast<int>(dead_zone_V_.size()); }
  [[nodiscard]] const WheelVector& dead_zone_V() const noexcept { return dead_zone_V_; }
  [[nodiscard]] double ramp_V() const noexcept { return ramp_V_; }
  [[nodiscard]] DeadZoneShape shape() const noexcept { return shape_; }

 private:
  DeadZoneCompensator(const WheelVector& dead_zone_V, double ramp_V, DeadZoneShape shape)
      : dead_zone_V_(dead_zone_V), ramp_V_(ramp_V), shape_(shape) {}
  WheelVector dead_zone_V_;
  double ramp_V_ = 0.0;
  DeadZoneShape shape_ = DeadZoneShape::gap;
};

}  // namespace hilstation::controllers
