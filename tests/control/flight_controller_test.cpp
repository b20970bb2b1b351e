// The flight controller: fault paths hold the output and count, and the two error modes on a
// quasi-static plate (signed levels it, the paper's |E| cannot).
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "control/flight_controller.h"
#include "firmware/app/stewie_params.h"
#include "tests/control/toy_plate.h"

namespace stewie::control {
namespace {

// A live sensor's last bits never repeat for long (a frozen one is rejected as stuck): the
// samples carry a small deterministic dither, far below anything the controller acts on.
float dither(uint32_t t_us) { return 1e-4f * static_cast<float>((t_us / 5000) % 5); }

ImuSample level_sample(uint32_t t_us) {
  ImuSample s;
  s.accel_mps2 = {dither(t_us), 0.0f, kStandardGravity_mps2};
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
    tilted.accel_mps2.x = dither(t);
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
  tilted.accel_mps2.x = dither(t);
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

struct LoopResult {
  float spread_m = 0;
  float mean_servo_rad = 0;
  uint32_t saturated_steps = 0;
};

LoopResult run_loop(ControllerConfig cfg, std::array<double, 3> misalignment_m, double seconds) {
  testing::ToyPlate plate(cfg.geometry, misalignment_m);
  FlightController c(cfg);
  uint32_t t = 0;
  auto sample = [&](uint32_t time) {
    ImuSample s = level_sample(time);
    s.gyro_radps = plate.gyro_radps(0.005);
    s.accel_mps2 = plate.accel_mps2();
    return s;
  };
  c.reset(sample(t), level_sample(t), t);
  ControlOutput out;
  for (int k = 0; k < seconds * 200; ++k) {
    t += 5000;
    out = c.step(sample(t), level_sample(t), t);
    plate.servo_step(out.servo_angle_rad, 0.005);
  }
  return {static_cast<float>(plate.spread_m()), (out.servo_angle_rad[0] + out.servo_angle_rad[1] + out.servo_angle_rad[2]) / 3,
          c.faults().output_saturated};
}

TEST(FlightController, HeaveCentringKeepsTheLegsInsideTheirTravel) {
  // The base is 8 mm high at leg 1. The IMU sees only tilt, so the median set-point holds
  // legs 2 and 3 still and asks leg 1 alone for asin(8 / 15) = 32 deg: beyond its 30 deg
  // travel, the plate cannot level. Centring the mean crank angle splits the correction,
  // -21 / +10 / +10 deg, and the plate levels.
  ControllerConfig off = firmware::stewie_controller_config();
  off.heave_centring_per_s = 0.0f;
  const LoopResult without = run_loop(off, {0.008, 0.0, 0.0}, 20);
  EXPECT_GT(without.spread_m, 3e-4f);
  EXPECT_GT(without.saturated_steps, 100u);
  const LoopResult with = run_loop(firmware::stewie_controller_config(), {0.008, 0.0, 0.0}, 20);
  EXPECT_LT(with.spread_m, 5e-5f);
  // The mean decays as exp(-0.5 t) while the tilt loop keeps level: after 20 s it is within
  // 1 deg (the toy plate's heights are r sin(theta), so equal angles are not exactly heave).
  EXPECT_LT(std::abs(with.mean_servo_rad), 0.0175f);
}

TEST(FlightController, RocketModeHoldsOnABadBaseSampleAndGoesSafeWhenTheBaseIsStale) {
  ControllerConfig cfg = firmware::stewie_controller_config();
  cfg.reference = LevelReference::kRocket;
  FlightController c(cfg);
  ImuSample tilted = level_sample(0);
  tilted.accel_mps2 = {0.0f, 1.0f, 9.75f};
  c.reset(tilted, level_sample(0), 0);
  uint32_t t = 0;
  ControlOutput out;
  for (int k = 0; k < 100; ++k) {
    t += 5000;
    tilted.timestamp_us = t;
    tilted.accel_mps2.x = dither(t);
    out = c.step(tilted, level_sample(t), t);
  }
  ASSERT_GT(std::abs(out.servo_angle_rad[0]), 1e-3f);
  const ControlOutput before = out;
  // A NaN base sample: the plate relative to the base is unknown this step: hold.
  t += 5000;
  tilted.timestamp_us = t;
  tilted.accel_mps2.x = dither(t);
  ImuSample bad = level_sample(t);
  bad.accel_mps2.z = std::nanf("");
  out = c.step(tilted, bad, t);
  EXPECT_TRUE(out.status & kBaseImuNan);
  EXPECT_TRUE(out.status & kHoldingOutput);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(out.servo_angle_rad[j], before.servo_angle_rad[j]);
  // The base stops answering: hold, then safe mode after 250 ms, although the plate IMU is fine.
  ImuSample none = level_sample(t);
  none.fresh = false;
  bool saw_safe = false;
  for (int k = 0; k < 80; ++k) {
    t += 5000;
    tilted.timestamp_us = t;
    tilted.accel_mps2.x = dither(t);
    out = c.step(tilted, none, t);
    EXPECT_TRUE(out.status & (kHoldingOutput | kSafeMode));
    saw_safe = saw_safe || (out.status & kSafeMode);
  }
  EXPECT_TRUE(saw_safe);
  EXPECT_LT(std::abs(out.servo_angle_rad[0]), std::abs(before.servo_angle_rad[0]));
  // In gravity mode the base IMU is not part of the measurement: a stale base is only counted.
  FlightController g(firmware::stewie_controller_config());
  g.reset(tilted, level_sample(t), t);
  for (int k = 0; k < 60; ++k) {  // aligned after 200 ms
    t += 5000;
    tilted.timestamp_us = t;
    tilted.accel_mps2.x = dither(t);
    g.step(tilted, level_sample(t), t);
  }
  for (int k = 0; k < 80; ++k) {
    t += 5000;
    tilted.timestamp_us = t;
    tilted.accel_mps2.x = dither(t);
    out = g.step(tilted, none, t);
  }
  EXPECT_TRUE(out.status & kBaseImuStale);
  EXPECT_FALSE(out.status & (kHoldingOutput | kSafeMode));
}

TEST(FlightController, AResetInFreeFallWaitsForGravityBeforeAligning) {
  FlightController c(firmware::stewie_controller_config());
  // A brownout in coast: the accelerometers read only drag, 0.2 g toward the tail. Starting the
  // filter from that would take the plate for upside down.
  ImuSample coast = level_sample(0);
  coast.accel_mps2 = {0.0f, 0.0f, -0.2f * kStandardGravity_mps2};
  c.reset(coast, coast, 0);
  uint32_t t = 0;
  ControlOutput out;
  for (int k = 0; k < 100; ++k) {
    t += 5000;
    coast.timestamp_us = t;
    coast.accel_mps2.x = dither(t);
    out = c.step(coast, coast, t);
    EXPECT_TRUE(out.status & kNotAligned);
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(out.servo_angle_rad[j], 0.0f);
      EXPECT_EQ(out.pulse[j].ticks, angle_to_pulse(0.0f, c.config().servo[j]).ticks);
    }
  }
  // Under the parachute the accelerometers read 1 g again: after 200 ms the controller aligns.
  ImuSample tilted = level_sample(t);
  tilted.accel_mps2 = {0.0f, 1.0f, 9.75f};
  int aligned_at = -1;
  for (int k = 0; k < 100 && aligned_at < 0; ++k) {
    t += 5000;
    tilted.timestamp_us = t;
    tilted.accel_mps2.x = dither(t);
    out = c.step(tilted, level_sample(t), t);
    if (!(out.status & kNotAligned)) aligned_at = k;
  }
  EXPECT_EQ(aligned_at, 40);  // 200 ms at 5 ms
  EXPECT_NEAR(out.plate.roll, std::atan2(1.0f, 9.75f), 1e-3f);
  EXPECT_EQ(c.faults().resets, 1u);
  EXPECT_GE(c.faults().unaligned_steps, 140u);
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
    ControlOutput out;
    for (uint32_t k = 1; k <= 42; ++k) {  // aligned after 200 ms of 1 g, then one control step
      tilted.timestamp_us = 5000 * k;
      tilted.accel_mps2.x = dither(5000 * k);
      out = c.step(tilted, tilted, 5000 * k);
    }
    ASSERT_FALSE(out.status & kNotAligned);
    EXPECT_NEAR(out.plate_in_base.roll, 0.0f, 1e-5f);
    EXPECT_NEAR(out.plate.roll, 0.0873f, 1e-3f);
    const float spread = out.ball_z_m[0] - out.ball_z_m[1];
    if (ref == LevelReference::kGravity) EXPECT_GT(spread, 1e-3f);
    else EXPECT_NEAR(spread, 0.0f, 1e-6f);
  }
}

// A level, still sensor whose gyro reads a constant zero-rate offset, plus a little noise
// (+-2e-4 rad/s, a live sensor's: the MPU6050's 0.005 deg/s/sqrt(Hz) over 44 Hz is 7e-4 rms).
ImuSample offset_gyro_sample(uint32_t t_us, Vec3 bias_radps) {
  ImuSample s = level_sample(t_us);
  const float n = 2e-4f * (static_cast<float>((t_us / 5000) % 3) - 1.0f);
  s.gyro_radps = {bias_radps.x + n, bias_radps.y - n, bias_radps.z + n};
  return s;
}

float roll_after(FlightController& c, Vec3 bias, uint32_t* t, int steps) {
  ControlOutput out;
  for (int k = 0; k < steps; ++k) {
    *t += 5000;
    out = c.step(offset_gyro_sample(*t, bias), offset_gyro_sample(*t, bias), *t);
  }
  return out.plate.roll;
}

TEST(FlightController, PowerOnCalibrationTakesTheGyroOffsetAtRest) {
  // 2 deg/s on x, the ASSUMPTION bound of the sensor model, and smaller offsets on y and z.
  const Vec3 bias{0.035f, -0.02f, 0.01f};
  FlightController c(firmware::stewie_controller_config());
  uint32_t t = 0;
  c.reset(offset_gyro_sample(0, bias), offset_gyro_sample(0, bias), 0);
  const float calibrated = roll_after(c, bias, &t, 400);  // 2 s, aligned after 0.2 s
  // The window's mean: the noise averages to within 1e-4 rad/s.
  const Vec3 b = c.attitude_filter(0).gyro_bias_radps();
  EXPECT_NEAR(b.x, bias.x, 1e-4f);
  EXPECT_NEAR(b.y, bias.y, 1e-4f);
  EXPECT_NEAR(b.z, bias.z, 1e-4f);
  EXPECT_LT(std::abs(calibrated), 1e-3f);
  // Without it (a window never at rest, and no wait for one), the filter starts from zero bias
  // and holds the plate tilted by about b / kp = 0.035 rad until ki learns it (20 s).
  ControllerConfig cfg = firmware::stewie_controller_config();
  cfg.rest_gyro_spread_radps = 0.0f;
  cfg.align_rest_wait_us = 0;
  FlightController u(cfg);
  t = 0;
  u.reset(offset_gyro_sample(0, bias), offset_gyro_sample(0, bias), 0);
  const float uncalibrated = roll_after(u, bias, &t, 400);
  EXPECT_NEAR(std::abs(uncalibrated), bias.x / cfg.filter.kp, 0.4f * bias.x / cfg.filter.kp);
}

TEST(FlightController, AlignmentWaitsForTheGyrosToComeToRest) {
  // After a brownout the plate still swings: the gyro reads +-0.1 rad/s for 0.5 s, then rests
  // with its offset. The window starts again while it moves, so the bias is the offset.
  const Vec3 bias{0.03f, 0.0f, 0.0f};
  FlightController c(firmware::stewie_controller_config());
  uint32_t t = 0;
  c.reset(offset_gyro_sample(0, bias), offset_gyro_sample(0, bias), 0);
  ControlOutput out;
  int aligned_at = -1;
  for (int k = 0; k < 400 && aligned_at < 0; ++k) {
    t += 5000;
    ImuSample s = offset_gyro_sample(t, bias);
    if (t <= 500000) s.gyro_radps.y = (k % 2 ? 0.1f : -0.1f);
    out = c.step(s, offset_gyro_sample(t, bias), t);
    if (!(out.status & kNotAligned)) aligned_at = k;
  }
  EXPECT_GE(aligned_at, 100 + 40 - 1);  // 0.5 s moving, then a 200 ms window at rest
  EXPECT_LE(aligned_at, 100 + 2 * 40);
  EXPECT_NEAR(c.attitude_filter(0).gyro_bias_radps().x, bias.x, 1e-4f);
  // Moving for ever: after align_rest_wait it aligns anyway, without a bias.
  FlightController m(firmware::stewie_controller_config());
  t = 0;
  m.reset(level_sample(0), level_sample(0), 0);
  aligned_at = -1;
  for (int k = 0; k < 1000 && aligned_at < 0; ++k) {
    t += 5000;
    ImuSample s = level_sample(t);
    s.gyro_radps.y = (k % 2 ? 0.1f : -0.1f);
    out = m.step(s, level_sample(t), t);
    if (!(out.status & kNotAligned)) aligned_at = k;
  }
  const int wait_steps = static_cast<int>(m.config().align_rest_wait_us / 5000);
  EXPECT_GE(aligned_at, wait_steps - 1);
  EXPECT_LE(aligned_at, wait_steps + 40);
  EXPECT_EQ(m.attitude_filter(0).gyro_bias_radps().y, 0.0f);
}

TEST(FlightController, AFrozenImuIsStuckThenStaleAndTheOutputHeld) {
  FlightController c(firmware::stewie_controller_config());
  uint32_t t = 0;
  c.reset(level_sample(0), level_sample(0), 0);
  ControlOutput out;
  for (int k = 0; k < 100; ++k) {
    t += 5000;
    out = c.step(level_sample(t), level_sample(t), t);
  }
  ASSERT_FALSE(out.status & kNotAligned);
  // The plate IMU's registers freeze: the same six values every sample (fresh timestamps).
  const ImuSample frozen = level_sample(t);
  const uint32_t n = c.config().stuck_after_samples;
  int first_stuck = -1, first_stale = -1;
  for (int k = 0; k < 40; ++k) {
    t += 5000;
    ImuSample s = frozen;
    s.timestamp_us = t;
    out = c.step(s, level_sample(t), t);
    if (first_stuck < 0 && (out.status & kTopImuStuck)) first_stuck = k;
    if (first_stale < 0 && (out.status & kTopImuStale)) first_stale = k;
  }
  // The frozen value is the last live sample's: its n-th repeat is the first one rejected.
  EXPECT_EQ(first_stuck, static_cast<int>(n));
  EXPECT_EQ(c.faults().imu_stuck[0], 40u - n);
  // Stale 20 ms (4 periods) after the last sample used.
  EXPECT_EQ(first_stale, static_cast<int>(n) + 4);
  EXPECT_TRUE(out.status & kHoldingOutput);
  EXPECT_EQ(c.faults().imu_stuck[1], 0u);
  // It comes back: live samples are used again at once.
  t += 5000;
  out = c.step(level_sample(t), level_sample(t), t);
  EXPECT_FALSE(out.status & (kTopImuStuck | kTopImuStale));
}

}  // namespace
}  // namespace stewie::control
