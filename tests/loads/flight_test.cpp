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
