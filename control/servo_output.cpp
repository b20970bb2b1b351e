#include "control/servo_output.h"

#include "control/fmath.h"

namespace stewie::control {

ServoPulse angle_to_pulse(float angle_rad, const ServoCalibration& cal) {
  ServoPulse out;
  float us = cal.neutral_us + cal.direction * cal.us_per_rad * angle_rad;
  if (!(us >= cal.min_us && us <= cal.max_us)) {  // also catches NaN
    out.saturated = true;
    us = (us > cal.max_us) ? cal.max_us : cal.min_us;
    if (!fmath::is_finite(angle_rad)) us = cal.neutral_us;
  }
  // Round to the nearest tick, staying inside the travel.
  float ticks = us / cal.tick_us + 0.5f;
  uint32_t n = static_cast<uint32_t>(ticks);
  float q = static_cast<float>(n) * cal.tick_us;
  if (q > cal.max_us) q = static_cast<float>(--n) * cal.tick_us;
  if (q < cal.min_us) q = static_cast<float>(++n) * cal.tick_us;
  out.ticks = n;
  out.pulse_us = q;
  return out;
}

float pulse_to_angle(float pulse_us, const ServoCalibration& cal) {
  return (pulse_us - cal.neutral_us) / (cal.direction * cal.us_per_rad);
}

}  // namespace stewie::control
