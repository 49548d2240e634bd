#pragma once
// Host-side faults: the --fault specs a session applies itself between its law and the board (or
// the plant of an offline study), as the thesis injected them. One decoder for every session:
// which specs a session takes (check_host_faults) and what the active ones do at one instant
// (active_host_faults).

#include <array>
#include <bitset>
#include <cstdint>
#include <random>
#include <span>
#include <string_view>

#include "daemon/core/fault_spec.hpp"

namespace hilstation::daemon {

// Channels a fault can name: wheels (at most 4) and valves (8).
inline constexpr std::size_t kMaxFaultChannels = 8;
// One fault_flags bit per spec in telemetry.
inline constexpr std::size_t kMaxHostFaults = 32;

// What the active host faults do at one instant; channel c (1-based) is index c - 1.
struct ActiveHostFaults {
  std::uint32_t flags = 0;                       // bit k: the k-th spec is active
  std::array<double, kMaxFaultChannels> bias{};  // wheelN:bias=V, summed [V]
  std::array<double, kMaxFaultChannels> scale = [] {
    std::array<double, kMaxFaultChannels> one{};
    one.fill(1.0);
    return one;
  }();                                    // wheelN:scale=G, multiplied (1: healthy)
  std::bitset<kMaxFaultChannels> failed;  // wheelN:fail, valveN:fail
  std::bitset<kMaxFaultChannels> stuck;   // wheelN:stuck, valveN:stuck
  std::bitset<kMaxFaultChannels> shorted;  // wheelN:short (the numerical plant only)
  bool camera_drop = false;               // camera:drop: frames ignored
  bool link_drop = false;                 // link:drop: nothing sent, nothing read
  bool board_silent = false;              // board:silent: reports ignored
  bool lose_command = false;              // link:loss=P drew "lost" for this cycle's command
};

// The faults of `faults` active at t_s. Each active link:loss=P draws from `rng` (until one
// says lost), so a run is reproducible from the seed.
[[nodiscard]] ActiveHostFaults active_host_faults(std::span<const FaultSpec> faults, double t_s,
                                                  std::mt19937_64& rng) noexcept;

// Which faults a session applies, and how its refusal names them.
struct HostFaultRules {
  std::string_view session;  // "an RWA session with 3 wheels"
  std::string_view takes;    // "host side: wheelN bias/scale/fail/stuck, ..."
  bool (*applies)(const FaultSpec& fault, int channels) = nullptr;
  int channels = 0;          // wheels or valves the session has
};

// Throws std::invalid_argument for more than kMaxHostFaults specs, or naming the first one the
// session cannot apply and what it takes.
void check_host_faults(std::span<const FaultSpec> faults, const HostFaultRules& rules);

}  // namespace hilstation::daemon
