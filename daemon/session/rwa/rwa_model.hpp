#pragma once
// The spacecraft and the attitude law an RWA session file describes, built one way for the HIL
// session (daemon/session/rwa/rwa_session) and the numerical studies (daemon/session/rwa/rwa_numerical).

#include <variant>

#include "controllers/rwa/gain_profiles.hpp"
#include "controllers/rwa/pd_attitude_controller.hpp"
#include "controllers/rwa/sliding_mode_attitude_controller.hpp"
#include "controllers/rwa/wheel_distribution.hpp"
#include "daemon/config/rwa_config.hpp"
#include "sim/attitude/spacecraft.hpp"

namespace hilstation::daemon {

using AttitudeLawVariant =
    std::variant<controllers::SlidingModeAttitudeController, controllers::PdAttitudeController>;

// The control set-up of the file: its profile (controllers/rwa/gain_profiles.hpp) with the
// [controller] overrides applied.
[[nodiscard]] controllers::AttitudeControlProfile attitude_control_profile(const RwaConfig& cfg);

// The plant data that goes with a gain profile: the printed thesis values, or the lab wheels.
[[nodiscard]] sim::ModelProfile model_profile(controllers::GainProfile profile) noexcept;

// The profile's spacecraft with the file's inertia (Table 4.2) and disturbance settings; the
// caller checks it (sim::check_params) and words the refusal for its own command.
[[nodiscard]] sim::SpacecraftParams spacecraft_params_of(const RwaConfig& cfg,
                                                         const controllers::WheelDistribution& A);

// The law the file names, PD (Eqs. 4.60-4.62) or sliding mode (Eqs. 4.29-4.40), on the first
// A.wheel_count() wheels of `params`. Throws std::runtime_error naming the law and the cause.
[[nodiscard]] AttitudeLawVariant make_attitude_law(AttitudeLaw law,
                                                   const controllers::AttitudeControlProfile& profile,
                                                   const controllers::WheelDistribution& A,
                                                   const sim::SpacecraftParams& params,
                                                   const sim::SpacecraftModel& model);

}  // namespace hilstation::daemon
