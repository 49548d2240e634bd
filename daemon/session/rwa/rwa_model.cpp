#include "daemon/session/rwa/rwa_model.hpp"

#include <vector>

#include "daemon/session/session_support.hpp"

namespace hilstation::daemon {

controllers::AttitudeControlProfile attitude_control_profile(const RwaConfig& cfg) {
  controllers::AttitudeControlProfile p = controllers::control_profile(cfg.profile);
  const SmcOverrides& k = cfg.controller;
  p.smc.alpha_Nm_s = k.alpha_Nm_s.value_or(p.smc.alpha_Nm_s);
  p.smc.beta_1_s = k.beta_1_s.value_or(p.smc.beta_1_s);
  if (k.boundary_layer_rad_s) {
    p.smc.switching = controllers::SwitchingFunction::boundary_layer;
    p.smc.boundary_layer_rad_s = *k.boundary_layer_rad_s;
  }
  p.smc.integral_gain_Nm = k.integral_gain_Nm.value_or(p.smc.integral_gain_Nm);
  p.smc.surface_rate_limit_rad_s = k.surface_rate_limit_rad_s.value_or(p.smc.surface_rate_limit_rad_s);
  return p;
}

sim::ModelProfile model_profile(controllers::GainProfile profile) noexcept {
  return profile == controllers::GainProfile::lab ? sim::ModelProfile::Lab
                                                  : sim::ModelProfile::Thesis;
}

sim::SpacecraftParams spacecraft_params_of(const RwaConfig& cfg,
                                           const controllers::WheelDistribution& A) {
  sim::SpacecraftParams params = sim::spacecraft_params(model_profile(cfg.profile), A.matrix());
  params.inertia_B_kg_m2 =
      Eigen::Vector3d(cfg.inertia_kg_m2[0], cfg.inertia_kg_m2[1], cfg.inertia_kg_m2[2])
          .asDiagonal();  // Table 4.2
  if (cfg.disturbance_scale) params.disturbance.sinusoid_scale = *cfg.disturbance_scale;
  params.disturbance.gravity_gradient = cfg.gravity_gradient;
  return params;
}

AttitudeLawVariant make_attitude_law(AttitudeLaw law,
                                     const controllers::AttitudeControlProfile& profile,
                                     const controllers::WheelDistribution& A,
                                     const sim::SpacecraftParams& params,
                                     const sim::SpacecraftModel& model) {
  const std::vector<sim::WheelMotorParams> motors(params.wheels.begin(),
                                                  params.wheels.begin() + A.wheel_count());
  if (law == AttitudeLaw::Pd) {
    return value_or_throw(
        controllers::make_pd_controller(profile, A, motors, model.hub_inertia_B_kg_m2(),
                                        model.total_inertia_B_kg_m2()),
        "the PD controller (Eqs. 4.60-4.62) cannot be built");
  }
  return value_or_throw(controllers::make_sliding_mode_controller(profile, A, motors),
                        "the sliding-mode controller (Eqs. 4.29-4.40) cannot be built");
}

}  // namespace hilstation::daemon
