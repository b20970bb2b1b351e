#pragma once
// STEWIE's flight parameters: geometry (matching studies/robots/stewie.yaml), PID gains,
// servo calibration. The controller library takes all of them in; only this file knows them.

#include "control/flight_controller.h"

namespace stewie::firmware {

/// Which form of the paper's error the build flies with (kSigned; see docs/controller.md).
control::ControllerConfig stewie_controller_config(control::ErrorMode mode = control::ErrorMode::kSigned);

}  // namespace stewie::firmware
