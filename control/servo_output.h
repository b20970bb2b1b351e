#pragma once
// Servo angle command to PWM pulse width, per servo calibration, quantised to the timer.

#include "control/types.h"

namespace stewie::control {

struct ServoCalibration {
  float neutral_us = 1450.0f;      ///< pulse at angle 0
  float direction = 1.0f;          ///< +1 or -1: which way a longer pulse turns the crank
  float us_per_rad = 2000.0f / kPi;  ///< SG-90: about 1900 us over 180 deg
  float min_us = 500.0f;           ///< travel limits, as pulses
  float max_us = 2400.0f;
  float tick_us = 1.0f / 150.0f;   ///< timer resolution (Teensy 4.1 FlexPWM at 150 MHz)
};

struct ServoPulse {
  float pulse_us = 0.0f;   ///< quantised to whole timer ticks, within [min_us, max_us]
  uint32_t ticks = 0;      ///< the same pulse in timer ticks
  bool saturated = false;  ///< the command asked for more than the travel allows
};

/// Maps an angle (rad, from the crank's zero) to a pulse. Beyond travel the pulse is held at
/// the limit and `saturated` is set.
ServoPulse angle_to_pulse(float angle_rad, const ServoCalibration& cal);

/// The angle a pulse commands (inverse of the linear map, no quantisation).
float pulse_to_angle(float pulse_us, const ServoCalibration& cal);

}  // namespace stewie::control
