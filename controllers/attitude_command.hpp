#pragma once
// The output of every attitude law in this library (sliding mode, PD): the body torque the law
// asks for, the wheel torques after distribution and limits, and the Eq. 4.28 voltages.

#include <Eigen/Core>

#include "controllers/controller_types.hpp"

namespace hilstation::controllers {

struct AttitudeCommand {
  GainProfile profile = GainProfile::custom;
  bool valid = false;  // false: every number below is NaN (rejected input, "no command")
  Eigen::Vector3d torque_request_B_Nm = Eigen::Vector3d::Zero();    // u_B before distribution
  WheelVector wheel_torque_Nm;                                      // u_r after limits
  WheelVector wheel_voltage_V;                                      // e_a for the boards
  Eigen::Vector3d torque_delivered_B_Nm = Eigen::Vector3d::Zero();  // A diag(e) u_r
};

}  // namespace hilstation::controllers
