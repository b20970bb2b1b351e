// The flight application on the simulator's HAL: the real MPU6050 driver, tasks and pulse
// output in a closed loop with a known-answer plate, and a bus dropout.
#include <gtest/gtest.h>

#include "control/servo_output.h"
#include "firmware/app/flight_app.h"
#include "firmware/app/stewie_params.h"
#include "firmware/backends/host/sim_hal.h"
#include "tests/control/toy_plate.h"

namespace stewie::firmware {
namespace {

TEST(SimHal, FlightAppLevelsAPlateThroughTheRealDriverAndPulses) {
  const control::ControllerConfig cfg = stewie_controller_config();
  testing::ToyPlate plate(cfg.geometry, {0.002, -0.001, 0.0});
  SimHal hal;
  FlightApp app(hal, cfg);
  const control::Vec3 level{0.0f, 0.0f, control::kStandardGravity_mps2};
  hal.set_imu(kMpuAddressLow, plate.gyro_radps(0.005), plate.accel_mps2());
  hal.set_imu(kMpuAddressHigh, {}, level);
  app.start();
  float commanded[3] = {0, 0, 0};
  for (uint32_t tick = 1; tick <= 10000; ++tick) {  // 10 s of 1 ms ticks
    hal.set_time_us(tick * 1000);
    if (tick % 5 == 0) {
      // One count of dither on each z (a live sensor never repeats all six values; a frozen one
      // is rejected as stuck).
      const float d = 0.005f * static_cast<float>(tick % 2);
      const control::Vec3 base{0.0f, 0.0f, level.z + d};
      control::Vec3 top = plate.accel_mps2();
      top.z += d;
      hal.set_imu(kMpuAddressLow, plate.gyro_radps(0.005), top);
      hal.set_imu(kMpuAddressHigh, {}, base);
    }
    run_tasks_for_tick(app, tick);
    // The servos see only the 50 Hz pulses, decoded with each servo's calibration.
    if (tick % 20 == 0)
      for (uint8_t j = 0; j < 3; ++j)
        commanded[j] = control::pulse_to_angle(static_cast<float>(hal.pulse_ticks(j)) * cfg.servo[j].tick_us, cfg.servo[j]);
    if (tick % 5 == 0) plate.servo_step(commanded, 0.005);
  }
  // Level to within 0.1 mm (the 50 Hz pulse frame adds lag and 1/150 us quantisation).
  EXPECT_LT(plate.spread_m(), 1e-4);
  EXPECT_EQ(app.controller().faults().imu_stale[0], 0u);
  EXPECT_EQ(hal.log_count(), 10000u / 20u);
  EXPECT_NEAR(hal.last_log().top_accel_mps2[2], control::kStandardGravity_mps2, 0.05f);
}

TEST(SimHal, BusDropoutIsCountedAndTheOutputHeld) {
  SimHal hal;
  FlightApp app(hal, stewie_controller_config());
  const control::Vec3 level{0.0f, 0.0f, control::kStandardGravity_mps2};
  hal.set_imu(kMpuAddressLow, {}, level);
  hal.set_imu(kMpuAddressHigh, {}, level);
  app.start();
  // 300 ms to align, then the plate IMU drops off the bus for 100 ms.
  for (uint32_t tick = 1; tick <= 400; ++tick) {
    hal.set_time_us(tick * 1000);
    if (tick == 300) hal.set_imu_offline(kMpuAddressLow, true);
    if (tick % 5 == 0) {
      const control::Vec3 live{0.0f, 0.0f, level.z + 0.005f * static_cast<float>(tick % 2)};
      hal.set_imu(kMpuAddressLow, {}, live);
      hal.set_imu(kMpuAddressHigh, {}, live);
    }
    run_tasks_for_tick(app, tick);
  }
  EXPECT_FALSE(app.output().status & control::kNotAligned);
  EXPECT_GT(app.controller().faults().imu_stale[0], 0u);
  EXPECT_TRUE(app.output().status & control::kTopImuStale);
  EXPECT_EQ(app.controller().faults().imu_stale[1], 0u);
}

}  // namespace
}  // namespace stewie::firmware
