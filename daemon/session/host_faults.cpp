#include "daemon/session/host_faults.hpp"

#include <stdexcept>
#include <string>

namespace hilstation::daemon {

ActiveHostFaults active_host_faults(std::span<const FaultSpec> faults, double t_s,
                                    std::mt19937_64& rng) noexcept {
  ActiveHostFaults a;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (std::size_t k = 0; k < faults.size() && k < kMaxHostFaults; ++k) {
    const FaultSpec& f = faults[k];
    if (!f.active_at(t_s)) continue;
    a.flags |= 1u << k;
    const auto c = static_cast<std::size_t>(f.channel > 0 ? f.channel - 1 : 0) % kMaxFaultChannels;
    switch (f.kind) {
      case FaultKind::Bias: a.bias[c] += f.value; break;
      case FaultKind::Scale: a.scale[c] *= f.value; break;
      case FaultKind::Fail: a.failed.set(c); break;
      case FaultKind::Stuck: a.stuck.set(c); break;
      case FaultKind::Short: a.shorted.set(c); break;
      case FaultKind::Loss: a.lose_command = a.lose_command || uniform(rng) < f.value; break;
      case FaultKind::Drop: (f.target == FaultTarget::Camera ? a.camera_drop : a.link_drop) = true; break;
      case FaultKind::Silent: a.board_silent = true; break;
      default: break;  // refused by check_host_faults
    }
  }
  return a;
}

void check_host_faults(std::span<const FaultSpec> faults, const HostFaultRules& rules) {
  if (faults.size() > kMaxHostFaults) {
    throw std::invalid_argument(std::to_string(faults.size()) + " host faults given; a session " +
                                "takes at most 32 (one telemetry bit each)");
  }
  for (const auto& f : faults) {
    if (!rules.applies(f, rules.channels)) {
      throw std::invalid_argument("fault \"" + f.text + "\" cannot be applied by the daemon in " +
                                  std::string(rules.session) + " (" + std::string(rules.takes) +
                                  ")");
    }
  }
}

}  // namespace hilstation::daemon
