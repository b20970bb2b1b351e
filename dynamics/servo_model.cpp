#include "dynamics/servo_model.h"

#include <algorithm>
#include <cmath>

namespace stewie::dynamics {

namespace {
constexpr double kStopStiffnessPerGain = 100.0;
constexpr double kStopTime_s = 2e-3;

double friction_torque(const ServoSpec& s, double rate_radps) {
  return s.friction_Nm > 0.0 ? s.friction_Nm * std::tanh(rate_radps / kFrictionSmoothing_radps) : 0.0;
}
double stop_torque(const ServoSpec& s, double angle_rad, double rate_radps) {
  if (s.hard_stop_rad <= 0.0 || std::abs(angle_rad) <= s.hard_stop_rad) return 0.0;
  const double excess = angle_rad - std::copysign(s.hard_stop_rad, angle_rad);
  return -stop_stiffness_Nm_per_rad(s) * excess - stop_damping_Nms_per_rad(s) * rate_radps;
}
}  // namespace

const char* condition_name(ServoCondition c) {
  switch (c) {
    case ServoCondition::kNormal: return "normal";
    case ServoCondition::kLimp: return "limp";
    case ServoCondition::kJammed: return "jammed";
  }
  return "?";
}

double stop_stiffness_Nm_per_rad(const ServoSpec& s) { return kStopStiffnessPerGain * s.position_gain_Nm_per_rad; }
double stop_damping_Nms_per_rad(const ServoSpec& s) { return stop_stiffness_Nm_per_rad(s) * kStopTime_s; }

ServoTorque servo_torque(const ServoSpec& s, double command_rad, double angle_rad, double rate_radps) {
  const double e = command_rad - angle_rad;
  const double half_zone = 0.5 * (s.deadband_rad() + s.backlash_rad);
  const double e_eff = e > half_zone ? e - half_zone : (e < -half_zone ? e + half_zone : 0.0);
  const double drive = s.position_gain_Nm_per_rad * e_eff - s.damping_Nms_per_rad * rate_radps;
  ServoTorque out;
  out.saturated = std::abs(drive) > s.stall_torque_Nm;
  const double held = std::clamp(drive, -s.stall_torque_Nm, s.stall_torque_Nm);
  out.torque_Nm = held - s.back_emf_damping_Nms_per_rad() * rate_radps - friction_torque(s, rate_radps) +
                  stop_torque(s, angle_rad, rate_radps);
  return out;
}

ServoTorque servo_torque(const ServoSpec& s, const ServoState& state, double command_rad, double angle_rad,
                         double rate_radps) {
  switch (state.condition) {
    case ServoCondition::kNormal: return servo_torque(s, command_rad, angle_rad, rate_radps);
    case ServoCondition::kLimp: return {-friction_torque(s, rate_radps) + stop_torque(s, angle_rad, rate_radps), false};
    case ServoCondition::kJammed:
      return {-stop_stiffness_Nm_per_rad(s) * (angle_rad - state.jam_angle_rad) - stop_damping_Nms_per_rad(s) * rate_radps,
              false};
  }
  return {};
}

double command_from_pulse_us(const ServoSpec& s, const Leg& leg, double pulse_us) {
  const double p = std::clamp(pulse_us, s.pwm_min_us, s.pwm_max_us);
  return leg.pwm_direction * (p - s.pwm_neutral_us) / s.us_per_rad();
}

double pulse_from_command_rad(const ServoSpec& s, const Leg& leg, double angle_rad) {
  return s.pwm_neutral_us + leg.pwm_direction * angle_rad * s.us_per_rad();
}

}  // namespace stewie::dynamics
