#pragma once
// Thesis §1.4 (Eq. 1.3) and §2.3.2: actuator faults of the follower's thrusters, one thruster
// (force axis x, y or z of LVLH) per fault:
//
//   u_applied = u_cmd + sigma (u_bar - u_cmd)                              (Eq. 1.3)
//   LossOfEffectiveness: u_applied = k u_cmd         (sigma = 1 - k, u_bar = 0; F1: k = 0.1)
//   LockInPlace:         u_applied = u_cmd(t_f)       (sigma = 1, frozen at onset; F2)
//   Float:               u_applied = 0                (sigma = 1, u_bar = 0; F3)
//
// The kinds are the thruster counterparts of the daemon fault grammar (daemon/core/fault_spec.hpp):
// thrusterN:scale=G, thrusterN:stuck and thrusterN:fail, with the same [start, end) window.
// Applied after saturation (spec §7 [A], Q15). The controller is never told (no FDI).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace hilstation::controllers {

enum class ThrusterFaultKind : std::uint8_t {
  LossOfEffectiveness,  // grammar: scale=G
  LockInPlace,          // grammar: stuck
  Float,                // grammar: fail
};

struct ThrusterFault {
  ThrusterFaultKind kind = ThrusterFaultKind::Float;
  int axis = 0;                // 0 = x (radial), 1 = y (along-track), 2 = z (cross-track)
  double effectiveness = 1.0;  // k of LossOfEffectiveness, 0..1
  double start_s = 0.0;
  std::optional<double> end_s;  // open-ended when absent

  [[nodiscard]] bool active_at(double t_s) const noexcept {
    return t_s >= start_s && (!end_s || t_s < *end_s);
  }
  bool operator==(const ThrusterFault&) const = default;
};

// The three thesis scenarios on all three axes, times in seconds (T = one orbit).
std::vector<ThrusterFault> loss_of_effectiveness_on_all_axes(double effectiveness, double start_s);
std::vector<ThrusterFault> faults_on_all_axes(ThrusterFaultKind kind, double start_s, double end_s);

class ThrusterFaultModel {
 public:
  // Faults must have axis in 0..2 and effectiveness in [0, 1] (assertion).
  explicit ThrusterFaultModel(std::vector<ThrusterFault> faults);

  // The thrust the thrusters deliver at t_s for the command u_cmd_N (Eq. 1.3). A lock-in-place
  // fault freezes the command of the first sample at or after its start; stateful for that.
  Eigen::Vector3d apply(double t_s, const Eigen::Vector3d& command_N) noexcept;

 private:
  std::vector<ThrusterFault> faults_;
  std::vector<std::optional<double>> frozen_N_;  // per fault, LockInPlace only
};

}  // namespace hilstation::controllers
