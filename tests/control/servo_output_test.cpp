// Angle to PWM pulse: calibration, direction, quantisation, saturation.
#include <gtest/gtest.h>

#include <cmath>

#include "control/servo_output.h"

namespace stewie::control {
namespace {

TEST(ServoOutput, CalibrationAndQuantisation) {
  ServoCalibration cal;  // 1450 us neutral, 2000/pi us per rad, 1/150 us ticks
  EXPECT_NEAR(angle_to_pulse(0.0f, cal).pulse_us, 1450.0f, 1e-3f);
  for (float a = -0.5f; a <= 0.5f; a += 0.01f) {
    const ServoPulse p = angle_to_pulse(a, cal);
    const double exact = 1450.0 + 2000.0 / M_PI * a;
    EXPECT_LE(std::abs(p.pulse_us - exact), cal.tick_us / 2 + 1e-3) << a;  // within half a tick
    EXPECT_NEAR(p.ticks * cal.tick_us, p.pulse_us, 1e-3);
    EXPECT_FALSE(p.saturated);
    EXPECT_NEAR(pulse_to_angle(p.pulse_us, cal), a, 1e-5);
  }
  cal.direction = -1.0f;
  EXPECT_LT(angle_to_pulse(0.3f, cal).pulse_us, 1450.0f);
}

TEST(ServoOutput, BeyondTravelIsHeldAtTheLimitAndFlagged) {
  ServoCalibration cal;
  const ServoPulse hi = angle_to_pulse(2.0f, cal);  // 1450 + 1273 us > 2400
  EXPECT_TRUE(hi.saturated);
  EXPECT_LE(hi.pulse_us, cal.max_us);
  EXPECT_GT(hi.pulse_us, cal.max_us - cal.tick_us);
  const ServoPulse lo = angle_to_pulse(-2.0f, cal);
  EXPECT_TRUE(lo.saturated);
  EXPECT_GE(lo.pulse_us, cal.min_us);
  const ServoPulse nan = angle_to_pulse(std::nanf(""), cal);
  EXPECT_TRUE(nan.saturated);
  EXPECT_NEAR(nan.pulse_us, cal.neutral_us, 1e-3f);
}

}  // namespace
}  // namespace stewie::control
