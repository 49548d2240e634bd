#include "controllers/formation/thruster_fault.hpp"

#include <cassert>
#include <utility>

namespace hilstation::controllers {

std::vector<ThrusterFault> loss_of_effectiveness_on_all_axes(double effectiveness, double start_s) {
  std::vector<ThrusterFault> faults;
  for (int axis = 0; axis < 3; ++axis) {
    faults.push_back({ThrusterFaultKind::LossOfEffectiveness, axis, effectiveness, start_s, {}});
  }
  return faults;
}

std::vector<ThrusterFault> faults_on_all_axes(ThrusterFaultKind kind, double start_s,
                                              double end_s) {
  std::vector<ThrusterFault> faults;
  for (int axis = 0; axis < 3; ++axis) {
    faults.push_back({kind, axis, 1.0, start_s, end_s});
  }
  return faults;
}

ThrusterFaultModel::ThrusterFaultModel(std::vector<ThrusterFault> faults)
    : faults_(std::move(faults)), frozen_N_(faults_.size()) {
  for ([[maybe_unused]] const ThrusterFault& f : faults_) {
    assert(f.axis >= 0 && f.axis < 3);
    assert(f.effectiveness >= 0.0 && f.effectiveness <= 1.0);
  }
}

Eigen::Vector3d ThrusterFaultModel::apply(double t_s, const Eigen::Vector3d& command_N) noexcept {
  Eigen::Vector3d applied = command_N;
  for (std::size_t k = 0; k < faults_.size(); ++k) {
    const ThrusterFault& f = faults_[k];
    if (!f.active_at(t_s)) {
      frozen_N_[k].reset();
      continue;
    }
    switch (f.kind) {
      case ThrusterFaultKind::LossOfEffectiveness:
        applied[f.axis] *= f.effectiveness;  // Eq. 1.3, sigma = 1 - k, u_bar = 0
        break;
      case ThrusterFaultKind::LockInPlace:
        if (!frozen_N_[k]) {
          frozen_N_[k] = command_N[f.axis];  // u_bar = u_cmd(t_f)
        }
        applied[f.axis] = *frozen_N_[k];
        break;
      case ThrusterFaultKind::Float:
        applied[f.axis] = 0.0;  // sigma = 1, u_bar = 0
        break;
    }
  }
  return applied;
}

}  // namespace hilstation::controllers
