#include "firmware/app/stewie_params.h"

namespace stewie::firmware {

control::ControllerConfig stewie_controller_config(control::ErrorMode mode) {
  control::ControllerConfig c;
  // Ball centres in the plate frame: 37 mm radius at azimuths 90, 210, 330 deg, 8 mm below
  // the plate's top surface (studies/robots/stewie.yaml, layout).
  const float r = 0.037f, dz = -0.008f;
  c.geometry.ball_T[0] = {0.0f, r, dz};
  c.geometry.ball_T[1] = {-0.866025404f * r, -0.5f * r, dz};
  c.geometry.ball_T[2] = {0.866025404f * r, -0.5f * r, dz};
  c.geometry.z_BT_m = 0.072f;  // home height of the plate point above the servo axes
  // PI on ball height (m) to servo angle (rad). The plant gain is about the crank length,
  // 0.015 m/rad, so ki = 400 gives a loop time constant of 1 / (ki r) ~ 0.17 s; kp adds damping
  // of the servo's own lag; kd is kept small and low-passed against IMU noise.
  for (int j = 0; j < control::kNumLegs; ++j) {
    c.pid[j].kp = 20.0f;
    c.pid[j].ki = 400.0f;
    c.pid[j].kd = 0.2f;
    c.pid[j].derivative_cutoff_hz = 15.0f;
    c.pid[j].out_min = -0.5235988f;  // servo travel +-30 deg
    c.pid[j].out_max = 0.5235988f;
    c.pid[j].rate_limit_per_s = 10.47f;  // SG-90: 0.1 s / 60 deg
    c.servo[j].neutral_us = 1450.0f;
    c.servo[j].direction = (j == 0) ? 1.0f : -1.0f;  // legs 2 and 3 are mounted mirrored
    c.servo[j].us_per_rad = 1900.0f / 3.14159265f;
    c.servo[j].min_us = 500.0f;
    c.servo[j].max_us = 2400.0f;
    c.servo[j].tick_us = 1.0f / 150.0f;
  }
  c.error_mode = mode;
  return c;
}

}  // namespace stewie::firmware
