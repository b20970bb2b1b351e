#include "dynamics/servo_model.h"

#include <algorithm>
#include <cmath>

namespace stewie::dynamics {

ServoTorque servo_torque(const ServoSpec& s, double command_rad, double angle_rad, double rate_radps) {
  const double e = command_rad - angle_rad;
  const double half_zone = 0.5 * (s.deadband_rad() + s.backlash_rad);
  const double e_eff = e > half_zone ? e - half_zone : (e < -half_zone ? e + half_zone : 0.0);
  const double drive = s.position_gain_Nm_per_rad * e_eff - s.damping_Nms_per_rad * rate_radps;
  ServoTorque out;
  out.saturated = std::abs(drive) > s.stall_torque_Nm;
  const double held = std::clamp(drive, -s.stall_torque_Nm, s.stall_torque_Nm);
  out.torque_Nm = held - s.back_emf_damping_Nms_per_rad() * rate_radps;
  if (s.friction_Nm > 0.0) out.torque_Nm -= s.friction_Nm * std::tanh(rate_radps / kFrictionSmoothing_radps);
  return out;
}

double command_from_pulse_us(const ServoSpec& s, const Leg& leg, double pulse_us) {
  const double p = std::clamp(pulse_us, s.pwm_min_us, s.pwm_max_us);
  return leg.pwm_direction * (p - s.pwm_neutral_us) / s.us_per_rad();
}

double pulse_from_command_rad(const ServoSpec& s, const Leg& leg, double angle_rad) {
  return s.pwm_neutral_us + leg.pwm_direction * angle_rad * s.us_per_rad();
}

}  // namespace stewie::dynamics
