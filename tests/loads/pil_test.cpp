// Processor in the loop: the firmware's Cortex-M7 image under QEMU flies the same flight as its
// host build, pulse for pulse, through every fault that restarts or starves it; its cost per
// control step is measured; and a broken link or a wrong image is an error that says so.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "firmware/app/mpu6050.h"
#include "firmware/app/stewie_params.h"
#include "firmware/backends/lockstep/lockstep.h"
#include "loads/flight/flight.h"
#include "loads/loop/pil.h"
#include "tests/test_support.h"

namespace stewie::loads {
namespace {
using Eigen::Quaterniond;
using Eigen::Vector3d;
namespace lockstep = firmware::lockstep;

// On the pad tilted 6 deg, then a 12 g boost for 1 s (the servos saturate), for `seconds`.
std::shared_ptr<const FlightProfile> pad_then_boost(double seconds) {
  std::vector<double> t;
  std::vector<Quaterniond> q;
  std::vector<Vector3d> f;
  for (double s = 0.0; s <= seconds + 1e-9; s += 0.01) {
    t.push_back(s);
    q.emplace_back(Eigen::AngleAxisd(units::deg_to_rad(6.0), Vector3d::UnitX()));
    const double g = s >= 2.5 && s < 3.5 ? 12.0 : 1.0;
    f.emplace_back(0, 0, g * units::kStandardGravity_mps2);
  }
  return std::make_shared<const FlightProfile>(FlightProfile::from_attitude("pad", "test", t, q, f));
}

FlightCase short_flight(bool pil) {
  FlightCase c;
  c.name = pil ? "pil" : "sitl";
  c.profile = pad_then_boost(5.0);
  c.payload = dynamics::Payload::point(0.612);
  c.startup_s = 0.0;
  c.pil = pil;
  // Every path through the link: a brownout (power off, a fresh application on power on), a
  // NaN plate sample, a base dropout and a bus error storm on the plate IMU.
  c.faults = {{FaultKind::kBrownout, -1, 1.0, 0.3},
              {FaultKind::kImuNan, 0, 1.8, 0.1},
              {FaultKind::kImuDropout, 1, 2.0, 0.3},
              {FaultKind::kImuBusErrors, 0, 4.0, 0.5}};
  return c;
}

TEST(Pil, TheCortexM7ImageFliesTheHostBuildsFlightPulseForPulse) {
  const FlightOutcome host = fly(testing::reference_plant(), short_flight(false));
  const FlightOutcome pil = fly(testing::reference_plant(), short_flight(true));
  ASSERT_TRUE(host.ok()) << host.error;
  ASSERT_TRUE(pil.ok()) << pil.error;
  ASSERT_TRUE(pil.pil.has_value());
  EXPECT_FALSE(host.pil.has_value());
  // control/ uses only IEEE-exact operations (its own sin, cos and atan2; no FMA contraction),
  // so the stated bound is 0: every pulse the image wrote equals the host build's, and the
  // plant, fed the same pulses, flies the same flight to the last bit.
  const PilCost& p = *pil.pil;
  EXPECT_EQ(p.frames_differing, 0);
  // 5 s of 20 ms frames, less the 0.3 s brownout's 15, give or take the edges.
  EXPECT_NEAR(static_cast<double>(p.frames_compared), 250.0 - 15.0, 2.0);
  ASSERT_EQ(pil.samples.size(), host.samples.size());
  for (std::size_t i = 0; i < host.samples.size(); ++i) {
    ASSERT_EQ(pil.samples[i].command_rad, host.samples[i].command_rad) << "at " << host.samples[i].t_s << " s";
    ASSERT_EQ(pil.samples[i].status, host.samples[i].status) << "at " << host.samples[i].t_s << " s";
  }
  EXPECT_EQ(pil.tilt_max_rad, host.tilt_max_rad);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(pil.servos[i].peak_torque_Nm, host.servos[i].peak_torque_Nm);
  // The counters come back over the link, across the restart.
  EXPECT_EQ(pil.counters.resets, 2u);
  EXPECT_EQ(pil.counters.resets, host.counters.resets);
  EXPECT_EQ(pil.counters.imu_nan[0], host.counters.imu_nan[0]);
  EXPECT_GT(pil.counters.imu_nan[0], 0u);
  EXPECT_EQ(pil.counters.imu_stale[1], host.counters.imu_stale[1]);
  EXPECT_EQ(pil.counters.steps, host.counters.steps);
  EXPECT_EQ(pil.bus_errors[0], host.bus_errors[0]);
  EXPECT_GE(pil.bus_errors[0], 40u);  // 0.5 s of reads, every third transaction NACKed
  EXPECT_EQ(pil.safety.pulses_written, host.safety.pulses_written);
  EXPECT_EQ(pil.safety.pulses_out_of_range, 0);

  // The cost: one control step per 5 ms while powered (4.7 s: 940, and start()'s own step is
  // not a tick's). `./stewie firmware cost` measures about 3100 instructions per step on a
  // replayed sequence; a step is a few thousand, never zero (SysTick not counting) and far
  // inside the 3 million the Teensy has in 5 ms.
  EXPECT_NEAR(static_cast<double>(p.control_steps), 940.0, 3.0);
  EXPECT_GT(p.instructions_mean, 1000.0);
  EXPECT_LT(p.instructions_mean, 30000.0);
  EXPECT_GE(p.instructions_max, p.instructions_mean);
  EXPECT_GE(p.tick_instructions_max, p.instructions_max);  // the tick adds the IMU reads and the HAL
  EXPECT_LT(p.tick_instructions_max, p.budget_instructions);
  EXPECT_FALSE(p.instructions_max_phase.empty());
  // The time of the max is a control step's: on the 5 ms grid, inside the flight.
  EXPECT_GE(p.instructions_max_at_s, 0.0);
  EXPECT_LE(p.instructions_max_at_s, 5.0);
  EXPECT_NEAR(std::remainder(p.instructions_max_at_s, 0.005), 0.0, 1e-9) << p.instructions_max_at_s;
  EXPECT_NE(pil.governing.check, "pil");
}

// Through the whole harness: an image that flies a configuration unlike the host build's (its
// leg1 servo trimmed 10 us) is caught at its first servo frame, and the case fails on it.
TEST(Pil, AFlightWhoseImageDiffersFromTheHostBuildFails) {
  FlightCase c = short_flight(true);
  c.faults.clear();
  c.duration_s = 1.0;
  control::ControllerConfig trimmed = firmware::stewie_controller_config();
  trimmed.servo[0].neutral_us += 10.0f;
  c.pil_image_controller = trimmed;
  const FlightOutcome o = fly(testing::reference_plant(), c);
  ASSERT_TRUE(o.ok()) << o.error;
  ASSERT_TRUE(o.pil.has_value());
  EXPECT_EQ(o.pil->frames_compared, 50);
  EXPECT_EQ(o.pil->frames_differing, 50);
  EXPECT_EQ(o.verdict, Verdict::kFail);
  EXPECT_EQ(o.governing.check, "pil");
}

// The comparison is real: an image configured unlike the host build shows it at once. Both
// get the same ticks and samples; the image's leg1 servo is trimmed 10 us (1.5 timer ticks
// per us: 15 ticks), which moves every leg1 pulse it writes.
TEST(Pil, AnImageConfiguredDifferentlyWritesDifferentPulses) {
  control::ControllerConfig a = firmware::stewie_controller_config();
  control::ControllerConfig b = a;
  b.servo[0].neutral_us += 10.0f;
  PilLink link(b);
  lockstep::Target host;
  host.configure(a);
  lockstep::Reply rh, rp;
  int frames = 0, differing = 0;
  for (uint32_t tick = 0; tick <= 2000; ++tick) {
    lockstep::Request r;
    r.kind = tick == 0 ? lockstep::kPowerOn : lockstep::kTick;
    r.tick_ms = tick;
    r.time_us = tick * 1000u;
    // A plate tilted 5 deg about x, at rest; the base level.
    const float s = std::sin(units::deg_to_rad(5.0f)), c = std::cos(units::deg_to_rad(5.0f));
    const float g = static_cast<float>(units::kStandardGravity_mps2);
    firmware::encode_mpu6050({0, 0, 0}, {0, g * s, g * c}, r.registers[0]);
    firmware::encode_mpu6050({0, 0, 0}, {0, 0, g}, r.registers[1]);
    r.flags = lockstep::kNewImu0 | lockstep::kNewImu1;
    host.handle(r, &rh);
    link.send(r);
    rp = link.drain([](const lockstep::Reply&) {});
    if (tick % 20 == 0 && tick > 0) {
      ++frames;
      if (std::memcmp(rh.pulse_ticks, rp.pulse_ticks, sizeof rh.pulse_ticks) != 0) ++differing;
      EXPECT_EQ(rh.pulse_ticks[1], rp.pulse_ticks[1]) << tick;  // the untrimmed legs agree
      EXPECT_EQ(rh.pulse_ticks[2], rp.pulse_ticks[2]) << tick;
    }
  }
  EXPECT_EQ(frames, 100);
  EXPECT_EQ(differing, frames);  // from the first frame: start() centres the servos
}

TEST(Pil, AMissingOrWrongImageIsAnErrorThatSaysWhatToDo) {
  const control::ControllerConfig config = firmware::stewie_controller_config();
  try {
    PilLink link(config, "/nonexistent/stewie_fw_pil.elf");
    FAIL() << "no error for a missing image";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/stewie_fw_pil.elf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("STEWIE_PIL_ELF"), std::string::npos) << e.what();
  }
  // The replay image is a Cortex-M7 program too, but not the lockstep one: it looks for its
  // imu.bin, says so and exits.
  std::string replay = pil_image_path();
  replay.replace(replay.find("stewie_fw_pil.elf"), std::strlen("stewie_fw_pil.elf"), "stewie_fw_qemu.elf");
  try {
    PilLink link(config, replay);
    FAIL() << "no error for the replay image";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("QEMU exited with code 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("imu.bin"), std::string::npos) << e.what();
  }
  // And through a flight: the case is an ERROR with the reason, not numbers.
  setenv("STEWIE_PIL_ELF", "/nonexistent/image.elf", 1);
  const FlightOutcome o = fly(testing::reference_plant(), short_flight(true));
  unsetenv("STEWIE_PIL_ELF");
  EXPECT_EQ(o.verdict, Verdict::kError);
  EXPECT_NE(o.error.find("/nonexistent/image.elf"), std::string::npos) << o.error;
}

}  // namespace
}  // namespace stewie::loads
