// Flights with the firmware in the loop.
#include <gtest/gtest.h>

#include <cstdio>

#include "loads/flight.h"
#include "tests/test_support.h"

namespace stewie::loads {
namespace {

TEST(Flight, Explore) {
  FlightCase c;
  c.name = "altair";
  c.profile = std::make_shared<const FlightProfile>(altair_profile());
  c.payload = dynamics::Payload::point(0.612);
  for (bool on : {true, false}) {
    c.controller = on;
    const FlightOutcome o = fly(testing::reference_plant(), c);
    std::printf("%s\n", o.headline.c_str());
    for (const auto& p : o.phases)
      std::printf("  %-8s %7.2f..%7.2f tilt max %6.2f rms %6.2f base %6.2f load %5.2f g torque %.3f sat %.2f\n", p.name.c_str(),
                  p.start_s, p.end_s, p.tilt_max_rad * 57.2958, p.tilt_rms_rad * 57.2958, p.base_tilt_max_rad * 57.2958,
                  p.max_load_g, p.peak_servo_torque_Nm, p.saturation_s);
    std::printf("  steps %ld per tick %.2f wall %.2f\n", o.plant_steps, o.plant_steps / (o.simulated_s * 1000), o.wall_s);
    std::printf("  safety %ld/%ld/%ld  counters nan %u/%u stale %u/%u sat %u resets %u\n", o.safety.pulses_written,
                o.safety.pulses_out_of_range, o.safety.non_finite_commands, o.counters.imu_nan[0], o.counters.imu_nan[1],
                o.counters.imu_stale[0], o.counters.imu_stale[1], o.counters.output_saturated, o.counters.resets);
  }
}

}  // namespace
}  // namespace stewie::loads

#include "loads/tuning.h"
namespace stewie::loads {

namespace {

TEST(Tuning, Explore) {
  TuningCase c;
  c.name = "tuning";
  c.payload = dynamics::Payload::point(0.612);
  dynamics::Robot robot = testing::reference_robot();
  if (getenv("IMU0")) { robot.imu_plate.p_mount_m.setZero(); robot.imu_base.p_mount_m.setZero(); }
  if (getenv("NOISE0")) { for (auto* s : {&robot.imu_plate, &robot.imu_base}) { s->gyro_bias_radps = s->accel_bias_mps2 = s->gyro_noise_radps_per_rthz = s->accel_noise_mps2_per_rthz = 0; } }
  const dynamics::Plant plant(robot);
  const TuningOutcome o = tune(plant, c);
  std::printf("%s\n%s\n", o.headline.c_str(), o.error.c_str());
  for (const auto& m : o.methods) {
    std::printf("%s: overshoot %.3f settle %.3f final %.4f deg sat %u\n", m.method.c_str(), m.step.overshoot, m.step.settling_s,
                m.step.final_tilt_rad * 57.3, m.step.saturated_steps);
    if (getenv("STEP_DUMP")) for (std::size_t k = 0; k < m.step.t_s.size(); k += 10) std::fprintf(stderr, "%s %.3f %.4f\n", m.method.c_str(), m.step.t_s[k], m.step.tilt_rad[k] * 57.3);
    for (const auto& l : m.legs)
      std::printf("  %s ok %d %s ku %.1f tu %.3f k %.5f taud %.4f taum %.4f t1 %.4f t2 %.4f kp %.2f ki %.2f kd %.4f\n", l.leg.c_str(), l.ok,
                  l.why.c_str(), l.ku, l.tu_s, l.k, l.tau_d_s, l.tau_m_s, l.t1_s, l.t2_s, l.gains.kp, l.gains.ki, l.gains.kd);
  }
  std::printf("paper final %.3f deg settled %d; signed final %.3f settled %d overshoot %.3f settle %.3f\n", o.paper_error.final_tilt_rad * 57.3,
              o.paper_error.settled, o.signed_error.final_tilt_rad * 57.3, o.signed_error.settled, o.signed_error.overshoot,
              o.signed_error.settling_s);
}
}  // namespace
}  // namespace stewie::loads
