#pragma once
// The output of every attitude law in this library (sliding mode, PD): the body torque the law
// asks for, the wheel torques after distribution and limits, and the Eq. 4.28 voltages.

#include <Eigen/Core>
#include <limits>

#include "controllers/common/controller_types.hpp"
#include "controllers/rwa/attitude_error.hpp"

namespace hilstation::controllers {

struct AttitudeCommand {
  GainProfile profile = GainProfile::custom;
  bool valid = false;  // false: every number below is NaN (rejected input, "no command")
  Eigen::Vector3d torque_request_B_Nm = Eigen::Vector3d::Zero();    // u_B before distribution
  WheelVector wheel_torque_Nm;                                      // u_r after limits
  WheelVector wheel_voltage_V;                                      // e_a for the boards
  Eigen::Vector3d torque_delivered_B_Nm = Eigen::Vector3d::Zero();  // A diag(e) u_r
};

// "No command" for a rejected input: valid = false and every number NaN, so the board client
// substitutes its safe state and counts it.
inline AttitudeCommand rejected_command(GainProfile profile, int wheel_count) noexcept {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  AttitudeCommand command;
  command.profile = profile;
  command.torque_request_B_Nm.setConstant(kNaN);
  command.wheel_torque_Nm = WheelVector::Constant(wheel_count, kNaN);
  command.wheel_voltage_V = WheelVector::Constant(wheel_count, kNaN);
  command.torque_delivered_B_Nm.setConstant(kNaN);
  return command;
}

// Every attitude law counts its updates and refuses a non-finite error or wheel speed the same
// way: flagged and counted in its Status (update_count, input_rejected, input_rejected_count);
// the law then returns rejected_command(). True when the input is refused.
template <class Status>
bool reject_non_finite_input(Status& status, const AttitudeError& error,
                             const WheelVector& wheel_speed_rad_s) noexcept {
  ++status.update_count;
  status.input_rejected = !all_finite(error) || !wheel_speed_rad_s.allFinite();
  if (status.input_rejected) ++status.input_rejected_count;
  return status.input_rejected;
}

}  // namespace hilstation::controllers
