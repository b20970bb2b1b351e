// The flight controller: fault paths hold the output and count, and the two error modes on a
// quasi-static plate (signed levels it, the paper's |E| cannot).
#include <gtest/gtest.h>

#include <cmath>

#include "control/flight_controller.h"
#include "firmware/app/stewie_params.h"
#include "tests/control/toy_plate.h"

namespace stewie::control {
namespace {

ImuSample level_sample(uint32_t t_us) {
  ImuSample s;
  s.accel_mps2 = {0.0f, 0.0f, kStandardGravity_mps2};
  s.timestamp_us = t_us;
  s.fresh = true;
  return s;
}

TEST(FlightController, FaultsHoldTheOutputCountAndRecoverBumplessly) {
  FlightController c(firmware::stewie_controller_config());
  uint32_t t = 0;
  // A tilted plate for 1 s: the servos move off neutral.
  ImuSample tilted = level_sample(0);
  tilted.accel_mps2 = {0.0f, 1.0f, 9.75f};
  c.reset(tilted, level_sample(t), t);
  ControlOutput out;
  for (int k = 0; k < 200; ++k) {
    t += 5000;
    tilted.timestamp_us = t;
    out = c.step(tilted, level_sample(t), t);
  }
  const ControlOutput before = out;
  ASSERT_GT(std::abs(before.servo_angle_rad[0]), 1e-3f);

  // NaN sample: not used, counted, output held.
  t += 5000;
  ImuSample bad = tilted;
  bad.timestamp_us = t;
  bad.gyro_radps.x = std::nanf("");
  out = c.step(bad, level_sample(t), t);
  EXPECT_TRUE(out.status & kTopImuNan);
  EXPECT_TRUE(out.status & kHoldingOutput);
  EXPECT_EQ(c.faults().imu_nan[0], 1u);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(out.servo_angle_rad[j], before.servo_angle_rad[j]);
  // Out of range: a clipped accelerometer.
  t += 5000;
  ImuSample clipped = tilted;
  clipped.timestamp_us = t;
  clipped.accel_mps2.z = 200.0f;
  out = c.step(clipped, level_sample(t), t);
  EXPECT_TRUE(out.status & kTopImuRange);
  EXPECT_EQ(c.faults().imu_range[0], 1u);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(out.servo_angle_rad[j], before.servo_angle_rad[j]);

  // Dropout: no fresh top data. Within 20 ms nothing is flagged; then stale + hold.
  ImuSample none = tilted;
  none.fresh = false;
  bool saw_hold = false, saw_safe = false;
  for (int k = 0; k < 80; ++k) {  // 400 ms
    t += 5000;
    out = c.step(none, level_sample(t), t);
    if (out.status & kHoldingOutput) {
      saw_hold = true;
      for (int j = 0; j < 3; ++j) EXPECT_EQ(out.servo_angle_rad[j], before.servo_angle_rad[j]);
    }
    if (out.status & kSafeMode) saw_safe = true;
  }
  EXPECT_TRUE(saw_hold);
  EXPECT_TRUE(out.status & kTopImuStale);
  EXPECT_TRUE(saw_safe);  // 250 ms without data: slewing to neutral
  EXPECT_GT(c.faults().imu_stale[0], 40u);
  EXPECT_LT(std::abs(out.servo_angle_rad[0]), std::abs(before.servo_angle_rad[0]));
  // The controller never went silent: every step produced pulses inside the travel.
  for (int j = 0; j < 3; ++j) EXPECT_GT(out.pulse[j].ticks, 0u);

  // Recovery: good data again, and the first output continues from the held one.
  const float held = out.servo_angle_rad[0];
  t += 5000;
  tilted.timestamp_us = t;
  out = c.step(tilted, level_sample(t), t);
  EXPECT_FALSE(out.status & (kTopImuStale | kHoldingOutput | kSafeMode));
  // Without the bumpless reset the proportional part would jump by kp e = 0.05 rad; what is
  // left is one step of integration (ki e dt ~ 0.005) and one filter update (~0.006).
  EXPECT_NEAR(out.servo_angle_rad[0], held, 0.015f);
}

TEST(FlightController, MissedDeadlineIsCounted) {
  FlightController c(firmware::stewie_controller_config());
  c.reset(level_sample(0), level_sample(0), 0);
  c.step(level_sample(5000), level_sample(5000), 5000);
  const ControlOutput late = c.step(level_sample(17000), level_sample(17000), 17000);  // 12 ms later
  EXPECT_TRUE(late.status & kDeadlineMissed);
  EXPECT_EQ(c.faults().deadline_missed, 1u);
}

float run_closed_loop(ErrorMode mode, uint32_t* saturated_steps) {
  const ControllerConfig cfg = firmware::stewie_controller_config(mode);
  testing::ToyPlate plate(cfg.geometry, {0.002, -0.001, 0.0});  // base 2 mm high at leg1, 1 mm low at leg2
  FlightController c(cfg);
  uint32_t t = 0;
  auto sample = [&](uint32_t time) {
    ImuSample s = level_sample(time);
    s.gyro_radps = plate.gyro_radps(0.005);
    s.accel_mps2 = plate.accel_mps2();
    return s;
  };
  c.reset(sample(t), level_sample(t), t);
  for (int k = 0; k < 10 * 200; ++k) {
    t += 5000;
    const ControlOutput out = c.step(sample(t), level_sample(t), t);
    plate.servo_step(out.servo_angle_rad, 0.005);
  }
  *saturated_steps = c.faults().output_saturated;
  return static_cast<float>(plate.spread_m());
}

TEST(FlightController, SignedErrorLevelsThePlateAndThePaperFormCannot) {
  uint32_t sat_signed = 0, sat_paper = 0;
  const float signed_spread = run_closed_loop(ErrorMode::kSigned, &sat_signed);
  const float paper_spread = run_closed_loop(ErrorMode::kPaper, &sat_paper);
  // Signed: the three ball heights agree to 0.05 mm after 10 s (the filter's 1 s time
  // constant and the IMU-free plant leave nothing else).
  EXPECT_LT(signed_spread, 5e-5f);
  EXPECT_EQ(sat_signed, 0u);
  // Paper: |E| is never negative, so no leg is ever lowered; the high leg is driven further up
  // until its servo saturates and the plate stays tilted.
  EXPECT_GT(paper_spread, 1e-3f);
  EXPECT_GT(sat_paper, 0u);
}

TEST(FlightController, RocketReferenceUsesThePlateRelativeToTheBase) {
  // Both IMUs see the same 5 deg roll: level to gravity the plate is tilted, relative to the
  // rocket it is parallel, so only the gravity reference produces a height error.
  ImuSample tilted = level_sample(0);
  tilted.accel_mps2 = {0.0f, 0.854f, 9.769f};  // 5 deg roll
  for (LevelReference ref : {LevelReference::kGravity, LevelReference::kRocket}) {
    ControllerConfig cfg = firmware::stewie_controller_config();
    cfg.reference = ref;
    FlightController c(cfg);
    c.reset(tilted, tilted, 0);
    tilted.timestamp_us = 5000;
    const ControlOutput out = c.step(tilted, tilted, 5000);
    EXPECT_NEAR(out.plate_in_base.roll, 0.0f, 1e-5f);
    EXPECT_NEAR(out.plate.roll, 0.0873f, 1e-3f);
    const float spread = out.ball_z_m[0] - out.ball_z_m[1];
    if (ref == LevelReference::kGravity) EXPECT_GT(spread, 1e-3f);
    else EXPECT_NEAR(spread, 0.0f, 1e-6f);
  }
}

}  // namespace
}  // namespace stewie::control
