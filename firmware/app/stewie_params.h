#pragma once
// STEWIE's flight parameters: the robot's geometry and servo calibration (robot_params.h,
// generated from studies/robots/stewie.yaml) and the PID gains. The controller library takes
// all of them in; only this file knows them.

#include "control/flight_controller.h"

namespace stewie::firmware {

/// Which form of the paper's error the build flies with (kSigned; see docs/controller.md).
control::ControllerConfig stewie_controller_config(control::ErrorMode mode = control::ErrorMode::kSigned);

}  // namespace stewie::firmware
