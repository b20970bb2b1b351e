#include "firmware/app/stewie_params.h"

#include "firmware/app/robot_params.h"

namespace stewie::firmware {

control::ControllerConfig stewie_controller_config(control::ErrorMode mode) {
  namespace rp = robot_params;  // generated from studies/robots/stewie.yaml
  control::ControllerConfig c;
  for (int i = 0; i < control::kNumLegs; ++i) {
    c.geometry.ball_T[i] = {rp::kBallInPlate_m[i][0], rp::kBallInPlate_m[i][1], rp::kBallInPlate_m[i][2]};
  }
  c.geometry.z_BT_m = rp::kPlateHomeHeight_m;
  // PI on ball height (m) to servo angle (rad). The plant gain is about the crank length,
  // 0.015 m/rad, so ki = 400 gives a loop time constant of 1 / (ki r) ~ 0.17 s; kp adds damping
  // of the servo's own lag; kd is kept small and low-passed against IMU noise.
  for (int j = 0; j < control::kNumLegs; ++j) {
    c.pid[j].kp = 20.0f;
    c.pid[j].ki = 400.0f;
    c.pid[j].kd = 0.2f;
    c.pid[j].derivative_cutoff_hz = 15.0f;
    c.pid[j].out_min = rp::kServoMin_rad;  // the servo's travel
    c.pid[j].out_max = rp::kServoMax_rad;
    c.pid[j].rate_limit_per_s = rp::kServoNoLoadSpeed_radps;  // no faster than the servo can turn
    c.servo[j].neutral_us = rp::kPwmNeutral_us;
    c.servo[j].direction = rp::kPwmDirection[j];
    c.servo[j].us_per_rad = rp::kPwmPerRad_us;
    c.servo[j].min_us = rp::kPwmMin_us;
    c.servo[j].max_us = rp::kPwmMax_us;
    c.servo[j].tick_us = 1.0f / 150.0f;  // Teensy 4.1 FlexPWM at 150 MHz
  }
  c.error_mode = mode;
  return c;
}

}  // namespace stewie::firmware
