#pragma once
// The flight controller's configuration for a robot: the firmware's own gains and filters
// (firmware/app/stewie_params.cpp) with the robot's geometry, travel, speed and PWM calibration
// (the same numbers `stewie export-firmware-params` writes into the firmware). For the reference
// robot it is exactly the firmware's configuration; for a user's robot it is what their firmware
// would run once regenerated from their robot file.

#include "control/flight_controller.h"
#include "dynamics/robot.h"

namespace stewie::loads {

control::ControllerConfig controller_config_for(const dynamics::Robot& robot,
                                                control::ErrorMode mode = control::ErrorMode::kSigned);

}  // namespace stewie::loads
