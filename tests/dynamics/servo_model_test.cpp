// The servo law and its calibration against hand values: saturation at stall, the torque-speed
// line, the dead band, and the PWM mapping with each leg's direction.
#include <gtest/gtest.h>

#include "dynamics/robot_builder.h"
#include "dynamics/servo_model.h"
#include "geometry/units.h"

namespace stewie::dynamics {
namespace {
using units::deg_to_rad;

TEST(ServoModel, ProportionalBelowStallWithItsDeadBand) {
  const ServoSpec s = sg90_servo();
  // 1900 us over 180 deg: a 10 us dead band is 10 / (1900 / pi) = 0.01653 rad wide.
  EXPECT_NEAR(s.deadband_rad(), 10.0 * units::kPi / 1900.0, 1e-15);
  // Inside half the dead band nothing happens; beyond it the torque is kp (e - db / 2).
  EXPECT_EQ(servo_torque(s, 0.008, 0.0, 0.0).torque_Nm, 0.0);
  EXPECT_EQ(servo_torque(s, -0.008, 0.0, 0.0).torque_Nm, 0.0);
  const double e = deg_to_rad(2.0);
  EXPECT_NEAR(servo_torque(s, e, 0.0, 0.0).torque_Nm, s.position_gain_Nm_per_rad * (e - 0.5 * s.deadband_rad()), 1e-15);
  EXPECT_NEAR(servo_torque(s, 0.0, e, 0.0).torque_Nm, -s.position_gain_Nm_per_rad * (e - 0.5 * s.deadband_rad()), 1e-15);
  EXPECT_FALSE(servo_torque(s, e, 0.0, 0.0).saturated);
}

TEST(ServoModel, SaturatesAtStallAndFollowsTheTorqueSpeedLine) {
  const ServoSpec s = sg90_servo();
  const double stall = s.stall_torque_Nm, w0 = s.no_load_speed_radps;
  // Far from its command, at rest: exactly the stall torque, flagged.
  const ServoTorque far = servo_torque(s, 1.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(far.torque_Nm, stall);
  EXPECT_TRUE(far.saturated);
  // Turning the way it pushes, the available torque falls linearly to zero at w0 ...
  EXPECT_NEAR(servo_torque(s, 1.0, 0.0, 0.5 * w0).torque_Nm, 0.5 * stall, 1e-15);
  EXPECT_NEAR(servo_torque(s, 1.0, 0.0, w0).torque_Nm, 0.0, 1e-15);
  // ... and back-driven against it, it resists with more than stall (the motor brakes).
  EXPECT_NEAR(servo_torque(s, 1.0, 0.0, -0.5 * w0).torque_Nm, 1.5 * stall, 1e-15);
  // The line's slope is the back-EMF damping, stall / w0 (0.0234 N m s/rad for the SG-90).
  EXPECT_NEAR(s.back_emf_damping_Nms_per_rad(), units::kgcm_to_Nm(2.5) / (deg_to_rad(60) / 0.1), 1e-15);
}

TEST(ServoModel, FrictionOpposesMotion) {
  ServoSpec s = sg90_servo();
  s.friction_Nm = 0.01;
  EXPECT_NEAR(servo_torque(s, 0.0, 0.0, 1.0).torque_Nm, -0.01 - s.back_emf_damping_Nms_per_rad(), 1e-12);
  EXPECT_NEAR(servo_torque(s, 0.0, 0.0, -1.0).torque_Nm, 0.01 + s.back_emf_damping_Nms_per_rad(), 1e-12);
}

TEST(ServoModel, EndStopsPushBackOnlyBeyondTheirAngle) {
  const ServoSpec s = sg90_servo();
  // The SG-90's pulses sweep 180 deg: its stops sit at +-95 deg.
  EXPECT_NEAR(s.hard_stop_rad, deg_to_rad(95.0), 1e-12);
  const double k = stop_stiffness_Nm_per_rad(s);
  EXPECT_NEAR(k, 100.0 * s.position_gain_Nm_per_rad, 1e-12);
  // Inside the stops a limp servo carries nothing (no friction set); 1 deg past one, k x 1 deg back.
  const ServoState limp{ServoCondition::kLimp, 0.0};
  EXPECT_EQ(servo_torque(s, limp, 0.3, deg_to_rad(94.0), 0.0).torque_Nm, 0.0);
  EXPECT_NEAR(servo_torque(s, limp, 0.3, deg_to_rad(96.0), 0.0).torque_Nm, -k * deg_to_rad(1.0), 1e-12);
  EXPECT_NEAR(servo_torque(s, limp, 0.3, -deg_to_rad(96.0), 0.0).torque_Nm, k * deg_to_rad(1.0), 1e-12);
  // A normal servo feels the stop on top of its own drive.
  EXPECT_NEAR(servo_torque(s, deg_to_rad(96.0), deg_to_rad(96.0), 0.0).torque_Nm, -k * deg_to_rad(1.0), 1e-12);
}

TEST(ServoModel, ALimpServoGivesNoDriveAndAJammedOneHoldsItsAngle) {
  ServoSpec s = sg90_servo();
  s.friction_Nm = 0.002;
  const ServoState limp{ServoCondition::kLimp, 0.0};
  // Far from its command, a healthy servo gives stall; a limp one only its friction.
  EXPECT_DOUBLE_EQ(servo_torque(s, 1.0, 0.0, 0.0).torque_Nm, s.stall_torque_Nm);
  EXPECT_EQ(servo_torque(s, limp, 1.0, 0.0, 0.0).torque_Nm, 0.0);
  EXPECT_NEAR(servo_torque(s, limp, 1.0, 0.0, 1.0).torque_Nm, -0.002, 1e-9);  // no back-EMF either
  const ServoState jammed{ServoCondition::kJammed, 0.2};
  const double k = stop_stiffness_Nm_per_rad(s);
  // Jammed at 0.2 rad: the command is ignored and the gears push back, beyond stall if need be.
  EXPECT_EQ(servo_torque(s, jammed, -1.0, 0.2, 0.0).torque_Nm, 0.0);
  EXPECT_NEAR(servo_torque(s, jammed, -1.0, 0.19, 0.0).torque_Nm, 0.01 * k, 1e-12);
  EXPECT_GT(servo_torque(s, jammed, 0.0, 0.1, 0.0).torque_Nm, s.stall_torque_Nm);
  EXPECT_FALSE(servo_torque(s, jammed, 0.0, 0.1, 0.0).saturated);
}

TEST(ServoModel, PulsesMapToAnglesThroughEachLegsDirection) {
  const ServoSpec s = sg90_servo();
  Leg up, down;
  up.pwm_direction = 1.0;
  down.pwm_direction = -1.0;
  // 1450 us is angle 0; 2400 us is +950 us = +90 deg on a +1 leg, -90 deg on a -1 leg.
  EXPECT_NEAR(command_from_pulse_us(s, up, 1450.0), 0.0, 1e-15);
  EXPECT_NEAR(command_from_pulse_us(s, up, 2400.0), deg_to_rad(90.0), 1e-12);
  EXPECT_NEAR(command_from_pulse_us(s, down, 2400.0), -deg_to_rad(90.0), 1e-12);
  EXPECT_NEAR(command_from_pulse_us(s, up, 5000.0), deg_to_rad(90.0), 1e-12);  // held at the end pulse
  for (const double a : {-0.4, -0.1, 0.0, 0.25}) {
    EXPECT_NEAR(command_from_pulse_us(s, down, pulse_from_command_rad(s, down, a)), a, 1e-13);
    EXPECT_NEAR(command_from_pulse_us(s, up, pulse_from_command_rad(s, up, a)), a, 1e-13);
  }
}

}  // namespace
}  // namespace stewie::dynamics
