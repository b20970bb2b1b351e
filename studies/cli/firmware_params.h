#pragma once
// The flight firmware's robot parameters come from the robot file. `stewie export-firmware-params`
// writes them as a C++ header (firmware/app/robot_params.h for STEWIE): the estimator's
// geometry, the home height, the crank length, the servo travel, speed, PWM calibration and
// direction. The header is committed, because the Teensy image is built by PlatformIO outside
// this build; a test regenerates it from the robot file and fails when the two differ.

#include <string>
#include <vector>

#include "control/flight_controller.h"
#include "dynamics/robot.h"

namespace stewie::studies {

/// The header's text for a robot (`source` names the robot file in its comment).
std::string firmware_params_header(const dynamics::Robot& robot, const std::string& source);

/// Every way a controller configuration disagrees with the robot (empty: it agrees). Checks
/// the ball positions, the home height, the PWM calibration and direction of each servo, its
/// travel (the PID output limits) and its speed (the PID rate limit), each to float precision.
std::vector<std::string> firmware_mismatches(const dynamics::Robot& robot, const control::ControllerConfig& config);

}  // namespace stewie::studies
