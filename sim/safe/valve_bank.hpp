#pragma once
// Thesis §3.3.1 and §10.6 of the spec: the eight on/off solenoid valves (Clippard) of the SAFE
// platform and the dsPIC30 that drives them. The thesis gives no valve timing (spec G10); the
// bank models what a solenoid valve does: the valve opens open_delay_s after its coil is
// energised and closes close_delay_s after the coil is released, and the firmware keeps a coil
// energised for at least min_on_time_s once it switched it on (minimum impulse bit).
//
// Opposing valves never overlap (the firmware interlock, spec G11): a coil is not energised while
// a valve on the opposing side of its axis (L vs R, B vs T) is open or has its coil energised. It
// is energised at the first step in which the opposing side is closed, if the command still
// stands, so a flip of an axis delays the new side by the old side's remaining minimum on-time
// plus its closing delay. A command for both sides of an axis energises neither new coil (a coil
// already on blocks the other side).
//
// Time is discrete: step(commanded, dt_s) applies the command at the start of the interval and
// returns the valve state held over [t, t + dt_s). Pure state machine: no clock, no allocation.

#include <array>
#include <bitset>
#include <cstddef>

namespace hilstation::sim {

// Valve (and thruster) index, in the order of the firing table (spec §10.6): side L/R/B/T of the
// platform, then the position along that side. Bit i of a ValveMask is valve i.
enum class SafeThruster : std::size_t { Lt, Lb, Rt, Rb, Bl, Br, Tl, Tr };
inline constexpr std::size_t kSafeThrusterCount = 8;
using ValveMask = std::bitset<kSafeThrusterCount>;

constexpr std::size_t index(SafeThruster thruster) noexcept {
  return static_cast<std::size_t>(thruster);
}

// The four sides of the platform, each holding one pair of the firing table (spec §10.6):
// L (Lt, Lb) pushes +x, R (Rt, Rb) -x, B (Bl, Br) +y, T (Tl, Tr) -y.
enum class SafeSide : std::size_t { L, R, B, T };

// The two valves of a side: bits 2s and 2s + 1 (the SafeThruster order).
constexpr ValveMask side_valves(SafeSide side) noexcept {
  return ValveMask{0b11ULL << (2 * static_cast<std::size_t>(side))};
}

// The side across the axis: L <-> R, B <-> T.
constexpr SafeSide opposing_side(SafeSide side) noexcept {
  return static_cast<SafeSide>(static_cast<std::size_t>(side) ^ 1U);
}

constexpr SafeSide side_of(std::size_t valve) noexcept { return static_cast<SafeSide>(valve / 2); }

struct ValveTiming {
  double open_delay_s = 0.010;  // assumption (docs/thesis-deviations.md, SAFE platform)
  double close_delay_s = 0.010;
  double min_on_time_s = 0.020;  // the firmware's minimum coil on-time
};

enum class ValveTimingStatus { Ok, NegativeOrNotFinite };
[[nodiscard]] ValveTimingStatus check_timing(const ValveTiming& timing) noexcept;

class ValveBank {
 public:
  // timing must pass check_timing() (asserted).
  explicit ValveBank(const ValveTiming& timing);

  // Applies commanded at the start of the interval (through the opposing-side interlock),
  // returns the valves open over it, then advances the bank's time by dt_s (>= 0).
  ValveMask step(const ValveMask& commanded, double dt_s) noexcept;

  [[nodiscard]] ValveMask coils_energised() const noexcept;
  [[nodiscard]] ValveMask valves_open() const noexcept;

 private:
  struct Valve {
    bool coil = false;
    bool open = false;
    double coil_age_s = 0.0;  // time since the coil last changed state
  };
  void release_or_hold(Valve& valve, bool commanded) const noexcept;
  void settle(Valve& valve) const noexcept;
  [[nodiscard]] static bool may_energise(std::size_t valve, const ValveMask& busy) noexcept;

  ValveTiming timing_;
  std::array<Valve, kSafeThrusterCount> valves_{};
};

}  // namespace hilstation::sim
